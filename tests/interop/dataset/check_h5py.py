#!/usr/bin/python3
"""Reads a trial file written by gripkit with h5py and checks its layout against docs/datasets.md.

trial_fixture writes 36 sample trials (objects box and mug, sources box/random/perturb, seeds 1..2, indices
0..2, index % 4 contacts each, NaN in record 0's slip_m and projection[17]). Every dataset must have the
documented shape and type, be chunked and deflated; the keys must be the FNV-1a of the identity, the
contact offsets must be CSR over /contacts.
Usage: check_h5py.py TRIAL_FIXTURE
"""
import math
import pathlib
import struct
import subprocess
import sys
import tempfile

import h5py
import numpy as np

N = 36
# name -> (dtype, row shape); /trials datasets have N rows, /contacts M rows.
TRIALS = {
    "key": ("u8", ()), "object_id": ("S", ()), "seed": ("u8", ()), "index": ("u4", ()),
    "effector": ("u1", ()), "source": ("u1", ()), "parent_index": ("i8", ()),
    "object_pose_xyz": ("f8", (3,)), "object_pose_wxyz": ("f8", (4,)), "object_mass_kg": ("f8", ()),
    "object_friction": ("f8", ()), "object_size_m": ("f8", ()), "grasp_pose_xyz": ("f8", (3,)),
    "grasp_pose_wxyz": ("f8", (4,)), "pregrasp_pose_xyz": ("f8", (3,)), "pregrasp_pose_wxyz": ("f8", (4,)),
    "grasp_type": ("u1", ()), "opening_m": ("f8", ()), "approach_distance_m": ("f8", ()),
    "force_limit_n": ("f8", ()), "has_face": ("u1", ()), "box_size_m": ("f8", (3,)),
    "projection": ("f4", (225,)), "face_size_m": ("f8", (3,)), "closing_axis": ("u1", ()),
    "planner_rank": ("i4", ()), "planner_score": ("f8", ()), "planner_eps_l1": ("f8", ()), "planner_vol_l1": ("f8", ()),
    "planner_force_closure": ("u1", ()), "passed_filters": ("u1", ()), "rejected_by": ("u1", ()), "outcome": ("u1", ()), "reason": ("u1", ()), "force_stop": ("u1", ()),
    "stop_opening_m": ("f8", ()), "lifted": ("u1", ()), "lift_height_m": ("f8", ()), "shake_held": ("u1", ()),
    "shake_axes_held": ("u1", ()), "slip_m": ("f8", ()), "home_held": ("u1", ()), "virtual_s": ("f8", ()),
    "force_evaluations": ("i8", ()),
    "eps_l1": ("f8", ()), "vol_l1": ("f8", ()), "force_closure": ("u1", ()), "contact_offset": ("u8", ()),
}
CONTACTS = {"position_m": ("f8", (3,)), "normal": ("f8", (3,)), "force_n": ("f8", (3,)), "link": ("i4", ())}

failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def fnv1a(data: bytes) -> int:
    h = 14695981039346656037
    for b in data:
        h = ((h ^ b) * 1099511628211) % (1 << 64)
    return h


def check_dataset(f, group, name, dtype, row, rows):
    ds = f[f"{group}/{name}"]
    check(ds.shape == (rows,) + row, f"{group}/{name} shape {ds.shape} == {(rows,) + row}")
    if dtype == "S":
        check(ds.dtype.kind == "S", f"{group}/{name} is a fixed-length string")
    else:
        check(ds.dtype == np.dtype("<" + dtype), f"{group}/{name} dtype {ds.dtype} == {dtype}")
    check(ds.chunks is not None and ds.compression == "gzip", f"{group}/{name} chunked and deflated")


def main():
    fixture = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "trials.h5"
        subprocess.run([fixture, "--out", str(path), "--objects", "box,mug", "--seeds", "2", "--per", "3", "--nan"],
                       check=True)
        with h5py.File(path, "r") as f:
            check(f.attrs["format"] == "gripkit grasp trials", "format attribute")
            check(int(f.attrs["schema_version"]) == 3, "schema_version attribute is 3")
            check(str(f.attrs["generator"]).startswith("trial_fixture "), "generator attribute")
            check(set(f["trials"].keys()) == set(TRIALS), "exactly the documented /trials datasets")
            check(set(f["contacts"].keys()) == set(CONTACTS), "exactly the documented /contacts datasets")
            for name, (dtype, row) in TRIALS.items():
                check_dataset(f, "trials", name, dtype, row, N + 1 if name == "contact_offset" else N)
            t = {name: f["trials"][name][()] for name in TRIALS}
            offsets = t["contact_offset"]
            m = int(offsets[-1])
            for name, (dtype, row) in CONTACTS.items():
                check_dataset(f, "contacts", name, dtype, row, m)
            ids = [s.decode() for s in t["object_id"]]
            check(ids == ["box"] * 18 + ["mug"] * 18, "object ids in run order")
            keys_ok = all(
                int(t["key"][i]) == fnv1a(ids[i].encode() + b"\0" + bytes([int(t["effector"][i]), int(t["source"][i])])
                                          + struct.pack("<QI", int(t["seed"][i]), int(t["index"][i])))
                for i in range(N))
            check(keys_ok, "every key is FNV-1a of object_id, effector, source, seed, index")
            check(sorted(set(t["source"].tolist())) == [0, 1, 2], "sources box, random, perturb")
            check(offsets[0] == 0 and bool(np.all(np.diff(offsets.astype(np.int64)) >= 0)), "offsets rise from 0")
            counts = np.diff(offsets.astype(np.int64))
            check(counts.tolist() == [int(i) % 4 for i in t["index"]], "contact count per trial is index % 4")
            check(bool(np.all(t["effector"] == t["index"] % 2)), "effector is index % 2")
            check(bool(np.all(t["has_face"] == (t["source"] == 0))), "has_face on box trials")
            check(math.isnan(t["slip_m"][0]) and math.isnan(t["projection"][0, 17]), "NaN stored")
            check(not np.isnan(t["slip_m"][1:]).any(), "no other NaN in slip_m")
            q = t["grasp_pose_wxyz"]
            check(bool(np.allclose(np.linalg.norm(q, axis=1), 1.0)), "grasp quaternions are unit")
            link = f["contacts"]["link"][()]
            check(bool(np.all(link % 4 == 3)), "contact links are finger tips")
            normal = f["contacts"]["normal"][()]
            check(bool(np.allclose(np.linalg.norm(normal, axis=1), 1.0)), "contact normals are unit")
    if failures:
        print(f"{len(failures)} checks failed", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
