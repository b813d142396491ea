#!/usr/bin/env python3
"""Checks gripkit's layer dependency graph from #include lines, and that tools/ holds no library.

Every source file belongs to the deepest folder listed in LAYERS that contains it. A quoted include
of another gripkit folder is allowed only along the edges in ALLOWED. tools/ may include anything but
tests/; tests/ may include anything; nothing else includes tools/ or tests/. No CMake file under tools/
defines a library (add_library or gk_library): libraries live in their layer. Exit 1 names each violation.
Usage: layers.py REPO_ROOT
"""
import pathlib
import re
import sys

# Folder -> folders it may include (besides itself). Keep docs/architecture.md in step.
HAL_LOW = ["hal/base", "hal/api", "hal/protocol"]
HOST_BASE = HAL_LOW + ["firmware/control", "host/link"]
SIM_LOCKSTEP = HAL_LOW + ["hal/devices", "hal/backends/inproc", "hal/backends", "hal/platform",
                          "firmware/control", "firmware/runtime", "sim/plant", "sim/devices", "host/link"]
SIM_ALL = SIM_LOCKSTEP + ["sim/lockstep"]
SCENARIO_BASE = SIM_ALL + ["sim/session", "support/alloc_counter"]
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
    "sim/lockstep": SIM_LOCKSTEP,
    "support/alloc_counter": [],
    # The host side of the host link: hal only, so a host that talks to a robot links no simulator.
    "host/link": HAL_LOW,
    # host/*: each sub-folder may use HOST_BASE and the host sub-folders listed; "host" is the rule of a
    # sub-folder not listed here.
    "host": HOST_BASE,
    "host/perception": HOST_BASE,
    "host/decomposition": HOST_BASE,
    "host/quality": HOST_BASE,
    "host/grasp": HOST_BASE + ["host/decomposition", "host/quality"],
    "host/pipeline": HOST_BASE + ["host/perception", "host/decomposition", "host/grasp", "host/quality"],
    "host/tactile": HOST_BASE + ["host/decomposition"],
    "host/vision": HOST_BASE,
    "host/dataset": HOST_BASE,
    "host/learn": HOST_BASE + ["host/dataset", "host/decomposition", "host/grasp", "host/quality"],
    # sim/session: the lockstep session framework; sim/scenarios/<feature>: one session per feature, joining
    # the simulator with the host planners ("sim/scenarios" is the rule of a feature not listed here).
    "sim/session": SIM_ALL + ["support/alloc_counter"],
    "sim/scenarios": SCENARIO_BASE,
    "sim/scenarios/vision": SCENARIO_BASE + ["host/vision"],
    "sim/scenarios/servo": SCENARIO_BASE + ["sim/scenarios/vision"],
    "sim/scenarios/grasp": SCENARIO_BASE + ["sim/scenarios/vision", "sim/scenarios/servo"],
    "sim/scenarios/explore": SCENARIO_BASE + ["host/tactile", "host/decomposition"],
    "sim/scenarios/demo": SCENARIO_BASE + ["host/pipeline", "host/perception", "host/decomposition",
                                           "host/grasp", "host/quality"],
    # sim/trials: grasp trials (object set, grasp sources, the trial runner and its labels) over the session
    # framework and the host planners.
    "sim/trials": SCENARIO_BASE + ["host/dataset", "host/learn", "host/quality", "host/grasp", "host/perception",
                                   "host/pipeline", "host/decomposition"],
}
# tools/ may include anything but tests/; tests/ may include anything.
FREE = ["tools", "tests"]
FREE_EXCEPT = {"tools": ["tests"]}
# CMake files under tools/ may not define a library.
LIBRARY = re.compile(r"^\s*(add_library|gk_library)\s*\(", re.MULTILINE)
LAYERS = sorted(ALLOWED, key=len, reverse=True)
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".cc"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def layer_of(rel: str):
    for layer in LAYERS:
        if rel == layer or rel.startswith(layer + "/"):
            return layer
    return None


def free_layer(rel: str):
    return next((f for f in FREE if rel.startswith(f + "/")), None)


def tool_libraries(root: pathlib.Path):
    """Library targets defined by CMake files under tools/."""
    found = []
    tools = root / "tools"
    if not tools.is_dir():
        return found
    for path in sorted(tools.rglob("*")):
        if not path.is_file() or not (path.name == "CMakeLists.txt" or path.suffix == ".cmake"):
            continue
        text = path.read_text(errors="replace")
        for m in LIBRARY.finditer(text):
            lineno = text.count("\n", 0, m.start()) + 1
            rel = path.relative_to(root).as_posix()
            found.append(f"{rel}:{lineno}: {m.group(1)} in tools/ (libraries belong in their layer)")
    return found


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    violations = tool_libraries(root)
    for path in sorted(root.rglob("*")):
        if path.suffix not in SOURCE_SUFFIXES or not path.is_file():
            continue
        rel = path.relative_to(root).as_posix()
        if rel.startswith("build") or "/build" in rel.split("/")[0]:
            continue
        free = free_layer(rel)
        src_layer = free or layer_of(rel)
        if src_layer is None:
            continue
        for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            target_free = free_layer(target)
            if free:
                if target_free in FREE_EXCEPT.get(free, []):
                    violations.append(f"{rel}:{lineno}: {free} -> {target_free} is forbidden ({target})")
                continue
            if target_free:
                violations.append(f"{rel}:{lineno}: {src_layer} -> {target_free} is forbidden")
                continue
            dst_layer = layer_of(target)
            if dst_layer is None or dst_layer == src_layer:
                continue
            if dst_layer not in ALLOWED[src_layer]:
                violations.append(f"{rel}:{lineno}: {src_layer} -> {dst_layer} is forbidden ({target})")
    for v in violations:
        print(f"layer violation: {v}", file=sys.stderr)
    if violations:
        print(f"{len(violations)} layer violation(s); see docs/architecture.md", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
