# Shell helpers of the CLI contract tests (sourced): fail MESSAGE, and expect_exit CODE PATTERN ARGS...,
# which runs "$gripkit" ARGS with stdout in $dir/out and stderr in $dir/err and fails unless it exits CODE
# and (when PATTERN is not empty) stderr holds PATTERN. Needs $gripkit and $dir.
fail() { echo "FAIL: $*" >&2; exit 1; }

expect_exit() {  # expect_exit CODE PATTERN ARGS...
  local code=$1 pattern=$2
  shift 2
  "$gripkit" "$@" >"$dir/out" 2>"$dir/err"
  local got=$?
  [ "$got" -eq "$code" ] || fail "exit $got (want $code) for: $* ; stderr: $(cat "$dir/err")"
  if [ -n "$pattern" ]; then grep -q -- "$pattern" "$dir/err" || fail "stderr lacks '$pattern' for: $* ; got: $(cat "$dir/err")"; fi
}
