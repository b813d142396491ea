"""Checks for the Python command-line tests: check() prints one ok/FAIL line per expectation and counts the
failures, run() runs a command and echoes it with its exit code, one_line_error() expects an exit code and
a one-line error naming something, finish() exits 1 when any check failed."""
import subprocess
import sys

failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)


def run(*cmd, timeout=600):
    r = subprocess.run([str(c) for c in cmd], text=True, capture_output=True, timeout=timeout)
    print("+", " ".join(str(c) for c in cmd), "->", r.returncode, flush=True)
    if r.returncode not in (0, 2):
        print(r.stdout + r.stderr, flush=True)
    return r


def one_line_error(r, code, needle, what):
    lines = r.stderr.strip().splitlines()
    check(r.returncode == code and len(lines) == 1 and needle in lines[0],
          f"{what}: exit {r.returncode} (want {code}), stderr {r.stderr.strip()!r} names {needle!r}")


def finish():
    if failures:
        print(f"{len(failures)} checks failed", file=sys.stderr)
        sys.exit(1)
