#!/usr/bin/env bash
# CLI contract of `gripkit demo`: --help, bad input (exit 2, one line), the box picked (exit 0, JSON report
# with the outcome, PNG, decomposition JSON, cloud), a grip too weak to hold it (exit 1, the failure named).
# Usage: cli_demo.sh GRIPKIT PYTHON3
set -u
gripkit=$1
python=${2:-python3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/../../support/cli_expect.sh"

"$gripkit" demo --help >"$dir/help" 2>&1 || fail "--help exit $?"
for opt in --objects --out --seed --json; do grep -q -- "$opt" "$dir/help" || fail "--help does not list $opt"; done

expect_exit 2 "unknown object 'mug'" demo --objects zwieback,mug
expect_exit 2 "--force" demo --objects zwieback --force 0
expect_exit 2 "" demo --seed nope
[ "$(wc -l <"$dir/err")" -eq 1 ] || fail "bad input should give one line, got: $(cat "$dir/err")"

# The box, end to end: exit 0, one outcome line, the report files.
expect_exit 0 "" demo --objects zwieback --out "$dir/out1" --progress 0
grep -q "^zwieback: stable, lifted 0.1" "$dir/out" || fail "no outcome line: $(cat "$dir/out")"
for f in demo.json zwieback.png zwieback-boxes.json zwieback-cloud.xyz; do [ -s "$dir/out1/$f" ] || fail "missing $f"; done
head -c 8 "$dir/out1/zwieback.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "zwieback.png is not a PNG"
"$python" - "$dir/out1/demo.json" <<'PY' || fail "report"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["all_picked"] is True, j["all_picked"]
o = j["objects"][0]
assert o["object"] == "zwieback" and o["picked"] is True
assert o["hil"]["outcome"] == "stable", o["hil"]["outcome"]
assert o["hil"]["lift_m"] > 0.08, o["hil"]["lift_m"]
assert o["plan"]["valid"] > 0 and o["plan"]["best"] is not None
c = o["commands"][0]["command"]
assert c["type"] == "parallel-jaw" and 0 < c["opening_m"] <= 0.069
assert abs(sum(q * q for q in c["grasp"]["wxyz"]) - 1) < 1e-9
PY

# A 2 N grip cannot hold the 0.25 kg box: the firmware reports it lost, exit 1 names it.
expect_exit 1 "FAILED: zwieback" demo --objects zwieback --force 2 -q
grep -q "^zwieback: FAILED lost" "$dir/out" || fail "no failure line: $(cat "$dir/out")"
echo "cli_demo: ok"
