#!/usr/bin/env python3
"""gripkit vision contract: socket source from gripkit-sim --camera-socket (recorded to a directory), the same
frames re-read from the directory give the same poses, a corrupt and a missing image are reported per frame
and counted, a bad calibration file is refused with the field named (exit 2), --help works."""
import json
import os
import subprocess
import sys
import tempfile
import time

gripkit, gripkit_sim = sys.argv[1], sys.argv[2]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


with tempfile.TemporaryDirectory() as tmp:
    sock = os.path.join(tmp, "cam.sock")
    rec = os.path.join(tmp, "rec")
    sim = subprocess.Popen([gripkit_sim, "--scenario", "servo-calib-error", "--camera-socket", sock, "--duration", "4",
                            "--realtime", "--bus", "arm=inproc", "--bus", "hand=inproc", "--bus", "tool=inproc",
                            "--bus", "host=inproc", "--quiet"])
    for _ in range(200):
        if os.path.exists(sock):
            break
        time.sleep(0.02)
    j1 = os.path.join(tmp, "socket.json")
    p = subprocess.run([gripkit, "vision", "--camera", "unix:" + sock, "--scenario", "servo-calib-error", "--record", rec,
                        "--json", j1, "--quiet"], capture_output=True, text=True, timeout=60)
    sim.wait(timeout=30)
    check(p.returncode == 0, f"socket run exit {p.returncode}: {p.stderr}")
    s = json.load(open(j1))
    check(s["frames"] >= 3, f"socket: {s['frames']} frames")
    check(s["measurements"] == s["frames"], f"socket: {s['measurements']} of {s['frames']} frames measured")
    ok = [f for f in s["per_frame"] if f["ok"]]
    for f in ok:
        check(f["markers_used"] >= 3 and f["quality"] > 0.3, f"socket frame {f['frame']}: {f}")
    # The arm holds still before the firmware enables it: every measured hand pose within a few mm.
    xs = [f["hand"]["position_m"] for f in ok]
    spread = max(max(abs(a[i] - b[i]) for i in range(3)) for a in xs for b in xs) if xs else 1.0
    check(spread < 0.01, f"socket: hand positions spread {spread:.4f} m")
    # servo-calib-error has object markers: the target is the measured object pose * the planned
    # object->grasp transform, within a few mm of the planned grasp (the box has not moved).
    check(s["target_source"] == "object-markers", f"socket: target_source {s['target_source']}")
    planned = s["target"]["position_m"]
    for f in ok:
        check("object" in f and "target" in f, f"socket frame {f['frame']}: no object / target")
        e = max(abs(f["target"]["position_m"][i] - planned[i]) for i in range(3))
        check(e < 0.004, f"socket frame {f['frame']}: measured target {e * 1e3:.2f} mm off the planned grasp")

    # Re-read from the directory; break one left image and remove one right image.
    names = sorted(n for n in os.listdir(rec) if n.startswith("left_"))
    check(len(names) == s["frames"], f"recorded {len(names)} pairs of {s['frames']}")
    corrupt_id = names[1][5:-4]
    missing_id = names[2][5:-4]
    with open(os.path.join(rec, "left_" + corrupt_id + ".png"), "wb") as fh:
        fh.write(b"\x89PNG\r\n\x1a\nnot really a png")
    os.remove(os.path.join(rec, "right_" + missing_id + ".png"))
    j2 = os.path.join(tmp, "dir.json")
    p = subprocess.run([gripkit, "vision", "--camera", rec, "--scenario", "servo-calib-error", "--json", j2],
                       capture_output=True, text=True, timeout=60)
    check(p.returncode == 0, f"dir run exit {p.returncode}: {p.stderr}")
    check(f"frame {corrupt_id}: corrupt-image (left_{corrupt_id}.png does not decode)" in p.stdout, "corrupt frame line")
    check(f"frame {missing_id}: missing-image (right image missing)" in p.stdout, "missing frame line")
    d = json.load(open(j2))
    check(d["frames"] == len(names), f"dir: {d['frames']} frames")
    check(d["failures"]["corrupt-image"] == 1 and d["failures"]["missing-image"] == 1, f"dir failures {d['failures']}")
    check(d["measurements"] == len(names) - 2, f"dir: {d['measurements']} measurements")
    by_id = {f["recorded"]: f for f in s["per_frame"] if "recorded" in f}
    same = 0
    for f in d["per_frame"]:
        if f["ok"] and f["frame"] in by_id:
            a, b = f["hand"]["position_m"], by_id[f["frame"]]["hand"]["position_m"]
            check(max(abs(a[i] - b[i]) for i in range(3)) < 1e-9, f"frame {f['frame']}: {a} vs {b}")
            same += 1
    check(same == len(names) - 2, f"{same} frames compared")

    # Calibration refused with the field named.
    bad = os.path.join(tmp, "bad.json")
    with open(bad, "w") as fh:
        json.dump({"left": {"width": 640, "height": 480, "fx": -800, "fy": 800, "cx": 320, "cy": 240},
                   "right": {"width": 640, "height": 480, "fx": 800, "fy": 800, "cx": 320, "cy": 240},
                   "right_from_left": {"rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "translation_m": [-0.12, 0, 0]}},
                  fh)
    p = subprocess.run([gripkit, "vision", "--camera", rec, "--calibration", bad], capture_output=True, text=True)
    check(p.returncode == 2, f"bad calibration exit {p.returncode}")
    check("left.fx: must be a finite number > 0" in p.stderr and len(p.stderr.strip().splitlines()) == 1,
          f"bad calibration message: {p.stderr!r}")
    p = subprocess.run([gripkit, "vision", "--camera", os.path.join(tmp, "nowhere"), "--scenario", "servo-calib-error"],
                       capture_output=True, text=True)
    check(p.returncode == 2 and "not a directory" in p.stderr, f"bad source: {p.returncode} {p.stderr!r}")
    p = subprocess.run([gripkit, "vision", "--help"], capture_output=True, text=True)
    check(p.returncode == 0 and "--camera" in p.stdout and "--bus" in p.stdout, "--help")

print("cli_vision:", "FAILED" if failures else "ok", f"({len(failures)} failures)")
sys.exit(1 if failures else 0)
