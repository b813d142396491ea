#!/usr/bin/python3
"""The `gripkit dataset` command line: merge, diff, stats (text, JSON, Markdown, PNG), --help, bad input.

Trial files come from trial_fixture (sample records; --shard I/N keeps every N-th record). Checks that the
union of shards merges into the sorted serial file (diff exit 0), that conflicts and differences are
named, that the statistics agree with counts made here with h5py, and that a missing file, a file that is
not HDF5, an HDF5 file that is not a trial file and another schema version are exit 2 with one line.
Usage: cli_dataset.py GRIPKIT TRIAL_FIXTURE
"""
import json
import pathlib
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "support"))
from cli_checks import check, finish, one_line_error, run  # noqa: E402


def main():
    gripkit, fixture = sys.argv[1:3]
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = pathlib.Path(tmp_name)
        objects = ["--objects", "box,mug,cup", "--seeds", "2", "--per", "3"]  # 54 trials
        serial = tmp / "serial.h5"
        check(run(fixture, "--out", serial, *objects).returncode == 0, "fixture writes the serial file")
        shards = []
        for i in range(3):
            shards.append(tmp / f"shard-{i}.h5")
            check(run(fixture, "--out", shards[-1], *objects, "--shard", f"{i}/3").returncode == 0, f"fixture shard {i}")

        # --help everywhere.
        r = run(gripkit, "dataset", "--help")
        check(r.returncode == 0 and all(s in r.stdout for s in ("merge", "diff", "stats")), "dataset --help lists")
        for sub in ("merge", "diff", "stats"):
            r = run(gripkit, "dataset", sub, "--help")
            check(r.returncode == 0 and "Usage" in r.stdout, f"dataset {sub} --help")
        check(run(gripkit, "dataset").returncode == 2, "dataset without a subcommand is exit 2")

        # merge: shards -> the serial file's records, sorted.
        merged = tmp / "merged.h5"
        r = run(gripkit, "dataset", "merge", *shards, "--out", merged)
        check(r.returncode == 0 and "54 trials written" in r.stdout, f"merge shards: {r.stdout.strip()}")
        serial_sorted = tmp / "serial-sorted.h5"
        check(run(gripkit, "dataset", "merge", serial, "--out", serial_sorted).returncode == 0, "merge serial")
        r = run(gripkit, "dataset", "diff", serial_sorted, merged)
        check(r.returncode == 0 and "same 54 trials" in r.stdout, f"diff merged serial: {r.stdout.strip()}")
        with h5py.File(merged) as f:
            t = f["trials"]
            ident = list(zip([s.decode() for s in t["object_id"][()]], t["source"][()], t["seed"][()],
                             t["index"][()]))
            check(ident == sorted(ident), "merged file sorted by (object_id, source, seed, index)")
            check(f.attrs["generator"].startswith("gripkit dataset merge"), "merge records its command")
        r = run(gripkit, "dataset", "diff", serial, merged)
        check(r.returncode == 0, "diff ignores the order of records")
        r = run(gripkit, "dataset", "merge", shards[0], shards[0], shards[1], "--out", tmp / "dup.h5")
        check(r.returncode == 0 and "18 duplicates" in r.stdout and "36 trials written" in r.stdout,
              f"equal duplicates taken once: {r.stdout.strip()}")

        # Conflicts and differences.
        flipped = tmp / "flipped.h5"
        run(fixture, "--out", flipped, *objects, "--flip-lifted", "0")
        before = merged.read_bytes()
        r = run(gripkit, "dataset", "merge", serial, flipped, "--out", merged)
        one_line_error(r, 2, "differs in lifted between", "merge conflict")
        check(str(serial) in r.stderr and str(flipped) in r.stderr and "box/box/1/0" in r.stderr,
              "conflict names the trial and both files")
        check(merged.read_bytes() == before, "a failed merge leaves the output unchanged")
        r = run(gripkit, "dataset", "diff", serial, flipped)
        one_line_error(r, 1, "box/box/1/0 (key 0xea15a2dac9c73477) differs in lifted", "diff names the first difference")
        r = run(gripkit, "dataset", "diff", serial, shards[0])
        one_line_error(r, 1, f"is in {serial}, not in {shards[0]}", "diff names a missing trial")

        # stats against counts made here.
        r = run(gripkit, "dataset", "stats", merged)
        check(r.returncode == 0 and "54 trials in 18 groups" in r.stdout and "total" in r.stdout,
              "stats text")
        r = run(gripkit, "dataset", "stats", merged, "--json")
        stats = json.loads(r.stdout)
        check(stats["total"]["count"] == 54 and len(stats["groups"]) == 18, "stats --json totals and groups")
        with h5py.File(merged) as f:
            t = {k: f["trials"][k][()] for k in ("object_id", "source", "effector", "lifted", "home_held")}
        names = {0: "box", 1: "random", 2: "perturb"}
        effectors = {0: "gripper", 1: "hand"}
        all_ok = True
        for g in stats["groups"]:
            sel = ((t["object_id"] == g["object_id"].encode()) &
                   (t["source"] == [k for k, v in names.items() if v == g["source"]][0]) &
                   (t["effector"] == [k for k, v in effectors.items() if v == g["effector"]][0]))
            for label in ("lifted", "home_held"):
                rate = g["rates"][label]
                all_ok &= rate["successes"] == int(t[label][sel].sum()) and g["count"] == int(sel.sum())
                all_ok &= rate["low"] <= rate["rate"] <= rate["high"]
        check(all_ok, "group counts and label successes equal h5py's counts; low <= rate <= high")
        check(stats["total"]["rates"]["lifted"]["successes"] == int(t["lifted"].sum()), "total lifted count")
        check(set(stats["total"]["rates"]) == {"force_stop", "lifted", "shake_held", "home_held", "force_closure"},
              "the five labels")
        r = run(gripkit, "dataset", "stats", merged, "--markdown")
        lines = r.stdout.strip().splitlines()
        check(r.returncode == 0 and lines[0].startswith("| object |") and len(lines) == 2 + 18 + 1,
              "stats --markdown table")
        png = tmp / "stats.png"
        r = run(gripkit, "dataset", "stats", merged, "--png", png)
        data = png.read_bytes() if png.exists() else b""
        check(r.returncode == 0 and data[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(data[16:20], "big") == 960,
              "stats --png writes a 960 px wide PNG")
        one_line_error(run(gripkit, "dataset", "stats", merged, "--png", tmp / "chart.jpg"), 2, "not a .png file name",
                       "stats --png of another extension")
        one_line_error(run(gripkit, "dataset", "stats", merged, "--png", tmp / "no" / "chart.png"), 2,
                       "cannot write the PNG", "stats --png into a missing folder")
        check(run(gripkit, "dataset", "stats", merged, "--json", "--markdown").returncode == 2,
              "--json with --markdown is exit 2")

        # Bad input: exit 2, one line naming the problem.
        text = tmp / "text.h5"
        text.write_text("not hdf5\n")
        foreign = tmp / "foreign.h5"
        with h5py.File(foreign, "w") as f:
            f["x"] = np.arange(3)
        v2 = tmp / "v3.h5"
        v2.write_bytes(serial.read_bytes())
        with h5py.File(v2, "r+") as f:
            f.attrs["schema_version"] = np.int32(4)
        bad = [(tmp / "missing.h5", "no such file"), (text, "not an HDF5 file"),
               (foreign, "not a gripkit trial file"), (v2, "trial schema version 4, this gripkit reads version 3")]
        for path, needle in bad:
            one_line_error(run(gripkit, "dataset", "stats", path), 2, needle, f"stats {path.name}")
            one_line_error(run(gripkit, "dataset", "merge", serial, path, "--out", tmp / "o.h5"), 2, needle,
                           f"merge {path.name}")
            one_line_error(run(gripkit, "dataset", "diff", serial, path), 2, needle, f"diff {path.name}")
        check(not (tmp / "o.h5").exists(), "no output from failed merges")
        check(run(gripkit, "dataset", "merge", serial).returncode == 2, "merge without --out is exit 2")
        one_line_error(run(gripkit, "dataset", "merge", serial, "--out", tmp / "no" / "dir.h5"), 2, "dir.h5",
                       "merge into a missing folder")
    finish()


if __name__ == "__main__":
    main()
