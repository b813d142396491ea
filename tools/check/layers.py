#!/usr/bin/env python3
"""Checks gripkit's layer dependency graph from #include lines.

Every source file belongs to the deepest folder listed in LAYERS that contains it. A quoted include
of another gripkit folder is allowed only along the edges in ALLOWED. Exit 1 names each forbidden edge.
Usage: layers.py REPO_ROOT
"""
import pathlib
import re
import sys

# Folder -> folders it may include (besides itself). Keep docs/architecture.md in step.
HAL_LOW = ["hal/base", "hal/api", "hal/protocol"]
ALLOWED = {
    "hal/base": [],
    "hal/api": ["hal/base"],
    "hal/protocol": ["hal/base", "hal/api"],
    "hal/devices": HAL_LOW,
    "hal/backends/inproc": HAL_LOW,
    "hal/backends/os": ["hal/base"],
    "hal/backends/udp": HAL_LOW + ["hal/backends/os"],
    "hal/backends/socketcan": HAL_LOW + ["hal/backends/os"],
    "hal/backends": HAL_LOW + ["hal/backends/inproc", "hal/backends/udp", "hal/backends/socketcan"],
    "hal/platform": ["hal/base"],
    "firmware/control": ["hal/base"],
    "firmware/runtime": HAL_LOW + ["hal/devices", "firmware/control"],
    "sim/plant": ["hal/base"],
    "sim/devices": HAL_LOW + ["sim/plant"],
    "sim/lockstep": HAL_LOW + ["hal/devices", "hal/backends/inproc", "hal/backends", "hal/platform",
                                "firmware/control", "firmware/runtime", "sim/plant", "sim/devices"],
    "host": HAL_LOW + ["firmware/control"],
}
# Folders that may include anything of gripkit.
FREE = ["tools", "tests"]
LAYERS = sorted(ALLOWED, key=len, reverse=True)
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".cc"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def layer_of(rel: str):
    for layer in LAYERS:
        if rel == layer or rel.startswith(layer + "/"):
            return layer
    return None


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    violations = []
    for path in sorted(root.rglob("*")):
        if path.suffix not in SOURCE_SUFFIXES or not path.is_file():
            continue
        rel = path.relative_to(root).as_posix()
        if rel.startswith("build") or "/build" in rel.split("/")[0]:
            continue
        if any(rel.startswith(f + "/") for f in FREE):
            continue
        src_layer = layer_of(rel)
        if src_layer is None:
            continue
        for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if any(target.startswith(f + "/") for f in FREE):
                violations.append(f"{rel}:{lineno}: {src_layer} -> {target.split('/')[0]} is forbidden")
                continue
            dst_layer = layer_of(target)
            if dst_layer is None or dst_layer == src_layer:
                continue
            # host sub-folders may include each other.
            if src_layer == "host" and dst_layer == "host":
                continue
            if dst_layer not in ALLOWED[src_layer]:
                violations.append(f"{rel}:{lineno}: {src_layer} -> {dst_layer} is forbidden ({target})")
    for v in violations:
        print(f"layer violation: {v}", file=sys.stderr)
    if violations:
        print(f"{len(violations)} forbidden include edge(s); see docs/architecture.md", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
