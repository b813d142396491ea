#!/usr/bin/env bash
# Runs one libFuzzer target briefly: run_fuzz.sh TARGET SEED_CORPUS_DIR
# The seed corpus (tests/fuzz/corpus/<name>/) is copied so the repository is never written. Fails on any
# crash or sanitizer report; the crashing input is kept as GK_FUZZ_ARTIFACTS/<target>-crash-<sha1>
# (default: the current directory, i.e. the build's tests/fuzz when run by ctest).
set -euo pipefail
target="$1"; seeds="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
if [ -d "$seeds" ] && [ -n "$(ls -A "$seeds")" ]; then
  cp -r "$seeds"/. "$work"/
else
  echo "run_fuzz.sh: no seed corpus in $seeds; starting from an empty corpus" >&2
fi
artifacts="${GK_FUZZ_ARTIFACTS:-$PWD}"
mkdir -p "$artifacts"
rc=0
"$target" -max_total_time="${GK_FUZZ_SECONDS:-10}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/$(basename "$target")-" "$work" || rc=$?
exit "$rc"
