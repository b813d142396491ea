#!/usr/bin/env bash
# CLI contract of `gripkit plan`: help, bad input (exit 2), a plan with JSON (exit 0), a plan where every
# hypothesis is rejected (exit 1, reasons listed). Usage: cli_plan.sh GRIPKIT PYTHON3
set -u
gripkit=$1
python=${2:-python3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/../../../support/cli_expect.sh"

# A 0.06 x 0.05 x 0.08 m box standing on z = 0 (surface samples).
"$python" - "$dir/box.xyz" <<'PY'
import random, sys
random.seed(3)
ex, ey, ez = 0.06, 0.05, 0.08
out = []
for _ in range(4000):
    f = random.randrange(6); u = random.uniform(-.5, .5); v = random.uniform(-.5, .5)
    s = 0.5 if f % 2 == 0 else -0.5
    p = [(s * ex, u * ey, v * ez), (u * ex, s * ey, v * ez), (u * ex, v * ey, s * ez)][f // 2]
    out.append("%f %f %f" % (p[0], p[1], p[2] + ez / 2))
open(sys.argv[1], "w").write("\n".join(out) + "\n")
PY

"$gripkit" plan --help >"$dir/help" 2>&1 || fail "--help exit $?"
grep -q -- "--task" "$dir/help" || fail "--help does not list --task"
grep -q -- "--no-filter" "$dir/help" || fail "--help does not list --no-filter"

expect_exit 2 "no-such.xyz" plan --input "$dir/no-such.xyz" --task pick
expect_exit 2 "" plan --input "$dir/box.xyz" --task fetch
expect_exit 2 "--viewpoint" plan --input "$dir/box.xyz" --viewpoint 1,2
expect_exit 2 "unknown filter" plan --input "$dir/box.xyz" --no-filter colour
expect_exit 2 "--gain" plan --input "$dir/box.xyz" --gain 1.5
expect_exit 2 "--base" plan --input "$dir/box.xyz" --base 1,x,0

# A plan: 24 hypotheses on the single box, some valid, JSON complete.
expect_exit 0 "" plan --input "$dir/box.xyz" --task pick --viewpoint 1,0,1 --json "$dir/plan.json"
grep -q "^best #" "$dir/out" || fail "no best hypothesis printed: $(cat "$dir/out")"
"$python" - "$dir/plan.json" <<'PY' || fail "plan.json content"
import json, sys
d = json.load(open(sys.argv[1]))
hs = d["hypotheses"]
assert len(hs) == 24 * len(d["decomposition"]["leaves"]), len(hs)
valid = [h for h in hs if h["valid"]]
assert valid and len(valid) == d["valid"] == len(d["ranking"])
assert d["ranking"][0] == valid[0]["id"] or any(h["rank"] == 0 for h in valid)
for h in hs:
    assert h["valid"] == (len(h["rejections"]) == 0)
    for r in h["rejections"]:
        assert r["filter"] in ("task", "visibility", "occlusion", "graspability", "reachability") and r["reason"]
    g = h["grasp"]
    assert len(g["position"]) == 3 and len(g["quaternion_wxyz"]) == 4
    # z column of the rotation = approach, y column = closing.
    R = g["rotation"]
    assert all(abs(R[i][2] - h["approach"][i]) < 1e-9 for i in range(3))
    assert all(abs(R[i][1] - h["closing"][i]) < 1e-9 for i in range(3))
best = [h for h in hs if h["rank"] == 0][0]
assert best["type"] == "power" and best["score"]["force_closure"] and best["score"]["epsilon"] > 0
assert d["filters"]["visibility"]["applied"] and d["filters"]["visibility"]["rejected"] > 0
PY

# The arm 5 m away: nothing is reachable -> exit 1, every hypothesis says why.
expect_exit 1 "no valid grasp hypothesis" plan --input "$dir/box.xyz" --base 5,0,0 --json "$dir/far.json"
grep -q "reachability" "$dir/out" || fail "per-hypothesis reasons missing: $(cat "$dir/out")"
"$python" - "$dir/far.json" <<'PY' || fail "far.json content"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["valid"] == 0 and d["ranking"] == []
assert all(h["rejections"] for h in d["hypotheses"])
assert d["filters"]["reachability"]["rejected"] > 0
PY
# ... and with the reachability filter off a plan exists.
expect_exit 0 "" plan --input "$dir/box.xyz" --base 5,0,0 --no-filter reachability
echo "cli_plan: ok"
