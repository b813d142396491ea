#!/usr/bin/env python3
"""Real-time HIL: gripkit-sim --realtime (plant + emulated devices), gripkit-fw (the firmware on a periodic
thread) and gripkit grasp (the host) as separate processes on the UDP multicast buses.

Run inside tests/support/netns.sh (multicast never leaves the namespace).
Usage: rt_hil.py pick|kill-sim|kill-fw|restart-sim GRIPKIT_SIM GRIPKIT_FW GRIPKIT SOURCE_DIR

pick      gripkit grasp commands the pick-box grasp; the outcome is stable with the box lifted; gripkit-fw
          shuts down cleanly on SIGTERM (exit 0, final timing figures).
kill-sim  the simulator is killed (SIGKILL) during the lift: the firmware reports stale devices on the host
          link, sends no new motion (python-can watches the arm and tool buses: every CSP target held, no SMP
          motion command, so the gripper keeps its grip), keeps running, refuses to move on a reset while
          the devices are gone, and exits cleanly on SIGTERM.
kill-fw   the firmware is killed (SIGKILL) during the lift: every drive's heartbeat consumer stops it by itself
          (EMCY 0x8130 from all six within 3 x the master heartbeat period), and gripkit grasp exits 1 about
          1 s after the last StatusReport with the line "grasp: firmware silent for 1.0 s" (outcome
          firmware-lost).
restart-sim  the simulator is killed during the lift and started again 2 s later (every device reboots): with
          the faults latched the firmware energises no drive (no Switch On / Enable Operation, no drive
          Operation Enabled); the next gripkit grasp resets, and the same pick succeeds.
Every wait is bounded; each mode finishes in well under 90 s.
"""
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

import can

GROUP = "239.74.163.2"
ARM_PORT, TOOL_PORT, HOST_PORT = 43113, 43115, 43116
POSE = "0.487,0.109,0.075,3.14159265,0,-1.57079633"  # config/scenarios/pick-box.json grasp (TCP, base frame)
WIDTH, FORCE = "0.067", "40"
SMP_MOTION = {0x91, 0x92, 0xB0, 0xB3, 0xB5, 0xB7}  # STOP, REFERENCE, MOVE_POS/CUR/VEL/GRIP
DEADLINE = time.monotonic() + 85.0


class Failed(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Failed(what)
    print("ok:", what, flush=True)


class Proc:
    """A child process whose stdout lines are collected (with arrival times) by a thread."""

    def __init__(self, name, argv):
        self.name = name
        self.lines = []
        self.p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
        self.t = threading.Thread(target=self._read, daemon=True)
        self.t.start()

    def _read(self):
        for line in self.p.stdout:
            self.lines.append((time.monotonic(), line.rstrip("\n")))

    def wait_line(self, needle, timeout):
        end = min(time.monotonic() + timeout, DEADLINE)
        while time.monotonic() < end:
            for t, line in list(self.lines):
                if needle in line:
                    return t, line
            if self.p.poll() is not None and not any(needle in l for _, l in self.lines):
                time.sleep(0.2)
                break
            time.sleep(0.02)
        for t, line in list(self.lines):
            if needle in line:
                return t, line
        return None

    def text(self):
        return "\n".join(l for _, l in self.lines)

    def stop(self, sig=signal.SIGTERM, timeout=10):
        if self.p.poll() is None:
            self.p.send_signal(sig)
        try:
            return self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            return self.p.wait()


def realtime_prefix(priority):
    """chrt -f PRIORITY when permitted: the simulated robot must keep real time like the firmware does (on a
    loaded machine a SCHED_OTHER simulator falls behind, and its catch-up bursts jerk the emulated drives)."""
    try:
        if subprocess.run(["chrt", "-f", str(priority), "true"], capture_output=True).returncode == 0:
            return ["chrt", "-f", str(priority)]
    except OSError:
        pass
    print("note: chrt -f not permitted: the simulator runs SCHED_OTHER", flush=True)
    return []


def start_cell(sim_exe, fw_exe, src):
    sim = start_sim(sim_exe)
    fw = Proc("fw", [fw_exe, "--udp", "--config", os.path.join(src, "config/firmware/sim-cell.json"), "--stats",
                     "--stats-interval", "5"])
    check(fw.wait_line("running at 1000 Hz", 10) is not None, "gripkit-fw started its 1 kHz loop")
    rt = fw.wait_line("gripkit-fw: SCHED_", 5)
    check(rt is not None, "gripkit-fw reports its scheduling: " + (rt[1] if rt else "?"))
    return sim, fw


def stop_cell(fw, sim, sim_signal=signal.SIGTERM, buses=()):
    """Shuts the observer buses, stops gripkit-fw with SIGTERM and the simulator with sim_signal, prints both
    logs; returns gripkit-fw's exit code."""
    for b in buses:
        if b is not None:
            b.shutdown()
    fw_rc = fw.stop(signal.SIGTERM)
    sim.stop(sim_signal)
    print(fw.text())
    print(sim.text())
    return fw_rc


def grasp(gripkit, out, timeout="45", extra=()):
    argv = [gripkit, "grasp", "--bus", f"host=udp://{GROUP}:{HOST_PORT}", "--pose", POSE, "--width", WIDTH, "--force",
            FORCE, "--timeout", timeout, "--json", out, *extra]
    return Proc("grasp", argv)


def mode_pick(sim_exe, fw_exe, gripkit, src, tmp):
    sim, fw = start_cell(sim_exe, fw_exe, src)
    try:
        out = os.path.join(tmp, "grasp.json")
        g = grasp(gripkit, out)
        rc = g.p.wait(timeout=max(1.0, DEADLINE - time.monotonic()))
        print(g.text())
        check(rc == 0, f"gripkit grasp exited 0 (got {rc})")
        r = json.load(open(out))
        check(r["outcome"] == "stable", f"outcome stable (got {r['outcome']}, {r['reason']})")
        check(r["lift_height_m"] > 0.09, f"lifted by the sequencer's 0.1 m (reported {r['lift_height_m']:.3f} m)")
        during = [f for f in r["faults"] if not f["before_grasp"]]
        check(not during, f"no fault during the grasp ({during})")
        phases = [p["phase"] for p in r["phases"]]
        check(all(p in phases for p in ("pre-grasp", "approach", "close", "lift", "verify", "home", "done")),
              f"every sequencer phase seen over the link ({phases})")
        check(fw.wait_line("sequencer done, outcome stable", 2) is not None, "gripkit-fw logged the stable outcome")
    finally:
        fw_rc = stop_cell(fw, sim)
    check(fw_rc == 0, f"gripkit-fw shut down cleanly on SIGTERM (exit {fw_rc})")
    check("gripkit-fw: stopped after" in fw.text() and "wake-up latency" in fw.text(),
          "gripkit-fw printed its final timing figures")


def mode_kill_sim(sim_exe, fw_exe, gripkit, src, tmp):
    sim, fw = start_cell(sim_exe, fw_exe, src)
    arm = tool = None
    try:
        out = os.path.join(tmp, "grasp.json")
        g = grasp(gripkit, out)
        lift = fw.wait_line("sequencer lift", 40)
        check(lift is not None, "the grasp reached the lift")
        # python-can listeners join only now (decoding 6,000 frames/s in Python would load the machine).
        arm = can.Bus(interface="udp_multicast", channel=GROUP, port=ARM_PORT)
        tool = can.Bus(interface="udp_multicast", channel=GROUP, port=TOOL_PORT)
        time.sleep(0.1)  # the object is in the jaws and rising
        sim.p.send_signal(signal.SIGKILL)
        sim.p.wait(timeout=5)
        killed_at = time.monotonic()
        print("sim killed", flush=True)
        rc = g.p.wait(timeout=max(1.0, DEADLINE - time.monotonic()))
        print(g.text())
        check(rc == 0, f"gripkit grasp got a final outcome (exit {rc})")
        r = json.load(open(out))
        check(r["outcome"] == "fault", f"outcome fault (got {r['outcome']}, {r['reason']})")
        stale = {f["device"] for f in r["faults"] if not f["before_grasp"] and f["name"] == "device-stale"}
        check({"arm", "gripper", "ft"} <= stale, f"stale arm, gripper and F/T reported on the host link ({stale})")
        check(fw.wait_line("safety holding", 5) is not None, "the firmware holds (controlled stop done)")
        # Watch what the firmware still sends, from 0.7 s after the kill (the controlled stop is over).
        while time.monotonic() < killed_at + 0.7:
            arm.recv(timeout=0.05)
            tool.recv(timeout=0.0)
        targets, motion, rpdos, end = {}, [], 0, time.monotonic() + 2.0
        while time.monotonic() < end:
            m = arm.recv(timeout=0.05)
            if m is not None and not m.is_error_frame and 0x203 <= m.arbitration_id <= 0x208 and len(m.data) >= 6:
                rpdos += 1
                cw, target = struct.unpack_from("<Hi", bytes(m.data))
                targets.setdefault(m.arbitration_id, set()).add((cw, target))
            while True:
                t = tool.recv(timeout=0.0)
                if t is None:
                    break
                if t.arbitration_id == 0x50C and len(t.data) >= 2 and t.data[1] in SMP_MOTION:
                    motion.append(bytes(t.data).hex())
        check(rpdos > 0, f"the firmware still sends CSP frames ({rpdos} RPDOs in 2 s)")
        held = all(len(v) == 1 for v in targets.values())
        check(held, "every drive's controlword and target held constant: " +
              ", ".join(f"0x{k:03X}:{len(v)}" for k, v in sorted(targets.items())))
        check(not motion, f"no SMP motion command to the gripper (the grip is kept) {motion}")
        # Still running; a reset does not make it move while the devices are gone.
        time.sleep(1.0)
        check(fw.p.poll() is None, "gripkit-fw keeps running with the devices gone")
        out2 = os.path.join(tmp, "grasp2.json")
        g2 = grasp(gripkit, out2, timeout="8", extra=("--attempts", "2"))
        g2.p.wait(timeout=20)
        r2 = json.load(open(out2))
        check(r2["outcome"] in ("rejected", "incomplete"), f"a reset + grasp with the devices gone moves nothing ({r2['outcome']}, "
              f"{r2['reason']})")
        check(r2.get("status", {}).get("active_faults", 0) > 0, "the faults stay latched (the reset was refused)")
        check(fw.p.poll() is None, "gripkit-fw still running")
    finally:
        fw_rc = stop_cell(fw, sim, signal.SIGKILL, (arm, tool))
    check(fw_rc == 0, f"gripkit-fw shut down cleanly on SIGTERM (exit {fw_rc})")


EMCY_HEARTBEAT = 0x8130
DRIVE_NODES = range(3, 9)


def start_sim(sim_exe):
    return Proc("sim", realtime_prefix(60) +
                [sim_exe, "--realtime", "--scenario", "pick-box", "--duration", "70", "--progress", "5"])


def grasp_to_lift(gripkit, fw, tmp):
    """Starts the pick-box grasp and waits until the firmware lifts; returns (JSON path, the grasp process)."""
    out = os.path.join(tmp, "grasp.json")
    g = grasp(gripkit, out)
    check(fw.wait_line("sequencer lift", 40) is not None, "the grasp reached the lift")
    return out, g


def mode_kill_fw(sim_exe, fw_exe, gripkit, src, tmp):
    sim, fw = start_cell(sim_exe, fw_exe, src)
    arm = None
    try:
        out, g = grasp_to_lift(gripkit, fw, tmp)
        arm = can.Bus(interface="udp_multicast", channel=GROUP, port=ARM_PORT)
        time.sleep(0.1)
        fw.p.send_signal(signal.SIGKILL)
        fw.p.wait(timeout=5)
        killed_at = time.monotonic()
        print("fw killed", flush=True)
        emcy = {}
        while time.monotonic() < killed_at + 1.5 and len(emcy) < len(DRIVE_NODES):
            m = arm.recv(timeout=0.05)
            if m is None or m.is_error_frame or len(m.data) < 2:
                continue
            node = m.arbitration_id - 0x80
            if node in DRIVE_NODES and struct.unpack_from("<H", bytes(m.data))[0] == EMCY_HEARTBEAT:
                emcy.setdefault(node, time.monotonic() - killed_at)
        print("heartbeat EMCY after the kill:", {n: f"{t:.3f} s" for n, t in sorted(emcy.items())}, flush=True)
        check(len(emcy) == len(DRIVE_NODES), f"every drive reported the lost master heartbeat (EMCY 0x8130: {sorted(emcy)})")
        check(max(emcy.values()) < 0.3 + 0.25, f"within the 0.3 s consumer time (+ scheduling): {max(emcy.values()):.3f} s")
        rc = g.p.wait(timeout=max(1.0, DEADLINE - time.monotonic()))
        grasp_done = time.monotonic() - killed_at
        print(g.text())
        r = json.load(open(out))
        check(rc == 1 and r["outcome"] == "firmware-lost", f"gripkit grasp: firmware-lost, exit 1 (got {r['outcome']}, {rc})")
        check(grasp_done < 2.0, f"gripkit grasp noticed the dead firmware {grasp_done:.2f} s after the kill "
              "(1 s after its last status)")
        check("grasp: firmware silent for 1.0 s" in g.text(), "one line names the silence")
    finally:
        if arm is not None:
            arm.shutdown()
        sim.stop(signal.SIGTERM)
        print(sim.text())


def mode_restart_sim(sim_exe, fw_exe, gripkit, src, tmp):
    sim, fw = start_cell(sim_exe, fw_exe, src)
    arm = None
    try:
        out, g = grasp_to_lift(gripkit, fw, tmp)
        time.sleep(0.1)
        sim.p.send_signal(signal.SIGKILL)
        sim.p.wait(timeout=5)
        g.p.wait(timeout=max(1.0, DEADLINE - time.monotonic()))
        time.sleep(2.0)
        arm = can.Bus(interface="udp_multicast", channel=GROUP, port=ARM_PORT)
        sim = start_sim(sim_exe)
        started = time.monotonic()
        # RPDOs count from the node's NMT Start on: before it the firmware still sends the controlword it held
        # while the drives were gone, and a pre-operational drive ignores PDOs.
        energising, enabled, rpdos, started_nodes = set(), set(), 0, set()
        while time.monotonic() < started + 4.0:
            m = arm.recv(timeout=0.05)
            if m is None or m.is_error_frame or len(m.data) < 2:
                continue
            word = struct.unpack_from("<H", bytes(m.data))[0]
            if m.arbitration_id == 0x000 and m.data[0] == 0x01:
                started_nodes.update(DRIVE_NODES if m.data[1] == 0 else {m.data[1]})
            elif 0x203 <= m.arbitration_id <= 0x208 and m.arbitration_id - 0x200 in started_nodes:
                rpdos += 1
                if word in (0x07, 0x0F):
                    energising.add(m.arbitration_id - 0x200)
            elif 0x183 <= m.arbitration_id <= 0x188 and (word & 0x6F) == 0x27:
                enabled.add(m.arbitration_id - 0x180)
        check(started_nodes == set(DRIVE_NODES), f"the firmware started every rebooted drive again ({sorted(started_nodes)})")
        check(rpdos > 0, f"and exchanges PDOs with them ({rpdos} RPDOs after the starts)")
        check(not energising, f"no Switch On / Enable Operation to a rebooted drive before a reset ({sorted(energising)})")
        check(not enabled, f"no drive Operation Enabled before a reset ({sorted(enabled)})")
        arm.shutdown()
        arm = None
        out2 = os.path.join(tmp, "grasp2.json")
        g2 = grasp(gripkit, out2)
        rc = g2.p.wait(timeout=max(1.0, DEADLINE - time.monotonic()))
        print(g2.text())
        r = json.load(open(out2))
        check(rc == 0 and r["outcome"] == "stable", f"after the reset the same pick succeeds ({r['outcome']}, {r['reason']})")
    finally:
        fw_rc = stop_cell(fw, sim, buses=(arm,))
    check(fw_rc == 0, f"gripkit-fw shut down cleanly on SIGTERM (exit {fw_rc})")


MODES = {"pick": mode_pick, "kill-sim": mode_kill_sim, "kill-fw": mode_kill_fw, "restart-sim": mode_restart_sim}


def main():
    if len(sys.argv) != 6 or sys.argv[1] not in MODES:
        print(__doc__, file=sys.stderr)
        return 2
    mode, sim_exe, fw_exe, gripkit, src = sys.argv[1:]
    with tempfile.TemporaryDirectory() as tmp:
        try:
            MODES[mode](sim_exe, fw_exe, gripkit, src, tmp)
        except Failed as e:
            print("FAILED:", e, flush=True)
            return 1
    print("PASS", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
