#!/usr/bin/env python3
"""`gripkit can` command-line contract: --help everywhere, one-line errors with exit 2 on bad input,
busload figures of the default schedule. Sends nothing, so it needs no network namespace.
Usage: python3 cli_can.py PATH/TO/gripkit REPO_ROOT
"""
import json
import os
import subprocess
import sys
import tempfile


def run(*args):
    return subprocess.run([GRIPKIT, *args], capture_output=True, text=True, timeout=20)


def expect_usage_error(args, needle):
    r = run(*args)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, f"{args}: exit {r.returncode}, want 2 ({r.stderr!r})"
    assert len(lines) == 1 and needle in lines[0], f"{args}: want one line containing {needle!r}, got {r.stderr!r}"


def main():
    for sub in ("dump", "send", "play", "busload"):
        r = run("can", sub, "--help")
        assert r.returncode == 0 and "--" in r.stdout, f"can {sub} --help: {r.returncode} {r.stderr}"

    expect_usage_error(["can", "send", "--bus", "udp://", "123#XYZ"], "bad frame '123#XYZ'")
    expect_usage_error(["can", "send", "--bus", "udp://", "123#00", "800#00"], "bad frame '800#00'")
    expect_usage_error(["can", "send", "--bus", "tcp://1.2.3.4", "123#00"], "unknown scheme 'tcp'")
    expect_usage_error(["can", "dump", "--bus", "udp://10.1.2.3:5"], "not a multicast address")
    expect_usage_error(["can", "dump", "--bus", "udp://239.74.163.2:99999"], "port '99999'")
    expect_usage_error(["can", "dump", "--bus", "udp://", "--count", "-3"], "--count")
    expect_usage_error(["can", "dump", "--bus", "udp://", "--name", "a b"], "bad bus name")
    expect_usage_error(["can", "play", "--bus", "udp://", "/nonexistent.log"], "cannot read /nonexistent.log")
    r = run("can", "dump", "--bus", "socketcan://can0", "--timeout", "0.1")
    if r.returncode != 0:  # no AF_CAN (or no can0) here: a failure of the environment, exit 1
        assert r.returncode == 1 and "socketcan://can0" in r.stderr, r.stderr
    expect_usage_error(["can", "dump", "--bus", "inproc:arm", "--timeout", "0.1"], "only inside one process")

    schedule = os.path.join(ROOT, "config", "schedules", "default.txt")
    r = run("can", "busload", schedule)
    assert r.returncode == 0, r.stderr
    loads = {w[0]: (float(w[1]), w[2]) for w in (line.split() for line in r.stdout.splitlines()[2:])}
    want = {"arm": (3310.0, "36.3%"), "hand": (3996.0, "53.9%"), "tool": (3200.0, "33.2%"), "host": (1740.0, "23.5%")}
    assert loads == want, f"default schedule: {loads}"
    assert "warning" not in r.stderr, r.stderr
    r = run("can", "busload", "--json", "--bitrate", "500k", schedule)
    j = json.loads(r.stdout)
    by_bus = {b["bus"]: b for b in j["buses"]}
    assert j["bitrate"] == 500000 and by_bus["hand"]["over_budget"] and not by_bus["host"]["over_budget"], j
    assert abs(by_bus["arm"]["load_percent"] - 72.53) < 0.01, by_bus["arm"]
    assert "bus 'hand'" in r.stderr and "does not fit" in r.stderr, r.stderr
    # FD with BRS: a 64-byte frame at 1 kHz on 1M/5M.
    with tempfile.TemporaryDirectory() as tmp:
        fd = os.path.join(tmp, "fd.txt")
        with open(fd, "w") as f:
            f.write("hand 100 64 1000 fd brs\n")
        r = run("can", "busload", "--json", "--fd-bitrate", "5M", fd)
        load = json.loads(r.stdout)["buses"][0]["load_percent"]
        assert 14.0 < load < 20.0, load  # ~17 %: 169 us per frame (reference section 8)
        bad_lines = [
            ("arm 080 0", "expected 'bus id len rate_hz"),
            ("arm 80G 0 250", "id '80G' is not hex"),
            ("arm 800 0 250", "does not fit 11 bits; add 'ext'"),
            ("arm 20000000 0 250 ext", "does not fit 29 bits"),
            ("arm 080 9 250", "needs 'fd'"),
            ("arm 080 13 250 fd", "not a CAN FD length"),
            ("arm 080 8 0", "must be > 0 Hz"),
            ("arm 080 8 fast", "is not a number"),
            ("arm 080 8 250 brs", "'brs' needs 'fd'"),
            ("arm 080 8 250 ext ext", "given twice"),
            ("arm 080 8 250 turbo", "unknown flag 'turbo'"),
        ]
        for line, needle in bad_lines:
            path = os.path.join(tmp, "bad.txt")
            with open(path, "w") as f:
                f.write("# header\n\narm 080 0 250\n" + line + "\n")
            expect_usage_error(["can", "busload", path], f"{path}:4: ")
            expect_usage_error(["can", "busload", path], needle)
        empty = os.path.join(tmp, "empty.txt")
        open(empty, "w").write("# nothing\n")
        expect_usage_error(["can", "busload", empty], "no frames")
    expect_usage_error(["can", "busload", "--bitrate", "2M", schedule], "--bitrate '2M'")
    expect_usage_error(["can", "busload", "--fd-bitrate", "fast", schedule], "--fd-bitrate 'fast'")
    print("ok: gripkit can CLI contract")


if __name__ == "__main__":
    GRIPKIT, ROOT = sys.argv[1], sys.argv[2]
    main()
