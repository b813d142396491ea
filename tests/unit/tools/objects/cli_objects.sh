#!/usr/bin/env bash
# CLI contract of `gripkit objects`: help, list (table and JSON), check (every object of config/objects
# comes to rest), render (a PNG), import (an open, inside-out triangle soup becomes a closed PLY that loads),
# bad input (exit 2, one line naming the file). Usage: cli_objects.sh GRIPKIT SOURCE_DIR PYTHON3
set -u
gripkit=$1
source_dir=$2
python=${3:-python3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/../../../support/cli_expect.sh"
objects="$source_dir/config/objects"

for sub in list check render import; do
  "$gripkit" objects "$sub" --help >"$dir/help" 2>&1 || fail "objects $sub --help exit $?"
done
grep -q -- "--faces" "$dir/help" || fail "import --help does not list --faces"

"$gripkit" objects list -o "$objects" --json - >"$dir/list.json" 2>"$dir/err" || fail "list exit $?: $(cat "$dir/err")"
"$python" - "$dir/list.json" <<'PY' || fail "list JSON"
import json, sys
objs = json.load(open(sys.argv[1]))
assert len(objs) >= 12, len(objs)
ids = {o["id"] for o in objs}
for need in ["zwieback", "salt", "sprayer", "duck", "mug", "cup", "bunny", "homer", "teapot", "fandisk"]:
    assert need in ids, need
for o in objs:
    for k in ["size_m", "mass_kg", "volume_m3", "density_kg_m3", "friction", "triangles", "closed", "source"]:
        assert k in o, (o["id"], k)
    assert o["closed"] and o["triangles"] <= 4000 and o["mass_kg"] > 0, o
PY
"$gripkit" objects list -o "$objects" >"$dir/table" || fail "list table exit $?"
grep -q "^bunny .* yes$" "$dir/table" || fail "table lacks the bunny row: $(cat "$dir/table")"

"$gripkit" objects check -o "$objects/salt.json,$objects/bunny.json" --json "$dir/check.json" >/dev/null \
  || fail "check exit $?"
"$python" -c "import json,sys; r=json.load(open(sys.argv[1])); assert all(o['settled'] and not o['fault'] for o in r), r" \
  "$dir/check.json" || fail "check JSON"

"$gripkit" objects render -o "$objects" --png "$dir/sheet.png" >/dev/null || fail "render exit $?"
head -c 8 "$dir/sheet.png" | od -An -c | grep -q "P   N   G" || fail "render wrote no PNG"

# An open triangle soup (a unit cube, one face missing, faces inside out, every face its own vertices).
"$python" - "$dir/open.obj" <<'PY'
import sys
c = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4)]  # top (1,5,7,3) missing
lines, n = [], 0
for q in quads:
    for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
        for i in tri:
            lines.append("v %d %d %d" % c[i])
        lines.append("f %d %d %d" % (n + 1, n + 2, n + 3))
        n += 3
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
one_line() { [ "$(wc -l <"$dir/err")" -le 1 ] || fail "more than one line on stderr: $(cat "$dir/err")"; }
expect_exit 2 "open.obj: not a closed surface" objects list -o "$dir/open.obj"
one_line
expect_exit 2 "no-such.json: cannot open" objects list -o "$dir/no-such.json"
one_line
expect_exit 2 "" objects import "$dir/no-such.obj" "$dir/x.ply"
expect_exit 2 "holes" objects import "$dir/open.obj" "$dir/x.ply" --no-fill
expect_exit 0 "" objects import "$dir/open.obj" "$dir/cube.ply" --size 0.08 --json "$dir/import.json"
"$python" -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['holes_filled'] == 1 and abs(r['size_m'] - 0.08) < 1e-6, r" \
  "$dir/import.json" || fail "import JSON"
"$gripkit" objects list -o "$dir/cube.ply" --json - >"$dir/cube.json" || fail "the imported mesh does not load"
"$python" -c "import json,sys; r=json.load(open(sys.argv[1])); assert r[0]['id'] == 'cube' and r[0]['closed'], r" \
  "$dir/cube.json" || fail "imported cube listing"
echo "cli.objects: ok"
