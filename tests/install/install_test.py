#!/usr/bin/env python3
"""Installs gripkit into a temporary prefix and uses it from outside the source tree.

1. `cmake --install BUILD --prefix P`: the executables, headers, libraries, CMake package and
   share/gripkit/config are where docs/install.md says.
2. tests/install/consumer (find_package(gripkit CONFIG REQUIRED)) configures and builds against P, and its
   box decomposition of a sampled L-shape (and of the bunny cloud when given) is right.
3. The installed `gripkit run --scenario pick-box`, run in an empty temporary directory with no GRIPKIT_*
   variables, reads P's config and lifts the box (outcome stable); the installed gripkit-sim lists P's
   scenarios; the installed `gripkit objects list` loads P's object set with its meshes.
4. A missing cell config (GRIPKIT_DATA_DIR or --config-dir on a copy without firmware/sim-cell.json) is
   exit 2 naming the file.
Usage: install_test.py CMAKE BUILD_DIR SOURCE_DIR [BUNNY_CLOUD]
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile


def run(cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], text=True, capture_output=True, **kw)


def check(cond, what):
    if not cond:
        print(f"FAIL: {what}", file=sys.stderr)
        sys.exit(1)
    print(f"ok: {what}")


def main():
    cmake = sys.argv[1]
    build, source = (pathlib.Path(a).resolve() for a in sys.argv[2:4])
    bunny = pathlib.Path(sys.argv[4]) if len(sys.argv) > 4 else None
    env = {k: v for k, v in os.environ.items() if not k.startswith("GRIPKIT_")}
    with tempfile.TemporaryDirectory(prefix="gk-install-") as tmp:
        tmp = pathlib.Path(tmp)
        prefix = tmp / "prefix"
        r = run([cmake, "--install", build, "--prefix", prefix])
        check(r.returncode == 0, f"cmake --install (exit {r.returncode}) {r.stderr.strip()[-2000:]}")
        for rel in ["bin/gripkit", "bin/gripkit-sim", "bin/gripkit-fw",
                    "include/gripkit/hal/base/status.hpp",
                    "include/gripkit/host/decomposition/fit_and_split.hpp",
                    "lib/cmake/gripkit/gripkitConfig.cmake", "lib/cmake/gripkit/gripkitTargets.cmake",
                    "share/gripkit/config/firmware/sim-cell.json", "share/gripkit/config/scenarios/pick-box.json",
                    "share/gripkit/config/schedules/default.txt", "share/doc/gripkit/LICENSE"]:
            check((prefix / rel).is_file(), f"installed {rel}")
        check(any((prefix / "lib").glob("libgk_host_decomposition.a")), "installed libgk_host_decomposition.a")
        targets = (prefix / "lib/cmake/gripkit/gripkitTargets.cmake").read_text()
        check(str(source) not in targets, "the exported targets name no source-tree path")

        # The consumer project, configured with the installed package only.
        cbuild = tmp / "consumer"
        cfg = [cmake, "-S", source / "tests/install/consumer", "-B", cbuild, "-G", "Ninja",
               "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}"]
        if shutil.which("ccache"):
            cfg.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        r = run(cfg, env=env)
        check(r.returncode == 0, f"consumer configures with find_package(gripkit) {r.stderr.strip()[-3000:]}")
        r = run([cmake, "--build", cbuild, "-j2"], env=env)
        check(r.returncode == 0, f"consumer builds {r.stdout.strip()[-3000:]}")
        exe = cbuild / "decompose_cloud"
        r = run([exe], env=env, cwd=tmp)
        print(r.stdout, end="")
        check(r.returncode == 0 and "decomposition ok" in r.stdout, "consumer: the L-shape splits into its two bars")
        if bunny is not None and bunny.is_file():
            r = run([exe, bunny], env=env, cwd=tmp)
            print(r.stdout, end="")
            check(r.returncode == 0 and "decomposition ok" in r.stdout, "consumer: the bunny decomposes")

        # The installed executables, from an empty directory outside the source tree.
        cwd = tmp / "run"
        cwd.mkdir()
        r = run([prefix / "bin/gripkit", "run", "--scenario", "pick-box", "--json", "out.json"], env=env, cwd=cwd)
        check(r.returncode == 0, f"installed gripkit run --scenario pick-box (exit {r.returncode}) {r.stderr.strip()}")
        config = prefix / "share/gripkit/config/firmware/sim-cell.json"
        check(f"firmware {config})" in r.stdout, f"gripkit run reads the installed {config}")
        check(str(source) not in r.stdout + r.stderr, "gripkit run names no source-tree path")
        out = json.loads((cwd / "out.json").read_text())
        check(out["outcome"] == "stable" and out["lift_height_m"] > 0.09,
              f"pick-box lifts the box (outcome {out['outcome']}, lift {out['lift_height_m']} m)")
        r = run([prefix / "bin/gripkit-sim", "--list-scenarios"], env=env, cwd=cwd)
        check(r.returncode == 0 and "pick-box" in r.stdout, "installed gripkit-sim lists the installed scenarios")
        r = run([prefix / "bin/gripkit", "objects", "list", "--json", "-"], env=env, cwd=cwd)
        check(r.returncode == 0, f"installed gripkit objects list (exit {r.returncode}) {r.stderr.strip()}")
        objects = {o["id"]: o for o in json.loads(r.stdout)}
        check(len(objects) >= 12 and objects.get("bunny", {}).get("triangles", 0) > 0,
              "installed gripkit objects list finds the installed objects and their meshes")
        check(str(source) not in r.stdout, "the installed objects come from the installed tree")

        # A missing cell config is an error naming the file, through GRIPKIT_DATA_DIR and --config-dir.
        data = tmp / "data"
        shutil.copytree(prefix / "share/gripkit", data)
        (data / "config/firmware/sim-cell.json").unlink()
        missing = data / "config/firmware/sim-cell.json"
        for how, cmd, e in [
            ("GRIPKIT_DATA_DIR", [prefix / "bin/gripkit", "run", "-s", "pick-box", "--json", "x.json"],
             dict(env, GRIPKIT_DATA_DIR=str(data))),
            ("--config-dir", [prefix / "bin/gripkit", "run", "-s", "pick-box", "--json", "x.json",
                              "--config-dir", data / "config"], env),
        ]:
            r = run(cmd, env=e, cwd=cwd)
            check(r.returncode == 2 and str(missing) in r.stderr,
                  f"{how}: missing sim-cell.json is exit 2 naming it (exit {r.returncode}: {r.stderr.strip()})")
        r = run([prefix / "bin/gripkit", "--config-dir", tmp / "nowhere", "run", "--list-scenarios"], env=env, cwd=cwd)
        check(r.returncode == 2 and "nowhere" in r.stderr, f"--config-dir on a missing directory is exit 2 ({r.stderr.strip()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
