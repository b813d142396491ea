#!/usr/bin/env python3
"""Docs, code comments and help texts describe the system as it is.

Usage: docs_as_is.py ROOT

Scans README.md and docs/**/*.md (whole text), the comments and string literals of C++, Python, shell and
CMake sources (and of the scripts in tools/) and the comments of config/**/*.txt, for
  - references to documents outside the repository: design-document citations ("DESIGN", "DESIGN 8A"),
    "../shared/" paths, issue numbers ("issue 7", "#13"), "the source report";
  - run-log residue: commit hashes (`c8d9d08`, "commit 1a2b3c4"), times of day ("15:30 UTC",
    "the tree of 15:30"), dates and timestamps ("2026-12-13", "2026-12-13T13:05:52Z"), "UTC".
Papers are cited by author and title in docs/references.md instead. Commit hashes, dates, "UTC" and "#N" are
only recognised in prose and comments, so protocol constants, test vectors and timestamp formats in code
are not affected; build code may name the shared test data (../shared/data/), which is a file, not a document.
Prints one line per finding (path:line: [rule] text) to stderr; exit 1 if any, else 0.
"""
import pathlib
import re
import sys

SELF = {"tools/check/docs_as_is.py", "tests/check/test_docs_as_is.py"}  # they spell the patterns out
SKIP_DIRS = {"build", ".git", "node_modules", "figures", "fixtures", "corpus"}
CODE_EXT = {".cpp", ".hpp", ".h", ".cc", ".py", ".cmake", ".sh"}

# Rules for any text (prose, comments, strings).
TEXT_RULES = [
    ("design-doc", re.compile(r"\bDESIGN(\.md)?\b")),
    ("external-path", re.compile(r"\.\./shared\b")),
    ("external-doc", re.compile(r"\b(?:can-protocols|style-anchors)\.md\b")),
    ("issue-number", re.compile(r"\b(?:issues?|tickets?|PRs?|pull requests?)\s*#?\d+\b", re.I)),
    ("source-report", re.compile(r"\bsource report\b", re.I)),
    ("time-of-day", re.compile(r"\b\d{1,2}:\d{2}(?::\d{2})?\s*UTC\b")),
    ("time-of-day", re.compile(r"\b(?:tree|run|table|build|session|state) (?:of|at) \d{1,2}:\d{2}\b")),
]
DATA_PATH = re.compile(r"\.\./shared/data/")
# A commit hash: 7..12 lowercase hex digits with at least one letter and one digit quoted in backticks,
# 7..12 in backticks after "fixed in", "on", "tree" ..., or 7..40 after the word "commit".
# Rules for prose and comments only (code strings may hold timestamp formats and test data).
COMMENT_RULES = [
    ("time-of-day", re.compile(r"\bUTC\b")),
    ("date", re.compile(r"\b20\d\d-[01]\d-[0-3]\d(?:T\d\d:\d\d(?::\d\d)?Z?)?\b")),
    ("issue-number", re.compile(r"(?:^|[\s(\[,;])#\d+\b(?! SMP)")),
    ("commit-hash", re.compile(r"`(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,12}`")),
    ("commit-hash", re.compile(r"\bcommits?\s+`?[0-9a-f]{7,40}\b", re.I)),
    ("commit-hash", re.compile(r"\b(?:fixed|landed|introduced|tree|on|by|in|since|before|after)\s+`[0-9a-f]{7,12}`")),
]


def cpp_parts(text):
    """Yields (line, kind, content) for each comment ('comment') and string literal ('string')."""
    i, line, n = 0, 1, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            yield line, "comment", text[i + 2:j]
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j
            for k, part in enumerate(text[i + 2:j].split("\n")):
                yield line + k, "comment", part
            line += text.count("\n", i, j)
            i = j + 2
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            k = text.find("(", i)
            delim = ")" + text[i + 2:k] + '"'
            j = text.find(delim, k)
            j = n if j < 0 else j
            for m, part in enumerate(text[k + 1:j].split("\n")):
                yield line + m, "string", part
            line += text.count("\n", i, j)
            i = j + len(delim)
        elif c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            yield line, "string", text[i + 1:j]
            i = j + 1
        else:
            if c == "\n":
                line += 1
            i += 1


def hash_parts(text, comment_char):
    """Yields (line, kind, content) for '#' comments and quoted strings of Python/CMake/config text."""
    for no, raw in enumerate(text.split("\n"), 1):
        in_str, start, quote = False, 0, ""
        for k, ch in enumerate(raw):
            if in_str:
                if ch == quote and raw[k - 1] != "\\":
                    yield no, "string", raw[start:k]
                    in_str = False
            elif ch in "\"'":
                in_str, start, quote = True, k + 1, ch
            elif ch == comment_char:
                yield no, "comment", raw[k + 1:]
                break
        if in_str:
            yield no, "string", raw[start:]


def findings(path, rel):
    text = path.read_text(encoding="utf-8", errors="replace")
    suffix = path.suffix
    if suffix == ".md":
        parts = ((no, "comment", s) for no, s in enumerate(text.split("\n"), 1))
    elif suffix in (".cpp", ".hpp", ".h", ".cc"):
        parts = cpp_parts(text)
    elif suffix in (".py", ".cmake", ".sh", "") or path.name == "CMakeLists.txt":
        parts = hash_parts(text, "#")
    elif suffix == ".txt":
        parts = ((no, "comment", s[s.index("#") + 1:]) for no, s in enumerate(text.split("\n"), 1) if "#" in s)
    else:
        return
    for no, kind, content in parts:
        rules = TEXT_RULES + (COMMENT_RULES if kind == "comment" else [])
        for name, rx in rules:
            m = rx.search(content)
            if m and name == "external-path" and kind == "string" and DATA_PATH.search(content):
                continue  # build code naming the shared test data (a file, not a document)
            if m:
                yield f"{rel}:{no}: [{name}] {m.group(0).strip()!r} in: {content.strip()[:120]}"


def files(root):
    yield root / "README.md"
    for top in ("docs", "firmware", "hal", "sim", "host", "tools", "tests", "cmake", "config"):
        base = root / top
        if not base.is_dir():
            continue
        for p in sorted(base.rglob("*")):
            if any(part in SKIP_DIRS for part in p.relative_to(root).parts) or not p.is_file():
                continue
            if top == "docs" and p.suffix != ".md":
                continue
            if top == "config" and p.suffix != ".txt":
                continue
            if top == "tools" and not p.suffix and p.read_bytes()[:2] == b"#!":
                yield p  # a script (bash or python): '#' comments and quoted strings
                continue
            if p.suffix in CODE_EXT or p.suffix in (".md", ".txt") or p.name == "CMakeLists.txt":
                if p.suffix == ".txt" and top != "config" and p.name != "CMakeLists.txt":
                    continue
                yield p
    for p in sorted(root.glob("CMakeLists.txt")):
        yield p


def main():
    if len(sys.argv) != 2:
        print("usage: docs_as_is.py ROOT", file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1]).resolve()
    bad = []
    for p in files(root):
        if p.is_file() and p.relative_to(root).as_posix() not in SELF:
            bad.extend(findings(p, p.relative_to(root).as_posix()))
    for b in bad:
        print(b, file=sys.stderr)
    if bad:
        print(f"docs_as_is: {len(bad)} finding(s); state facts and cite papers in docs/references.md",
              file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
