#!/usr/bin/env python3
"""tools/bench/report/make_report.py: the report carries the JSON's figures (and a fuzz campaign's), leaves out
what was not measured, and refuses inputs that are not gripkit bench JSON (exit 2)."""
import json
import os
import subprocess
import sys
import tempfile
import importlib.util
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", "..", ".."))
SCRIPT = os.path.join(ROOT, "tools", "bench", "report", "make_report.py")
FIX = os.path.join(HERE, "fixtures")


_spec = importlib.util.spec_from_file_location("make_report", SCRIPT)
report = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(report)


def run(*paths):
    return subprocess.run([sys.executable, SCRIPT, "--docs-dir", FIX, *paths], capture_output=True, text=True)


def fixture(kind):
    return os.path.join(FIX, f"{kind}.json")


class MakeReport(unittest.TestCase):
    def test_full_report_carries_the_figures(self):
        r = run(*(fixture(k) for k in ("loop", "tick", "bus", "plant")))
        self.assertEqual(r.returncode, 0, r.stderr)
        md = r.stdout
        for title in ("## Summary", "## Machine", "## 1. Loop", "## 2. Firmware tick", "## 3. CAN bus", "## 4. Plant",
                      "## What the numbers mean"):
            self.assertIn(title, md)
        self.assertNotIn("Not measured in this report", md)
        loop = json.load(open(fixture("loop")))
        self.assertIn(f"**{loop['comparison']['p99_ratio']:.2f}×**", md)
        self.assertIn(f"| {report.num(loop['ours']['p50_us'])} | {report.num(loop['ours']['p99_us'])} |", md)
        tick = json.load(open(fixture("tick")))
        for cfg in tick["configurations"]:
            self.assertIn(f"p99 **{cfg['total']['p99_us']:.1f}**", md)
        self.assertIn(f"**{tick['heap_allocations_after_configure']}**", md)
        bus = json.load(open(fixture("bus")))
        for name, b in bus["computed"]["buses"].items():
            self.assertIn(f"| {name} | {report.num(b['frames_per_s'], 1)} | {report.num(b['load_percent'], 1)} |", md)
        self.assertIn(json.load(open(fixture("plant")))["machine"]["kernel_release"], md)

    def test_loop_reports_the_spread_and_the_a_a_control(self):
        r = run(fixture("loop"))
        self.assertEqual(r.returncode, 0, r.stderr)
        md = r.stdout
        loop = json.load(open(fixture("loop")))
        sp, ctl = loop["comparison"]["p99_ratio_spread"], loop["control"]
        self.assertIn(f"95 % interval {report.interval(sp['pooled_ci95'])}", md)
        self.assertIn(f"IQR {report.interval(sp['segment_iqr'])}", md)
        self.assertIn(f"**A/A control: cyclictest p99 / cyclictest-again p99 = {ctl['p99_ratio']:.2f}**", md)
        self.assertIn(f"| cyclictest again (A/A control) | {ctl['samples']} |", md)
        self.assertIn(loop["comparison"]["p99_verdict"], md)
        self.assertIn("*Overruns*, the same definition on every row", md)
        self.assertIn("| A/A p99 ratio |", md)
        ev = loop["ours"]["max_event"]
        self.assertIn(f"Largest wake-up latency of ours: {ev['latency_ns'] / 1000:.0f} µs in segment {ev['segment']}, "
                      f"period {ev['period']}, on CPU {ev['cpu']}", md)
        a, b = sp["pooled_ci95"], ctl["p99_ratio_spread"]["pooled_ci95"]
        self.assertIn("The two intervals overlap" if a[0] <= b[1] and b[0] <= a[1] else "The intervals do not overlap", md)

    def test_an_older_loop_json_without_control_still_reports(self):
        r = run(os.path.join(FIX, "loop-v1.json"))
        self.assertEqual(r.returncode, 0, r.stderr)
        old = json.load(open(os.path.join(FIX, "loop-v1.json")))
        self.assertIn(f"**{old['comparison']['p99_ratio']:.2f}×**", r.stdout)
        self.assertNotIn("**A/A control:", r.stdout)
        self.assertNotIn("cyclictest again (A/A control)", r.stdout)

    def test_load_condition_follows_the_load_average(self):
        loop = json.load(open(fixture("loop")))
        with tempfile.TemporaryDirectory() as d:
            for load, words in ((5.0, "while other engineers were compiling"), (0.3, "without other users' builds")):
                loop["load_before"]["loadavg_1m"] = load
                p = os.path.join(d, "loop.json")
                with open(p, "w") as f:
                    json.dump(loop, f)
                r = run(p)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn(words, r.stdout)

    def test_leaves_out_what_was_not_measured(self):
        r = run(fixture("bus"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("Not measured in this report: loop, tick, plant", r.stdout)
        self.assertNotIn("## 1. Loop", r.stdout)
        self.assertIn("## 3. CAN bus", r.stdout)

    def test_fuzz_campaign_section(self):
        r = run(fixture("bus"), fixture("fuzz"))
        self.assertEqual(r.returncode, 0, r.stderr)
        md = r.stdout
        self.assertIn("## 5. Fuzz campaign", md)
        z = json.load(open(fixture("fuzz")))
        self.assertIn(f"--seconds {z['seconds_per_target']}", md)
        for t in z["targets"]:
            self.assertIn(f"| `fuzz_{t['target']}` | {t['executions']} | {t['exec_per_s']} | {t['cov']} | {t['ft']} |", md)
        self.assertNotIn("## 5. Fuzz campaign", run(fixture("bus")).stdout)
        alone = run(fixture("fuzz"))
        self.assertEqual(alone.returncode, 2)
        self.assertTrue(alone.stderr.startswith("make_report.py: "), alone.stderr)

    def test_refuses_what_is_not_a_bench_json(self):
        with tempfile.TemporaryDirectory() as d:
            other = os.path.join(d, "other.json")
            with open(other, "w") as f:
                json.dump({"benchmark": "nonsense"}, f)
            broken = os.path.join(d, "broken.json")
            with open(broken, "w") as f:
                f.write("{ not json")
            for args in ([other], [broken], [fixture("bus"), fixture("bus")], [os.path.join(d, "missing.json")]):
                r = run(*args)
                self.assertEqual(r.returncode, 2, args)
                self.assertTrue(r.stderr.startswith("make_report.py: "), r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)


if __name__ == "__main__":
    unittest.main()
