#!/usr/bin/env python3
"""Checks the unit-suffix convention of identifiers and parameter/scenario keys.

Units are lowercase suffixes: _m, _m_s, _m_s2, _rad, _rad_s, _rad_s2, _s, _ms, _ns, _hz, _n, _n_m, _a,
_kg, _pa, _j; _per_ only joins a compound ratio that has no short form (_n_per_a, _n_m_per_rad, _gain_per_s).
Refused dialects: mps / radps / rps, _m_per_s and _rad_per_s, _nm for newton-metres, and uppercase unit
suffixes (_N, _Nm, _A, _Hz, _Pa, _J).
A line may be exempted with a comment `gk-allow(units): <reason>`; the reason is required.
Scans C++, JSON, Python, CMake and Markdown files of firmware/, hal/, sim/, host/, tools/, tests/, config/
and docs/ (not tests/check, whose test data spells the refused dialects). Exit 1 names each offending identifier with file and line.
Usage: units.py REPO_ROOT
"""
import pathlib
import re
import sys

SCANNED = ["firmware", "hal", "sim", "host", "tools", "tests", "config", "docs"]
EXEMPT = ["tests/check"]  # the checks' own tests spell the refused dialects
SUFFIXES = {".cpp", ".hpp", ".h", ".cc", ".json", ".py", ".cmake", ".md"}
# An identifier: starts with a lowercase letter (CamelCase types and kConstants are not unit-carrying).
IDENT = re.compile(r"\b[a-z][A-Za-z0-9_]*\b")
# token = one '_'-separated unit token of an identifier; each rule sees "_" + the rest of the identifier.
DIALECTS = [
    (re.compile(r"_(mps|mps2|radps|radps2|rps|rps2)(?=_|$)"), "use _m_s / _m_s2 / _rad_s / _rad_s2"),
    (re.compile(r"_(m|rad)_per_s2?(?=_|$)"), "use _m_s / _rad_s (no _per_ for a plain rate)"),
    (re.compile(r"_nm(?=_|$)"), "use _n_m for newton-metres"),
    (re.compile(r"_(N|Nm|Hz|Pa|J|kN|kHz|mA)(?=_|$)"), "unit suffixes are lowercase"),
    (re.compile(r"(current|_per)_A(?=_|$)"), "unit suffixes are lowercase (_a)"),
]


ALLOW = re.compile(r"gk-allow\(units\):\s*\S")


def offences(text):
    for lineno, line in enumerate(text.splitlines(), 1):
        if ALLOW.search(line):
            continue
        for m in IDENT.finditer(line):
            name = m.group(0)
            if "_" not in name:
                continue
            for rule, hint in DIALECTS:
                if rule.search(name):
                    yield lineno, name, hint
                    break


def scanned_files(root):
    me = pathlib.Path(__file__).resolve()
    for top in SCANNED:
        for path in sorted((root / top).rglob("*")):
            rel = path.relative_to(root).as_posix()
            if path.suffix in SUFFIXES and path.is_file() and path.resolve() != me and \
                    not any(rel.startswith(e + "/") for e in EXEMPT):
                yield rel, path


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    count = 0
    for rel, path in scanned_files(root):
        for lineno, name, hint in offences(path.read_text(errors="replace")):
            print(f"unit suffix: {rel}:{lineno}: {name}: {hint}", file=sys.stderr)
            count += 1
    if count:
        print(f"{count} identifier(s) outside the unit-suffix convention (tools/check/units.py)", file=sys.stderr)
    return 1 if count else 0


if __name__ == "__main__":
    sys.exit(main())
