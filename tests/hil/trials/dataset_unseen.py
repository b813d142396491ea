#!/usr/bin/python3
"""gripkit dataset generate on an object the project has never seen: a mesh made here (an octagonal bottle
with a tapered shoulder, written as OBJ), passed as a bare mesh. Checks:
  - box-planner trials on it give both successes (held after home) and failures;
  - a re-run gives identical labels (gripkit dataset diff: exit 0);
  - shards 0/2 and 1/2, merged, equal the full run;
  - a resumed run skips every trial already in the file;
  - hand trials of the same hypotheses run, hold some and a re-run gives identical labels;
  - bad input is exit 2 with one line.
Usage: dataset_unseen.py GRIPKIT
"""
import json
import math
import pathlib
import sys
import tempfile

import h5py

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "support"))
from cli_checks import check, finish, run  # noqa: E402


def write_bottle(path):
    """Octagonal prism (radius 30 mm, 70 mm) with a shoulder tapering to radius 15 mm at 100 mm."""
    rings = [(0.030, 0.0), (0.030, 0.070), (0.015, 0.100)]
    n = 8
    v = []
    for r, z in rings:
        for k in range(n):
            a = 2 * math.pi * (k + 0.5) / n
            v.append((r * math.cos(a), r * math.sin(a), z))
    v.append((0.0, 0.0, 0.0))    # bottom centre
    v.append((0.0, 0.0, 0.100))  # top centre
    bottom, top = len(v) - 1, len(v)  # 1-based
    f = []
    for ring in range(len(rings) - 1):
        for k in range(n):
            a = ring * n + k + 1
            b = ring * n + (k + 1) % n + 1
            f.append((a, b, b + n))
            f.append((a, b + n, a + n))
    for k in range(n):
        f.append((bottom, (k + 1) % n + 1, k + 1))
        last = (len(rings) - 1) * n
        f.append((top, last + k + 1, last + (k + 1) % n + 1))
    with open(path, "w") as out:
        out.write("# octagonal bottle, metres\n")
        for p in v:
            out.write("v %.6f %.6f %.6f\n" % p)
        for t in f:
            out.write("f %d %d %d\n" % t)


def main():
    gripkit = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = pathlib.Path(tmp_name)
        mesh = tmp / "bottle.obj"
        write_bottle(mesh)
        common = ["--objects", mesh, "--object-size", "0.1", "--source", "box", "--trials", "12", "--seed", "5"]
        r = run(gripkit, "dataset", "generate", *common, "--out", tmp / "full.h5", "--json", "-q")
        check(r.returncode == 0, "generate on the unseen mesh")
        summary = json.loads(r.stdout) if r.returncode == 0 else {}
        check(summary.get("ran", 0) >= 8, f"at least 8 trials ran ({summary.get('ran')})")
        with h5py.File(tmp / "full.h5", "r") as f:
            held = list(f["trials/home_held"][:])
            ids = {x.decode() if isinstance(x, bytes) else str(x) for x in f["trials/object_id"][:]}
        check(ids == {"bottle"}, f"the object id is the file stem ({ids})")
        check(any(held) and not all(held), f"successes and failures ({sum(held)} of {len(held)} held)")

        r = run(gripkit, "dataset", "generate", *common, "--out", tmp / "rerun.h5", "-q")
        check(r.returncode == 0, "re-run")
        r = run(gripkit, "dataset", "diff", tmp / "full.h5", tmp / "rerun.h5")
        check(r.returncode == 0, f"a re-run gives identical labels: {r.stdout.strip()}")

        for i in range(2):
            r = run(gripkit, "dataset", "generate", *common, "--shard", f"{i}/2", "--out", tmp / f"s{i}.h5", "-q")
            check(r.returncode == 0, f"shard {i}/2")
        r = run(gripkit, "dataset", "merge", tmp / "s0.h5", tmp / "s1.h5", "--out", tmp / "union.h5")
        check(r.returncode == 0, "merge the shards")
        r = run(gripkit, "dataset", "merge", tmp / "full.h5", "--out", tmp / "full-sorted.h5")
        r = run(gripkit, "dataset", "diff", tmp / "full-sorted.h5", tmp / "union.h5")
        check(r.returncode == 0, f"the shard union equals the full run: {r.stdout.strip()}")

        r = run(gripkit, "dataset", "generate", *common, "--out", tmp / "full.h5", "--json", "-q")
        resumed = json.loads(r.stdout) if r.returncode == 0 else {}
        check(resumed.get("ran") == 0 and resumed.get("skipped") == summary.get("ran"),
              f"a resumed run skips the trials in the file ({resumed.get('ran')} run, {resumed.get('skipped')} skipped)")

        hand = [*common, "--effector", "hand"]
        for name in ("hand", "hand-rerun"):
            r = run(gripkit, "dataset", "generate", *hand, "--out", tmp / f"{name}.h5", "-q")
            check(r.returncode == 0, f"{name}: generate hand trials")
        with h5py.File(tmp / "hand.h5", "r") as f:
            effector = set(f["trials/effector"][:])
            force_stop = list(f["trials/force_stop"][:])
        check(effector == {1}, f"hand trials are marked effector 1 ({effector})")
        check(any(force_stop) and not all(force_stop),
              f"the hand closes on the bottle in some trials, not all ({sum(force_stop)} of {len(force_stop)})")
        r = run(gripkit, "dataset", "diff", tmp / "hand.h5", tmp / "hand-rerun.h5")
        check(r.returncode == 0, f"a hand re-run gives identical labels: {r.stdout.strip()}")

        for bad, why in [(["--objects", tmp / "missing.obj", "--source", "box"], "missing mesh"),
                         (["--objects", mesh, "--source", "nope"], "unknown source"),
                         (["--objects", mesh, "--source", "box", "--shard", "2/2"], "bad shard"),
                         (["--objects", mesh, "--source", "box", "--trials", "0"], "no trials"),
                         (["--objects", mesh, "--source", "box", "--effector", "claw"], "unknown effector")]:
            args = ["--trials", "1", "--out", tmp / "bad.h5"] if "--trials" not in bad else ["--out", tmp / "bad.h5"]
            r = run(gripkit, "dataset", "generate", *args, *[str(b) for b in bad])
            lines = [line for line in r.stderr.splitlines() if line.strip()]
            check(r.returncode == 2 and len(lines) == 1, f"{why}: exit 2 with one line ({r.returncode}, {lines})")
    finish()
    print("PASS")


if __name__ == "__main__":
    main()
