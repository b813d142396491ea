#!/usr/bin/python3
"""tools/gripkit-dask on a real Dask cluster on 127.0.0.1: a dask-scheduler and two dask-worker processes
(free ports chosen here, all killed at the end, also on failure).

Checks that the merged result of 4 shards equals a serial generate (`gripkit dataset merge` of the serial
file, then `gripkit dataset diff` against the merged file: exit 0), the same with a LocalCluster, and that
a failing generate is exit 1 naming each shard with its stderr.
With --fixture FIXTURE the workers' `gripkit dataset generate` is trial_fixture (sample records, no
simulator) and everything else the real gripkit; without it, the real `gripkit dataset generate`.
Usage: dask_cluster.py DRIVER GRIPKIT [--fixture TRIAL_FIXTURE] -- GENERATE ARGS...
"""
import os
import pathlib
import signal
import socket
import subprocess
import sys
import tempfile
import time

failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(*cmd):
    r = subprocess.run([str(c) for c in cmd], text=True, capture_output=True, timeout=240)
    print("+", " ".join(str(c) for c in cmd), "->", r.returncode, flush=True)
    if r.returncode != 0:
        print(r.stdout + r.stderr, flush=True)
    return r


def wait_for_workers(address, count, deadline_s):
    from distributed import Client

    with Client(address, timeout="30s") as client:
        client.wait_for_workers(count, timeout=deadline_s)
        return len(client.scheduler_info()["workers"])


def main():
    argv = sys.argv[1:]
    at = argv.index("--") if "--" in argv else len(argv)
    ours, generate = argv[:at], argv[at + 1:]
    driver, real_gripkit = ours[0], ours[1]
    fixture = ours[ours.index("--fixture") + 1] if "--fixture" in ours else None
    procs = []
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = pathlib.Path(tmp_name)
        gripkit = real_gripkit
        if fixture:
            gripkit = tmp / "gripkit"
            gripkit.write_text("#!/bin/sh\n"
                               f"if [ \"$1\" = dataset ] && [ \"$2\" = generate ]; then shift 2; exec {fixture} \"$@\"; fi\n"
                               f"exec {real_gripkit} \"$@\"\n")
            gripkit.chmod(0o755)
        try:
            port = free_port()
            address = f"tcp://127.0.0.1:{port}"
            common = dict(cwd=tmp, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
            procs.append(subprocess.Popen(["dask-scheduler", "--host", "127.0.0.1", "--port", str(port),
                                           "--no-dashboard", "--no-show"], **common))
            for _ in range(2):
                procs.append(subprocess.Popen(["dask-worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                                               "--nworkers", "1", "--no-dashboard", "--local-directory",
                                               str(tmp)], **common))
            check(wait_for_workers(address, 2, 60) == 2, f"scheduler at {address} has two workers")

            serial = tmp / "serial.h5"
            check(run(gripkit, "dataset", "generate", *generate, "--out", serial).returncode == 0, "serial generate")
            check(run(real_gripkit, "dataset", "merge", serial, "--out", tmp / "serial-sorted.h5").returncode == 0,
                  "serial file merged (sorted)")

            merged = tmp / "merged.h5"
            r = run(driver, "--scheduler", address, "--shards", "4", "--out", merged, "--gripkit", gripkit, "--",
                    *generate)
            check(r.returncode == 0 and r.stdout.count(" done on ") == 4, "driver: 4 shards done on the cluster")
            check(all((tmp / "merged.h5.shards" / f"shard-{i}.h5").exists() for i in range(4)), "shard files kept")
            r = run(real_gripkit, "dataset", "diff", tmp / "serial-sorted.h5", merged)
            check(r.returncode == 0, f"merged shards equal the serial run: {r.stdout.strip()}")

            local = tmp / "local.h5"
            r = run(driver, "--workers", "2", "--shards", "3", "--out", local, "--gripkit", gripkit, "--", *generate)
            check(r.returncode == 0, "driver with a LocalCluster")
            r = run(real_gripkit, "dataset", "diff", tmp / "serial-sorted.h5", local)
            check(r.returncode == 0, f"LocalCluster result equals the serial run: {r.stdout.strip()}")

            r = run(driver, "--scheduler", address, "--shards", "2", "--out", tmp / "bad.h5", "--gripkit", gripkit,
                    "--", *generate, "--no-such-option")
            check(r.returncode == 1 and "shard 0/2 failed" in r.stderr and "shard 1/2 failed" in r.stderr
                  and "not expected" in r.stderr and not (tmp / "bad.h5").exists(),
                  f"a failing generate is exit 1 naming each shard and its stderr: {r.stderr.strip()[:300]!r}")
            r = run(driver, "--scheduler", f"tcp://127.0.0.1:{free_port()}", "--connect-timeout", "2", "--shards",
                    "2", "--out", tmp / "x.h5", "--gripkit", gripkit, "--", *generate)
            check(r.returncode == 2 and "cannot reach the scheduler" in r.stderr, "an unreachable scheduler is exit 2")
            r = run(driver, "--shards", "2", "--out", tmp / "x.h5", "--", "--shard", "0/2")
            check(r.returncode == 2, "--shard after -- is refused")
        finally:
            for p in reversed(procs):
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGTERM)
            deadline = time.monotonic() + 10
            for p in procs:
                try:
                    p.wait(timeout=max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
    if failures:
        print(f"{len(failures)} checks failed", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
