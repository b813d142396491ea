#!/usr/bin/env python3
"""layers.py keeps tools/ to executables: it rejects a library target in a CMake file under tools/, an
include of tests/ from tools/ (or from any layer), an undeclared edge between host sub-folders, and an
undeclared edge of a sim/scenarios feature."""
import pathlib
import subprocess
import sys
import tempfile

root = pathlib.Path(sys.argv[1]).resolve()
failures = 0


def layers(tree):
    return subprocess.run([sys.executable, str(root / "tools/check/layers.py"), str(tree)],
                          capture_output=True, text=True)


def expect(name, cond, detail=""):
    global failures
    print(("ok   " if cond else "FAIL ") + name + (f": {detail}" if detail and not cond else ""))
    failures += 0 if cond else 1


def write(tree, rel, text):
    path = tree / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


with tempfile.TemporaryDirectory() as d:
    t = pathlib.Path(d)
    main = write(t, "tools/gripkit/main.cpp", '#include "sim/lockstep/simulator.hpp"\n'
                 '#include "support/alloc_counter/alloc_counter.hpp"\n#include "tools/gripkit/command.hpp"\n')
    cmake = write(t, "tools/gripkit/CMakeLists.txt", "add_executable(gripkit main.cpp)\n")
    fragment = write(t, "tools/gripkit/cmd_run.cmake", "target_link_libraries(gripkit PRIVATE gk_sim_lockstep)\n")
    write(t, "tests/unit/x/test_x.cpp", '#include "tests/support/alloc_guard.hpp"\n#include "tools/gripkit/a.hpp"\n')
    write(t, "host/pipeline/p.cpp", '#include "host/grasp/grasp_planner.hpp"\n#include "host/perception/x.hpp"\n')
    write(t, "sim/scenarios/vision/v.cpp", '#include "host/vision/vision_pipeline.hpp"\n#include "sim/lockstep/x.hpp"\n')
    r = layers(t)
    expect("executables, tests and declared edges pass", r.returncode == 0, r.stderr)

    # (a) a library target in tools/, in a CMakeLists.txt or in a fragment.
    cmake.write_text("add_executable(gripkit main.cpp)\ngk_library(gk_tool_x SOURCES x.cpp)\n")
    r = layers(t)
    expect("gk_library in tools/CMakeLists.txt is rejected",
           r.returncode == 1 and "tools/gripkit/CMakeLists.txt:2: gk_library in tools/" in r.stderr, r.stderr)
    cmake.write_text("add_executable(gripkit main.cpp)\n")
    fragment.write_text("if(NOT TARGET x)\n  add_library(x STATIC x.cpp)\nendif()\n")
    r = layers(t)
    expect("add_library in a tools/ fragment is rejected",
           r.returncode == 1 and "tools/gripkit/cmd_run.cmake:2: add_library in tools/" in r.stderr, r.stderr)
    fragment.write_text("# no add_library( here: a comment\ntarget_sources(gripkit PRIVATE a.cpp)\n")
    expect("a comment naming add_library passes", layers(t).returncode == 0, layers(t).stderr)

    # (b) an include of tests/ from tools/.
    main.write_text('#include "tests/support/alloc_guard.hpp"\n')
    r = layers(t)
    expect("tools -> tests is rejected",
           r.returncode == 1 and "tools -> tests is forbidden (tests/support/alloc_guard.hpp)" in r.stderr, r.stderr)
    main.write_text("\n")
    write(t, "sim/scenarios/demo/d.cpp", '#include "tests/hil/hil_rig.hpp"\n')
    expect("sim -> tests is rejected", layers(t).returncode == 1)
    write(t, "sim/scenarios/demo/d.cpp", '#include "tools/gripkit/command.hpp"\n')
    expect("sim -> tools is rejected", layers(t).returncode == 1)
    write(t, "sim/scenarios/demo/d.cpp", '#include "host/pipeline/pick_planner.hpp"\n')
    expect("sim/scenarios/demo -> host/pipeline passes", layers(t).returncode == 0, layers(t).stderr)

    # Host sub-folders: only the listed edges.
    write(t, "host/vision/v.cpp", '#include "host/grasp/grasp_planner.hpp"\n')
    r = layers(t)
    expect("host/vision -> host/grasp is rejected",
           r.returncode == 1 and "host/vision -> host/grasp is forbidden" in r.stderr, r.stderr)
    write(t, "host/vision/v.cpp", "\n")
    write(t, "host/decomposition/b.cpp", '#include "host/pipeline/pick_planner.hpp"\n')
    expect("host/decomposition -> host/pipeline is rejected", layers(t).returncode == 1)
    write(t, "host/decomposition/b.cpp", "\n")

    # sim/scenarios features: only their declared edges.
    write(t, "sim/scenarios/vision/v.cpp", '#include "host/tactile/explore_flow.hpp"\n')
    r = layers(t)
    expect("sim/scenarios/vision -> host/tactile is rejected",
           r.returncode == 1 and "sim/scenarios/vision -> host/tactile is forbidden" in r.stderr, r.stderr)
    write(t, "sim/scenarios/vision/v.cpp", "\n")
    write(t, "sim/lockstep/s.cpp", '#include "sim/scenarios/explore/explore_session.hpp"\n')
    expect("sim/lockstep -> sim/scenarios is rejected", layers(t).returncode == 1)
    write(t, "sim/lockstep/s.cpp", '#include "sim/session/x.hpp"\n')
    expect("sim/lockstep -> sim/session is rejected", layers(t).returncode == 1)
    write(t, "sim/lockstep/s.cpp", "\n")
    write(t, "firmware/runtime/f.cpp", '#include "support/alloc_counter/alloc_counter.hpp"\n')
    expect("firmware -> support/alloc_counter is rejected", layers(t).returncode == 1)

print(f"{failures} failed")
sys.exit(1 if failures else 0)
