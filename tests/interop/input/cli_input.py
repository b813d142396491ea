#!/usr/bin/env python3
"""Bad input to every command: exit 2 with one line on stderr naming the problem, quickly and without
allocating beyond the input's size. Nothing here opens a bus (every call is refused before that).

Usage: cli_input.py GRIPKIT GRIPKIT_SIM GRIPKIT_FW SOURCE_DIR
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import time
import zlib

failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)


def bad_input(argv, needle, what, timeout=60):
    t0 = time.monotonic()
    try:
        p = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        check(False, f"{what}: timed out after {timeout} s")
        return
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    ok = p.returncode == 2 and len(lines) == 1 and needle in lines[0]
    check(ok, f"{what}: exit 2, one line with {needle!r} ({p.returncode} in {time.monotonic() - t0:.1f} s: "
              f"{p.stderr.strip()[:200]!r})")


def ply_claiming_faces(faces):
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n").encode()
    return head + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + b"\x03" + struct.pack("<3i", 0, 1, 2)


def tiny_png():
    """A valid 1x1 RGB PNG."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"\x00\x80\x80\x80")) + chunk(b"IEND", b""))


def main():
    gripkit, sim, fw, src = sys.argv[1:5]
    cfg = os.path.join(src, "config", "firmware", "sim-cell.json")
    with tempfile.TemporaryDirectory() as d:
        def write(name, data):
            path = os.path.join(d, name)
            with open(path, "wb" if isinstance(data, bytes) else "w") as f:
                f.write(data)
            return path

        # Counts in mesh and cloud headers are checked against the file size.
        for faces in ("200000000", "4000000000"):
            ply = write(f"faces{faces}.ply", ply_claiming_faces(faces))
            check(os.path.getsize(ply) < 300, "the lying PLY is small")
            bad_input([gripkit, "mvbb", "--input", ply], "element 'face'", f"mvbb: PLY claiming {faces} faces", 20)
            bad_input([gripkit, "decompose", "--input", ply], "element 'face'", f"decompose: PLY claiming {faces} faces", 20)
        stl = write("lying.stl", b" " * 80 + struct.pack("<I", 4000000000) + b"\0" * 50)
        bad_input([gripkit, "mvbb", "--input", stl], "binary STL declares 4000000000 triangles", "mvbb: lying STL", 20)
        for samples in ("4e9", "4000000000"):
            bad_input([gripkit, "mvbb", "--input", stl, "--samples", samples], "--samples", f"mvbb --samples {samples}")

        # Clouds: non-finite points named (or dropped on request), huge coordinates refused.
        nan = write("nan.xyz", "0 0 0\n1 0 0\nnan 0 0\n0 1 0\n0 0 1\n")
        bad_input([gripkit, "mvbb", "--input", nan], "XYZ line 3: non-finite coordinate", "mvbb: cloud with a NaN point")
        bad_input([gripkit, "plan", "--input", nan], "XYZ line 3: non-finite coordinate", "plan: cloud with a NaN point")
        p = subprocess.run([gripkit, "mvbb", "--input", nan, "--drop-non-finite", "--json", os.path.join(d, "m.json")],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 0 and json.load(open(os.path.join(d, "m.json")))["dropped_non_finite"] == 1,
              f"mvbb --drop-non-finite drops the NaN point ({p.returncode} {p.stderr.strip()[:120]})")
        huge = write("huge.xyz", "1e308 1e308 1e308\n-1e308 -1e308 -1e308\n0 0 1\n1 0 0\n")
        bad_input([gripkit, "mvbb", "--input", huge, "--json", os.path.join(d, "h.json")], "XYZ line 1: coordinate beyond",
                  "mvbb: cloud at +-1e308")
        bad_input([gripkit, "decompose", "--input", huge], "XYZ line 1: coordinate beyond", "decompose: cloud at +-1e308")

        # Fault times, nodes and identifiers.
        run = [gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--fault"]
        bad_input(run + ["estop@1e20"], "start time beyond 1e6 s", "run: estop@1e20")
        bad_input(run + ["drop:arm@1-1e20"], "stop time beyond 1e6 s", "run: stop time 1e20")
        bad_input(run + ["busoff:tool@1:1e20"], "duration beyond 1e6 s", "run: busoff duration 1e20")
        bad_input(run + ["corrupt:arm.3@1e20:nan"], "bad time", "run: value corruption at 1e20")
        bad_input(run + ["silent:arm@1"], "silent needs a node", "run: silent without a node")
        bad_input(run + ["babble:arm@1:0x800"], "11-bit identifier must be <= 0x7FF", "run: babble 0x800")

        # Scenario values.
        def scenario(name, body):
            return write(name, json.dumps(body))
        cases = [
            ({"faults": ["estop@1e20"]}, "faults[0]: fault 'estop@1e20': start time beyond", "fault time in a file"),
            ({"objects": [{"name": "box", "box": [0.05, 0.05, 0.05], "pose": {"xyz": [0.487, 0.109, -0.3]}}]},
             "objects[0]: object 'box' reaches z = -0.3 m, below the table top", "object under the table"),
            ({"robot": {"initial_q": [0, -1.57, 100, 0, 0, 0]}}, "robot.initial_q[2]: beyond the joint limit",
             "initial_q of 100 rad"),
            ({"objects": [{"box": [0.05, 0.05, 0.05], "friction": 0}]}, "objects[0].friction: must be > 0", "zero friction"),
            ({"objects": [{"box": [0.05, 0.05, 0.05], "mass_kg": -1}]}, "objects[0].mass_kg: must be in", "negative mass"),
        ]
        cases.append(({"objects": [{"mesh": ply, "mass_kg": 0.1}]}, "objects[0].mesh: mesh '" + ply + "': PLY declares more",
                      "object mesh whose PLY header lies"))
        for i, (body, needle, what) in enumerate(cases):
            path = scenario(f"s{i}.json", body)
            bad_input([gripkit, "run", "--scenario", path, "--json", "/dev/null"], path + ": " + needle, "run: " + what)
            bad_input([sim, "--scenario", path], path + ": " + needle, "gripkit-sim: " + what)

        # gripkit-sim: only a stale socket is ever removed; duplicate buses.
        victim = write("victim.txt", "precious\n")
        inproc = ["--bus", "arm=inproc", "--bus", "hand=inproc", "--bus", "tool=inproc", "--bus", "host=inproc"]
        bad_input([sim, "--scenario", "servo-calib-error", "--camera-socket", victim, "--duration", "0.1", "--quiet"] + inproc,
                  "exists and is not a socket", "gripkit-sim --camera-socket on a regular file")
        check(os.path.isfile(victim) and open(victim).read() == "precious\n", "the regular file is left alone")
        bad_input([sim, "--scenario", "pick-box", "--bus", "arm=inproc", "--bus", "arm=inproc:x"], "--bus arm= given more than once",
                  "gripkit-sim: duplicate --bus arm=")

        # gripkit-fw: config required, unwritable JSON, duplicate buses (all refused before any bus opens).
        udp = "udp://239.74.163.2:43113"
        bad_input([fw, "--udp"], "--config FILE is required", "fw without --config")
        bad_input([fw, "--udp", "--config", "/nonexistent/fw.json"], "/nonexistent/fw.json", "fw: missing config file")
        bad_input([fw, "--udp", "--config", cfg, "--json", "/nonexistent/x.json"], "--json /nonexistent/x.json",
                  "fw: --json in a missing directory")
        bad_input([fw, "--config", cfg, "--bus", "arm=" + udp, "--bus", "arm=udp://239.74.163.2:43117"],
                  "--bus arm= given more than once", "fw: duplicate --bus arm=")

        # gripkit vision: a directory of bad files gives no measurement: exit 2 naming the first bad file.
        corrupt = os.path.join(d, "corrupt")
        os.mkdir(corrupt)
        for i in range(2):
            for side in ("left", "right"):
                write(f"corrupt/{side}_{i:06d}.png", b"\x89PNG\r\n\x1a\nnot really a png")
        bad_input([gripkit, "vision", "--camera", corrupt, "--scenario", "servo-calib-error", "-q"],
                  "left_000000.png does not decode", "vision: directory of corrupt PNGs")
        bad_input([gripkit, "vision", "--camera", corrupt, "--scenario", "servo-calib-error", "--json", "/nonexistent/v.json"],
                  "--json /nonexistent/v.json: cannot open", "vision: --json in a missing directory")
        unpaired = os.path.join(d, "unpaired")
        os.mkdir(unpaired)
        write("unpaired/left_000001.png", tiny_png())
        bad_input([gripkit, "vision", "--camera", unpaired, "--scenario", "servo-calib-error", "-q"],
                  "left_000001.png has no right_000001 partner", "vision: unpaired image")

        # CAN tools.
        log = write("err.log", "(0.000000) can0 123#00\n(0.001000) can0 3FFFFFFF#00\n")
        bad_input([gripkit, "can", "play", "--bus", "udp://", log], log + ":2: id exceeds 1FFFFFFF, the largest 29-bit id",
                  "can play: id 3FFFFFFF")
        bad_input([gripkit, "can", "send", "--bus", "udp://", "3FFFFFFF#00"], "id exceeds 1FFFFFFF", "can send: id 3FFFFFFF")
        bad_input([gripkit, "can", "dump", "--bus", "inproc:"], "inproc", "can dump --bus inproc:")
        bad_input([gripkit, "can", "dump", "--bus", "inproc:arm", "--timeout", "0.1"], "only inside one process",
                  "can dump --bus inproc:arm")

        # Output paths.
        bad_input([gripkit, "demo", "--out", "/proc/x"], "demo: --out /proc/x: not a writable directory", "demo --out /proc/x")

    print("cli_input:", "FAILED" if failures else "PASS", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
