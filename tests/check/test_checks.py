#!/usr/bin/env python3
"""The layer and firmware-rule checks must reject what they exist to reject."""
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from checklib import Checks  # noqa: E402

checks = Checks(sys.argv[1])
run, expect = checks.run, checks.expect


with tempfile.TemporaryDirectory() as d:
    t = pathlib.Path(d)
    (t / "firmware/control").mkdir(parents=True)
    f = t / "firmware/control/x.cpp"
    f.write_text('#include "hal/base/status.hpp"\nint f() { return 1; }\n')
    expect("clean firmware passes", run("firmware_rules.py", t).returncode == 0)
    expect("clean layers pass", run("layers.py", t).returncode == 0)
    for bad, rule in [("int* p = new int;", "heap"), ("std::vector<int> v;", "container"),
                      ("void g() { throw 1; }", "exception"), ("auto n = std::chrono::steady_clock::now();", "clock"),
                      ("void* m = malloc(4);", "heap"), ("std::function<void()> cb;", "container")]:
        f.write_text(bad + "\n")
        r = run("firmware_rules.py", t)
        expect(f"rejects {rule}: {bad}", r.returncode == 1 and f"[{rule}]" in r.stderr, r.stderr)
    f.write_text('// new in a comment\nconst char* s = "new std::vector";\nstruct A { A(const A&) = delete; };\n')
    expect("comments, strings and = delete are fine", run("firmware_rules.py", t).returncode == 0,
           run("firmware_rules.py", t).stderr)
    f.write_text("int* p = new int;  // gk-allow(heap): configure-time pool\n")
    expect("justified exemption passes", run("firmware_rules.py", t).returncode == 0)
    f.write_text("int* p = new int;  // gk-allow(heap):\n")
    expect("exemption without reason fails", run("firmware_rules.py", t).returncode == 1)
    f.write_text('#include "hal/backends/udp/udp_bus.hpp"\n')
    r = run("layers.py", t)
    expect("firmware -> backend is forbidden", r.returncode == 1 and "hal/backends/udp" in r.stderr, r.stderr)
    f.write_text('#include "sim/plant/plant.hpp"\n')
    expect("firmware -> sim is forbidden", run("layers.py", t).returncode == 1)
    (t / "sim/devices").mkdir(parents=True)
    (t / "sim/devices/d.cpp").write_text('#include "hal/devices/cia402_master.hpp"\n')
    f.write_text("\n")
    expect("sim/devices -> hal/devices is forbidden", run("layers.py", t).returncode == 1)
    (t / "sim/devices/d.cpp").write_text("\n")
    (t / "host/link").mkdir(parents=True)
    (t / "host/pipeline").mkdir(parents=True)
    link = t / "host/link/l.cpp"
    link.write_text('#include "hal/protocol/isotp.hpp"\n')
    (t / "host/pipeline/p.cpp").write_text('#include "host/link/wire_pose.hpp"\n')
    expect("host/link -> hal and host -> host/link pass", run("layers.py", t).returncode == 0,
           run("layers.py", t).stderr)
    for bad in ["sim/lockstep/scenario.hpp", "host/grasp/grasp_planner.hpp", "firmware/control/ik_dls.hpp"]:
        link.write_text(f'#include "{bad}"\n')
        expect(f"host/link -> {bad.split('/')[0]}/{bad.split('/')[1]} is forbidden",
               run("layers.py", t).returncode == 1)

with tempfile.TemporaryDirectory() as d:
    t = pathlib.Path(d)
    (t / "sim/plant").mkdir(parents=True)
    f = t / "sim/plant/u.hpp"
    good = ["max_linear_m_s", "linear_accel_max_m_s2", "max_angular_rad_s", "force_constant_n_per_a",
            "torque_limit_n_m", "gripper_force_n", "joint_kp_n_m_per_rad", "max_current_a", "sync_rate_hz",
            "tcp_gain_per_s", "frames_per_s", "n_A", "area_A", "p_S", "angle_deg", "timestamps", "ramps"]
    f.write_text("".join(f"double {n} = 0;\n" for n in good))
    r = run("units.py", t)
    expect("the unit convention passes", r.returncode == 0, r.stderr)
    for bad in ["max_linear_mps", "linear_accel_max_mps2", "max_angular_radps", "angular_speed_max_rps",
                "max_opening_rate_m_per_s", "force_constant_N_per_A", "torque_limit_Nm", "gripper_force_N",
                "ft_torque_limit_nm", "joint_kp_nm_per_rad", "max_current_A", "hertz_modulus_Pa", "rate_Hz"]:
        f.write_text(f"double {bad} = 0;\n")
        r = run("units.py", t)
        expect(f"units rejects {bad}", r.returncode == 1 and bad in r.stderr, r.stderr)
    f.write_text("double max_linear_mps = 0;  // gk-allow(units): a test of the old name\n")
    expect("justified units exemption passes", run("units.py", t).returncode == 0)
    f.write_text("double max_linear_mps = 0;  // gk-allow(units):\n")
    expect("units exemption without reason fails", run("units.py", t).returncode == 1)
    (t / "config").mkdir()
    (t / "config/c.json").write_text('{"ft": {"torque_noise_nm": 0.1}}\n')
    f.write_text("\n")
    r = run("units.py", t)
    expect("units rejects an old JSON key", r.returncode == 1 and "torque_noise_nm" in r.stderr, r.stderr)

sys.exit(checks.finish())
