#!/usr/bin/env python3
"""The command-line contract of gripkit run, gripkit grasp and gripkit-fw (no multicast: lockstep runs on
in-process buses, and every gripkit grasp / gripkit-fw call here is refused before a bus is opened).

Usage: cli_hil.py GRIPKIT GRIPKIT_FW SOURCE_DIR
"""
import json
import os
import re
import subprocess
import sys
import tempfile


class Failed(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Failed(what)
    print("ok:", what, flush=True)


def run(*argv, timeout=120):
    p = subprocess.run(list(argv), capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def bad_input(argv, what):
    rc, out, err = run(*argv)
    lines = [l for l in err.splitlines() if l.strip()]
    check(rc == 2 and len(lines) == 1, f"{what}: exit 2 with one line ({rc}: {err.strip()[:120]})")


def main():
    gripkit, fw, src = sys.argv[1:4]
    # gripkit run: lists.
    rc, out, _ = run(gripkit, "run", "--list-scenarios")
    names = {l.split()[0] for l in out.splitlines() if l.strip()}
    check(rc == 0 and {"pick-box", "pick-cylinder", "pick-empty", "pick-slippery", "pick-collision"} <= names,
          "run --list-scenarios lists the pick scenarios")
    rc, out, _ = run(gripkit, "run", "--list-faults")
    for kind in ("drop", "burst", "delay", "silent", "busoff", "babble", "corrupt", "estop", "vision-stale"):
        check(rc == 0 and re.search(rf"^\s+{kind}[:@]", out, re.M), f"run --list-faults describes {kind}")
    # gripkit run: bad input.
    bad_input([gripkit, "run", "--scenario", "no-such-scenario", "--json", "/dev/null"], "unknown scenario")
    bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--fault", "explode@1"], "unknown fault kind")
    bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--fault", "drop:arm@x"], "bad fault time")
    bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--fault", "drop:wheel@1"], "unknown bus")
    bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--fault", "corrupt:hand@1:nan"],
              "value corruption on a bus without devices")
    bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--fault", "silent:arm.42@1"],
              "fault on a node that does not exist")
    bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--duration", "-1"], "negative duration")
    bad_input([gripkit, "run", "--scenario", "pick-box"], "missing --json")
    with tempfile.TemporaryDirectory() as d:
        cfg = os.path.join(d, "bad.json")
        open(cfg, "w").write('{"arm": {"sync_rate_hz": 5000}}')
        bad_input([gripkit, "run", "--scenario", "pick-box", "--json", "/dev/null", "--config", cfg], "refused firmware parameters")
        # A short real run: the JSON contract and the bus logs.
        out_json, logs = os.path.join(d, "out.json"), os.path.join(d, "logs")
        bad_input([gripkit, "run", "--scenario", "pick-empty", "--json", "/dev/null", "--fault", "vision-stale@1.0"],
                  "vision fault on a scenario without a camera")
        rc, out, err = run(gripkit, "run", "--scenario", "pick-empty", "--json", out_json, "--log-dir", logs, "--progress", "2",
                           "--fault", "delay:tool@1.0-2.0:1ms", "--expect", "empty")
        check(rc == 0, f"run pick-empty exits 0 ({err.strip()[:200]})")
        check("gripkit run: t=" in out and "rtf" in out, "run prints progress lines")
        r = json.load(open(out_json))
        for key in ("outcome", "faults", "lift_height_m", "duration_s", "ticks", "heap_allocations_after_configure",
                    "bus_logs", "real_time_factor", "tick_cost_us", "phases", "buses", "reserved_faults"):
            check(key in r, f"JSON has {key}")
        check(r["outcome"] == "empty", f"pick-empty comes out empty ({r['outcome']})")
        check(r["heap_allocations_after_configure"] == 0, "no heap allocation in any firmware tick")
        check(r["ticks"] > 5000 and r["real_time_factor"] > 0, f"{r['ticks']} ticks at rtf {r['real_time_factor']:.2f}")
        check(r["reserved_faults"] == [], "no fault kind is reserved any more")
        hl = r["host_link"]
        check(hl["session"] != 0 and hl["heartbeats_sent"] > 30 and hl["host_counter"] >= hl["heartbeats_sent"] - 1,
              f"run JSON: the authenticated host link with Heartbeats ({hl})")
        check(all(v == 0 for v in list(hl["firmware_rejected"].values()) + list(hl["host_rejected"].values())),
              "run JSON: nothing refused on either side")
        line = re.compile(r"^\(\d+\.\d{6}\) (arm|tool|host|hand) [0-9A-F]{3,8}#[0-9A-F]*$")
        for bus in ("arm", "tool", "host"):
            path = r["bus_logs"].get(bus, "")
            check(os.path.isfile(path), f"bus log {bus} written")
            first = open(path).readline().strip()
            check(line.match(first) is not None, f"{bus} log is candump -L ({first})")
        # --expect: exit 1 with one line when the outcome differs (the JSON is still written), 2 for a bad name.
        short = os.path.join(d, "short.json")
        rc, _, err = run(gripkit, "run", "--scenario", "pick-box", "--json", short, "--no-grasp", "--duration", "0.5", "-q",
                         "--expect", "stable")
        lines = [l for l in err.splitlines() if l.strip()]
        check(rc == 1 and len(lines) == 1 and "expected stable" in err and os.path.isfile(short),
              f"--expect stable on an incomplete run: exit 1, one line, JSON written ({rc}: {err.strip()[:120]})")
        bad_input([gripkit, "run", "--scenario", "pick-box", "--json", short, "--expect", "fine"], "--expect with no outcome name")
    # gripkit grasp: bad input (refused before any bus is opened).
    pose = "0.487,0.109,0.075,3.14159,0,-1.5708"
    host = "host=udp://239.74.163.2:43116"
    bad_input([gripkit, "grasp", "--bus", host, "--pose", "1,2,3", "--width", "0.05", "--json", "/dev/null"], "grasp: short pose")
    bad_input([gripkit, "grasp", "--bus", host, "--pose", pose, "--width", "0", "--json", "/dev/null"], "grasp: zero width")
    bad_input([gripkit, "grasp", "--bus", host, "--pose", pose, "--width", "0.05", "--force", "-3", "--json", "/dev/null"],
              "grasp: negative force")
    bad_input([gripkit, "grasp", "--bus", "arm=udp://239.74.163.2:43113", "--pose", pose, "--width", "0.05", "--json", "/dev/null"],
              "grasp: not the host bus")
    bad_input([gripkit, "grasp", "--bus", "host=udp://10.0.0.1:5", "--pose", pose, "--width", "0.05", "--json", "/dev/null"],
              "grasp: not a multicast group")
    bad_input([gripkit, "grasp", "--bus", host, "--pose", pose, "--json", "/dev/null"], "grasp: missing --width")
    with tempfile.TemporaryDirectory() as d:
        short_key = os.path.join(d, "short-key.json")
        open(short_key, "w").write('{"host": {"key": "0123456789abcdef"}}')
        bad_input([gripkit, "grasp", "--bus", host, "--pose", pose, "--width", "0.05", "--json", "/dev/null", "--config",
                   short_key], "grasp: a host.key that is not 32 hex digits")
        rc, _, err = run(gripkit, "grasp", "--bus", host, "--pose", pose, "--width", "0.05", "--json", "/dev/null",
                         "--config", short_key)
        check("host.key" in err and "0123456789abcdef" not in err, "the key error names host.key and does not echo it")
        bad_input([fw, "--udp", "--config", short_key], "fw: a host.key that is not 32 hex digits")
    rc, out, _ = run(gripkit, "grasp", "--help")
    check(rc == 0 and "--config" in out and "host.key" in out, "grasp --help describes --config")
    # gripkit-fw: bad input.
    cell = os.path.join(src, "config/firmware/sim-cell.json")
    bad_input([fw], "fw: no --config")
    bad_input([fw, "--config", cell], "fw: no buses")
    bad_input([fw, "--config", cell, "--bus", "wheel=udp://239.74.163.2:43113"], "fw: unknown bus name")
    bad_input([fw, "--config", cell, "--bus", "arm=inproc:arm"], "fw: inproc bus")
    bad_input([fw, "--udp", "--config", cell, "--period-us", "333"], "fw: period that does not divide 1 s")
    bad_input([fw, "--udp", "--config", "/no/such/file.json"], "fw: missing config file")
    bad_input([fw, "--udp", "--config", cell, "--priority", "0"], "fw: bad priority")
    rc, out, _ = run(fw, "--help")
    check(rc == 0 and "--period-us" in out and "--stats" in out, "fw --help")
    print("PASS")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Failed as e:
        print("FAILED:", e)
        sys.exit(1)
