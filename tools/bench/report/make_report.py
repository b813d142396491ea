#!/usr/bin/env python3
"""Generates docs/benchmarks.md from the JSON figures of `gripkit bench` (loop, tick, bus, plant).

    python3 tools/bench/report/make_report.py build/bench/*.json > docs/benchmarks.md

Each input is one `gripkit bench <kind> --json` file; its "benchmark" field says which. Sections for
kinds that are not given are left out (and said so). A `tools/bench/fuzz_campaign --json` file
("benchmark": "fuzz") adds the fuzz campaign section. Figures (PNG) are referenced when they exist next
to the output, in docs/img/bench-*.png. Exit status 2 for an input that is not a bench JSON.
tools/bench/report/run_all.sh builds gripkit, measures everything and then runs this (the one command).
"""
import argparse
import json
import os
import sys

KINDS = ("loop", "tick", "bus", "plant")


def fail(msg):
    print(f"make_report.py: {msg}", file=sys.stderr)
    sys.exit(2)


def load(paths):
    figures = {}
    for p in paths:
        try:
            with open(p, encoding="utf-8") as f:
                j = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            fail(f"{p}: {e}")
        kind = j.get("benchmark") if isinstance(j, dict) else None
        if kind not in KINDS + ("fuzz",):
            fail(f"{p}: not a gripkit bench JSON (no 'benchmark' of {', '.join(KINDS)})")
        if kind in figures:
            fail(f"{p}: a second '{kind}' file ({figures[kind]['_path']} came first)")
        j["_path"] = p
        figures[kind] = j
    return figures


def num(v, nd=1):
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v == int(v) and abs(v) < 1e6 and nd <= 1:
            return str(int(v))
        return f"{v:.{nd}f}"
    return str(v)


def yes(b):
    return "**yes**" if b else "**no**"


def interval(pair, nd=2):
    return f"{num(float(pair[0]), nd)}–{num(float(pair[1]), nd)}"


def loaded(f):
    """True when the 1-minute load average before any bench exceeded 1 (others were using the CPUs)."""
    return any(j.get("load_before", {}).get("loadavg_1m", 0) > 1.0 for j in f.values())


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


def command_of(j):
    cmd = j.get("machine", {}).get("command", "")
    parts = cmd.split()
    if parts:
        parts[0] = "gripkit" if parts[0].endswith("/gripkit") or parts[0] == "gripkit" else parts[0]
    return " ".join(parts)


def load_line(j):
    b, a = j.get("load_before", {}), j.get("load_after", {})
    if not b:
        return "not recorded"
    return (f"load average {num(b.get('loadavg_1m'), 2)} (1 min) / {num(b.get('loadavg_5m'), 2)} (5 min) before, "
            f"{num(a.get('loadavg_1m'), 2)} / {num(a.get('loadavg_5m'), 2)} after")


def img(out_dir, name, alt):
    path = os.path.join(out_dir, "img", name) if out_dir else None
    if path is None or os.path.exists(path):
        return f"![{alt}](img/{name})"
    return f"*(figure img/{name} not present: run the command above with its --png)*"


def section_summary(f):
    rows = []
    if "loop" in f:
        c = f["loop"]["comparison"]
        o, t = f["loop"]["ours"], f["loop"]["cyclictest"]
        sp = c.get("p99_ratio_spread")
        ctl = f["loop"].get("control")
        rows.append(["loop wake-up p99 vs cyclictest (same run)", "ours ≤ 1.2 × cyclictest",
                     f"{num(o['p99_us'])} vs {num(t['p99_us'])} µs = **{num(c['p99_ratio'], 2)}×**"
                     + (f" (95 % interval {interval(sp['pooled_ci95'])}; segment median "
                        f"{num(sp['segment_median'], 2)}×, IQR {interval(sp['segment_iqr'])})" if sp else
                        f" (segment median {num(c['p99_ratio_segment_median'], 2)}×)")
                     + (f"; A/A control (cyclictest against cyclictest) **{num(ctl['p99_ratio'], 2)}×** "
                        f"(95 % interval {interval(ctl['p99_ratio_spread']['pooled_ci95'])})" if ctl else "")
                     + (f"; {c['p99_verdict']}" if "p99_verdict" in c else ""),
                     yes(c["p99_ratio"] <= 1.2)])
        base = f["loop"].get("baseline")
        rows.append(["loop overruns", "ours ≤ cyclictest's",
                     f"{c['ours_overruns']} vs {c['cyclictest_overruns']} of {o['samples']} periods"
                     + (f" (the same thread without the firmware: {base['deadline_overruns']})" if base else "")
                     + (f"; A/A control: cyclictest {c['cyclictest_overruns']} vs cyclictest again {ctl['overruns']}"
                        if ctl and "overruns" in ctl else ""),
                     yes(c["ours_overruns"] <= c["cyclictest_overruns"])])
    if "tick" in f:
        for cfg in f["tick"]["configurations"]:
            rows.append([f"firmware tick, {cfg['configuration']} ({cfg['scenario']}), every module", "p99 ≤ 100 µs",
                         f"p50 {num(cfg['total']['p50_us'], 1)}, p99 **{num(cfg['total']['p99_us'], 1)}**, "
                         f"max {num(cfg['total']['max_us'], 1)} µs", yes(cfg["total"]["p99_us"] <= 100)])
    if "loop" in f:
        ft = f["loop"]["ours"]["firmware_tick_us"]
        rows.append([f"firmware tick in the periodic loop ({f['loop']['workload']['scenario']} replayed, woken every "
                     f"{f['loop']['config']['period_us']} µs)", "p99 ≤ 100 µs",
                     f"p50 {num(ft['p50_us'], 1)}, p99 **{num(ft['p99_us'], 1)}**, max {num(ft['max_us'], 1)} µs",
                     yes(ft["p99_us"] <= 100)])
    if "tick" in f:
        rows.append(["heap allocations after configure", "0",
                     f"**{f['tick']['heap_allocations_after_configure']}**"
                     + (f" (and {f['loop']['ours']['heap_allocations_in_loop']} in the RT loop)" if "loop" in f else ""),
                     yes(f["tick"]["heap_allocations_after_configure"] == 0
                         and ("loop" not in f or f["loop"]["ours"]["heap_allocations_in_loop"] == 0))])
    if "bus" in f:
        b = f["bus"]
        worst_c = max(v["load_percent"] for v in b["computed"]["buses"].values())
        worst_m = max((v["load_percent"] for m in b["measured"] for v in m["buses"].values()), default=0)
        rows.append(["bus load, every bus", f"< {num(b['budget_percent'])} %",
                     f"computed max {num(worst_c, 1)} %, measured max {num(worst_m, 1)} %",
                     yes(worst_c < b["budget_percent"] and worst_m < b["budget_percent"])])
    if "plant" in f:
        for s in f["plant"]["scenarios"]:
            rows.append([f"plant real-time factor, {s['scenario']}", "(none; > 1 is faster than real time)",
                         f"plant {num(s['rtf_plant'], 2)}×, whole lockstep {num(s['rtf_lockstep'], 2)}× "
                         f"(CPU time: {num(s['rtf_lockstep_cpu'], 2)}×)", "—"])
    return table(["figure", "target", "measured", "met"], rows)


def section_machine(f):
    any_j = next(iter(f.values()))
    m = any_j["machine"]
    ls = m.get("lscpu", {})
    v = m.get("virtualisation", {})
    rows = [
        ["CPU (lscpu)", f"{ls.get('Model name', '?')}, {ls.get('CPU(s)', m.get('cpus_online'))} CPU(s), "
                        f"{ls.get('Thread(s) per core', '?')} thread(s) per core, BogoMIPS {ls.get('BogoMIPS', '?')}"],
        ["kernel", f"{m.get('kernel_release')} `{m.get('kernel_version')}`"],
        ["kernel config", ", ".join(f"`{c}`" for c in m.get("kernel_config", [])) or "not exposed"],
        ["PREEMPT_RT", "yes" if m.get("preempt_rt") else "no (/sys/kernel/realtime absent)"],
        ["virtualisation", f"CPUID hypervisor flag: {num(v.get('cpuid_hypervisor_flag'))}; "
                           + ("kernel command line names Firecracker; " if v.get("kernel_cmdline_mentions_firecracker") else "")
                           + f"systemd-detect-virt: VM "
                           f"`{v.get('detect_virt_vm') or 'none'}`, container `{v.get('detect_virt_container') or 'none'}`; "
                           f"clock source `{v.get('clocksource')}`"],
        ["RT throttling", f"sched_rt_runtime_us = {m.get('sched_rt_runtime_us')}"],
    ]
    out = [table(["", ""], rows), ""]
    out.append("Load while measuring (from each JSON; 2 CPUs, so a load average above 2 means runnable tasks "
               "were waiting):")
    out.append("")
    lrows = []
    for k in KINDS:
        if k in f:
            lrows.append([f"`bench {k}`", load_line(f[k])])
    out.append(table(["bench", "load"], lrows))
    return "\n".join(out)


def section_loop(f, out_dir):
    j = f["loop"]
    o, t, c, cfg, w = j["ours"], j["cyclictest"], j["comparison"], j["config"], j["workload"]
    out = []
    out.append(f"Command: `{command_of(j)}`  ")
    out.append(f"cyclictest as run (per segment): `{t.get('command', '?')}` (version {t.get('version', '?')})")
    out.append("")
    rows = []
    for name, d, fifo, mlock in (("gripkit firmware loop", o, o["sched_fifo_granted"], o["mlockall_granted"]),
                                 ("cyclictest", t, t["sched_fifo_granted"], t["mlockall_granted"])):
        over = c["ours_overruns"] if d is o else c["cyclictest_overruns"]
        rows.append([name, d["samples"], num(d["min_us"]), num(d["p50_us"]), num(d["p99_us"]), num(d["p99_9_us"]),
                     num(d["max_us"]), d["late_wakeups"], over, num(fifo), num(mlock)])
    b = j.get("baseline")
    if b:
        rows.append(["same thread, no firmware (baseline)", b["samples"], num(b["min_us"]), num(b["p50_us"]),
                     num(b["p99_us"]), num(b["p99_9_us"]), num(b["max_us"]), b["late_wakeups"], b["deadline_overruns"],
                     num(o["sched_fifo_granted"]), num(o["mlockall_granted"])])
    ctl = j.get("control")
    if ctl:
        rows.append(["cyclictest again (A/A control)", ctl["samples"], num(ctl["min_us"]), num(ctl["p50_us"]),
                     num(ctl["p99_us"]), num(ctl["p99_9_us"]), num(ctl["max_us"]), ctl["late_wakeups"], ctl["overruns"],
                     num(t["sched_fifo_granted"]), num(t["mlockall_granted"])])
    out.append(table(["", "periods", "min µs", "p50 µs", "p99 µs", "p99.9 µs", "max µs", "late wake-ups (≥ period)",
                      "overruns", "SCHED_FIFO granted", "mlockall granted"], rows))
    out.append("")
    if "overrun_definition" in cfg:
        out.append(f"*Overruns*, the same definition on every row: {cfg['overrun_definition']}.")
        out.append("")
    sp = c.get("p99_ratio_spread")
    out.append(f"**p99_ratio = our p99 / cyclictest p99 = {num(c['p99_ratio'], 2)}**"
               + (f", 95 % interval {interval(sp['pooled_ci95'])} (bootstrap over the {sp['segments']} segments, "
                  f"{sp['bootstrap_resamples']} resamples); per-segment ratios: median {num(sp['segment_median'], 2)} "
                  f"(95 % interval {interval(sp['segment_median_ci95'])}), IQR {interval(sp['segment_iqr'])}, "
                  f"range {interval(sp['segment_range'])}" if sp else
                  f" (median of the per-segment ratios {num(c['p99_ratio_segment_median'], 2)}")
               + f"; p99.9 ratio {num(c['p99_9_ratio'], 2)}, max ratio {num(c['max_ratio'], 2)}"
               + (")" if not sp else "")
               + f". Target (ours ≤ 1.2 × cyclictest, no more overruns): {yes(c['target_met'])}"
               + (f"; against the noise: **{c['p99_verdict']}**." if "p99_verdict" in c else "."))
    out.append("")
    if ctl:
        cs = ctl["p99_ratio_spread"]
        out.append(f"**A/A control: cyclictest p99 / cyclictest-again p99 = {num(ctl['p99_ratio'], 2)}**, 95 % interval "
                   f"{interval(cs['pooled_ci95'])}; per-segment median {num(cs['segment_median'], 2)}, IQR "
                   f"{interval(cs['segment_iqr'])}, range {interval(cs['segment_range'])} (p50 ratio "
                   f"{num(ctl['p50_ratio'], 2)}). Two runs of the same program differ by this much in this run: it is "
                   "the noise floor a difference between ours and cyclictest has to clear.")
        out.append("")
    if "idle_p99_ratio" in c:
        isp = c.get("idle_p99_ratio_spread")
        oi = c.get("ours_vs_idle_p99_ratio_spread")
        out.append(f"The baseline (our thread without the firmware) against cyclictest: p50 ratio "
                   f"{num(c['idle_p50_ratio'], 2)}, p99 ratio {num(c['idle_p99_ratio'], 2)}"
                   + (f" (95 % interval {interval(isp['pooled_ci95'])})" if isp else "")
                   + f"; ours with the firmware: p50 ratio {num(c['p50_ratio'], 2)}"
                   + (f"; ours against the baseline (what the firmware's work adds): p99 ratio {num(oi['pooled'], 2)} "
                      f"(95 % interval {interval(oi['pooled_ci95'])})" if oi else "") + ".")
        out.append("")
    if "start_effect" in o:
        se = o["start_effect"]
        out.append(f"Start of a segment (every segment is a fresh thread, as every cyclictest run is a fresh process): "
                   f"the first {se['first_periods_per_segment']} periods of ours have p50 {num(se['first_p50_us'])} and "
                   f"p99 {num(se['first_p99_us'])} µs against p50 {num(se['all_p50_us'])} and p99 "
                   f"{num(se['all_p99_us'])} µs over all periods"
                   + (f" (baseline: {num(b['start_effect']['first_p50_us'])} / {num(b['start_effect']['first_p99_us'])} "
                      f"against {num(b['start_effect']['all_p50_us'])} / {num(b['start_effect']['all_p99_us'])} µs)"
                      if b and "start_effect" in b else "") + ".")
        out.append("")
    out.append(f"Period {cfg['period_us']} µs, priority {cfg['priority']}, {cfg['duration_s']} s for each series "
               f"({cfg.get('series', 'ours, cyclictest')}), in {cfg['segments']} segments of {cfg['segment_periods']} "
               "periods each, "
               f"{'pinned to CPU ' + str(cfg['cpu']) if cfg['cpu'] >= 0 else 'not pinned'}; "
               f"/dev/cpu_dma_latency held at 0 by ours: {num(o.get('dma_latency_held'))} (cyclictest does the same).")
    out.append("")
    out.append(img(out_dir, "bench-loop.png", "wake-up latency histograms, ours and cyclictest"))
    out.append("")
    out.append("Work in each of our periods (the firmware tick plus the replay of its inputs): "
               f"p50 {num(o['work_per_period_us']['p50'], 1)}, p99 {num(o['work_per_period_us']['p99'], 1)}, "
               f"max {num(o['work_per_period_us']['max'], 1)} µs; the firmware tick alone (executive cost hook): "
               f"p50 {num(o['firmware_tick_us']['p50_us'], 1)}, p99 {num(o['firmware_tick_us']['p99_us'], 1)}, "
               f"max {num(o['firmware_tick_us']['max_us'], 1)} µs. Heap allocations in the loop: "
               f"{o['heap_allocations_in_loop']}."
               + ("" if "thread_usage" not in o else
                  f" The loop thread's page faults (minor/major) and involuntary context switches over all its "
                  f"segments: {o['thread_usage']['minor_page_faults']}/{o['thread_usage']['major_page_faults']} and "
                  f"{o['thread_usage']['involuntary_context_switches']}"
                  + (f" (baseline: {b['thread_usage']['minor_page_faults']}/{b['thread_usage']['major_page_faults']} and "
                     f"{b['thread_usage']['involuntary_context_switches']})" if b and "thread_usage" in b else "") + "."))
    out.append("")
    if "max_event" in o:
        def ev(d):
            e = d["max_event"]
            return (f"{e['latency_ns'] / 1000:.0f} µs in segment {e['segment']}, period {e['period']}, on CPU {e['cpu']}; "
                    f"{d['cpu_migrations']} CPU migrations between periods")
        out.append(f"Largest wake-up latency of ours: {ev(o)}" + (f" (baseline: {ev(b)})" if b and "max_event" in b else "")
                   + ". cyclictest reports neither.")
        out.append("")
    out.append(f"Workload: the `{w['scenario']}` scenario recorded in lockstep ({w['recorded_ticks']} ticks, "
               f"{w['recorded_frames']} frames at the firmware's ports, "
               + (f"grasp outcome `{w['recorded_grasp_outcome']}` at {num(w['recorded_grasp_outcome_time_s'], 2)} s"
                  if w['recorded_grasp_outcome'] != "incomplete" else "no grasp outcome within the recording")
               + f"), replayed {w['replayed_ticks']} ticks "
               f"({w['stream_wraps']} wrap(s) of the stream, each a fresh configure); frames sent by the replayed "
               f"firmware that differ from the recording: **{w['replay_tx_mismatches']}**.")
    out.append("")
    seg = j.get("segments", [])
    if seg:
        has_idle = "idle_p99_us" in seg[0]
        has_ctl = "control_p99_us" in seg[0]

        def rt_others(sg):
            names = sorted(set(sg.get("load_before", {}).get("other_rt_threads", []) +
                               sg["load"].get("other_rt_threads", [])))
            return ", ".join(names) if names else "none"

        out.append("<details><summary>Per segment (order as run)</summary>\n")
        out.append(table(["#", "order", "ours p99 µs", "ours max µs", "ours overruns", "cyclictest p99 µs",
                          "cyclictest max µs", "p99 ratio"] + (["baseline p99 µs"] if has_idle else [])
                         + (["control p99 µs", "A/A p99 ratio"] if has_ctl else [])
                         + ["load 1 min", "other SCHED_FIFO/RR user threads (before, after)"],
                         [[i + 1, s["order"], num(s["ours_p99_us"]), num(s["ours_max_us"]), s["ours_deadline_overruns"],
                           num(s["cyclictest_p99_us"]), num(s["cyclictest_max_us"]), num(s["p99_ratio"], 2)]
                          + ([num(s["idle_p99_us"])] if has_idle else [])
                          + ([num(s["control_p99_us"]), num(s["control_p99_ratio"], 2)] if has_ctl else [])
                          + [num(s["load"]["loadavg_1m"], 2), rt_others(s)]
                          for i, s in enumerate(seg)]))
        out.append("\n</details>")
    return "\n".join(out)


def section_tick(f, out_dir):
    j = f["tick"]
    out = [f"Command: `{command_of(j)}`  ",
           f"Cost clock: {j['config']['cost_clock']}; percentiles: {j['config']['percentiles']}. "
           f"SCHED_FIFO granted: {num(j['config'].get('sched_fifo_granted', False))} (priority "
           f"{j['config'].get('priority', 0)}; {j['config'].get('fifo_scope', 'whole run')}). "
           f"Allocation counting: {j['config']['allocation_counting']}.", ""]
    for cfg in j["configurations"]:
        out.append(f"**{cfg['configuration']}** configuration (`{cfg['scenario']}`, {cfg['ticks']} ticks, grasp "
                   f"`{cfg['grasp_outcome']}`, every module ran: {num(cfg['every_module_ran'])}, overruns "
                   f"{cfg['overruns']}, heap allocations after configure **{cfg['heap_allocations_after_configure']}**)")
        out.append("")
        rows = [[m["name"], num(m["rate_hz"]), m["runs"], num(m["p50_us"], 2), num(m["p99_us"], 2), num(m["max_us"], 1),
                 num(m["mean_us"], 2)] for m in cfg["modules"]]
        tt = cfg["total"]
        rows.append(["**total tick**", "1000", tt["runs"], f"**{num(tt['p50_us'], 2)}**", f"**{num(tt['p99_us'], 2)}**",
                     f"**{num(tt['max_us'], 1)}**", f"**{num(tt['mean_us'], 2)}**"])
        out.append(table(["module", "rate Hz", "runs", "p50 µs", "p99 µs", "max µs", "mean µs"], rows))
        out.append("")
    pf = j.get("potential_field")
    if pf:
        out.append(f"Potential field `step()` against source count ({pf['rcps']} RCPs, 3/4 attractors, 1/4 repulsors, "
                   f"no contact; {pf['note']}):")
        out.append("")
        out.append(table(["sources", "steps", "p50 µs", "p99 µs", "max µs", "mean µs", "µs per 1000 sources (p50)",
                          "heap allocations"],
                         [[p["sources"], p["steps"], num(p["p50_us"], 2), num(p["p99_us"], 2), num(p["max_us"], 1),
                           num(p["mean_us"], 2), num(1000 * p["p50_us"] / p["sources"], 2), p["heap_allocations"]]
                          for p in pf["points"]]))
        out.append("")
        out.append(img(out_dir, "bench-pf.png", "potential field cost against sources"))
    return "\n".join(out)


def section_bus(f):
    j = f["bus"]
    out = [f"Command: `{command_of(j)}`  ",
           f"Computed from `{os.path.relpath(j['computed']['schedule'], start=os.getcwd()) if os.path.isabs(j['computed']['schedule']) else j['computed']['schedule']}` "
           f"at {j['computed']['bitrate']} bit/s with worst-case bit stuffing (hal/api/can_timing.hpp, the model of "
           "`gripkit can busload`); measured on the in-process buses of lockstep runs (same bit model, the frames "
           "the firmware and the emulated devices actually sent, bring-up SDO/NMT traffic included; the peak is the "
           "busiest 100 ms window).", ""]
    buses = list(j["computed"]["buses"].keys())
    header = ["bus", "computed frames/s", "computed load %"]
    for m in j["measured"]:
        header += [f"measured load % ({m['scenario']})", f"peak 100 ms % ({m['scenario']})"]
    rows = []
    for b in buses:
        c = j["computed"]["buses"][b]
        r = [b, num(c["frames_per_s"], 1), num(c["load_percent"], 1)]
        for m in j["measured"]:
            mb = m["buses"].get(b)
            if not mb or mb["frames"] == 0:
                r += ["— (no device)", "—"]
            else:
                r += [num(mb["load_percent"], 1), num(mb["peak_100ms_window_load_percent"], 1)]
        rows.append(r)
    out.append(table(header, rows))
    out.append("")
    out.append("Runs: " + "; ".join(f"`{m['scenario']}` ({m['tool']}) {num(m['virtual_s'], 1)} s virtual, grasp "
                                   f"`{m['grasp_outcome']}`" for m in j["measured"]) + ".")
    out.append("")
    out.append(f"Highest control rate under {num(j['budget_percent'])} % (1 Mbit/s arbitration; the rate on the "
               "firmware's 1 kHz base is the largest 1000/n Hz below it):")
    out.append("")
    out.append(table(["bus", "frames per cycle", "cycle µs", "background %", "max rate Hz", "on 1 kHz base Hz",
                      "default Hz", "load at default %"],
                     [[r["bus"] + ": " + r["variant"], r["frames_per_cycle"], num(r["cycle_us"], 1),
                       num(r["background_load_percent"], 1), num(r["max_rate_hz"]), num(r["max_rate_on_1khz_base_hz"], 1),
                       num(r["default_rate_hz"]), num(r["load_at_default_rate_percent"], 1)] for r in j["max_control_rate"]]))
    return "\n".join(out)


def section_plant(f):
    j = f["plant"]
    out = [f"Command: `{command_of(j)}`", ""]
    out.append(table(["scenario", "tool", "step ms", "integrator", "virtual s", "grasp", "RTF plant", "RTF lockstep",
                      "RTF lockstep (CPU time)", "plant share of a step"],
                     [[s["scenario"], s["tool"], num(s["step_ms"]), f"{s['integrator']} ({s.get('integrator_accuracy', '?')})",
                       num(s["virtual_s"], 1), s["grasp_outcome"], num(s["rtf_plant"], 2), num(s["rtf_lockstep"], 2),
                       num(s["rtf_lockstep_cpu"], 2), num(s["plant_share_of_step"], 2)] for s in j["scenarios"]]))
    out.append("")
    out.append("RTF = virtual time / wall time. *RTF plant* counts only `Plant::step()`; *RTF lockstep* the whole "
               "lockstep tick (buses, emulated devices, firmware, host client, plant); the CPU-time column divides "
               "by the thread's CPU time instead, which waiting for a CPU on this shared machine does not inflate.")
    return "\n".join(out)


EXPLANATION = """\
## What the numbers mean

**Wake-up latency** is the time from the absolute deadline a periodic thread programmed with
`clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` to the moment it runs again and reads the clock. It is the
kernel's and the machine's contribution to jitter, before any firmware work: timer interrupt delivery, the
scheduler switching to the woken SCHED_FIFO thread, and whatever kept the CPU from doing so. cyclictest
measures exactly this and nothing else, so it is the floor for any loop on this machine; the question the
loop benchmark answers is whether the firmware's loop adds to that floor (by its own memory, cache or
system-call behaviour) or only inherits it. A ratio near 1 means the firmware loop is as good as the
machine allows; the absolute numbers describe the machine, not gripkit.

**How the two are compared.** Both run one thread at the same SCHED_FIFO priority and period, with mlockall
and `/dev/cpu_dma_latency` at 0, for the same number of periods, truncated to whole microseconds and put in
the same 1 µs histogram, and their percentiles are computed by the same nearest-rank code. They run one after
the other, not at the same time: running both at once on 2 CPUs would make each the other's noise (two
SCHED_FIFO threads, the compilers of the other engineers pushed onto whatever is left). Run sequentially,
they see different moments of a machine whose load changes by the second, so the run is cut into short
segments (1 s by default); in each segment every series runs once, in an order rotated by one per segment
and reversed every other round (with two series: ours, cyclictest, cyclictest, ours, ...: ABBA), so every
series holds every position equally often and all pool the same stretch of time.

**The A/A control.** A second, independent cyclictest series runs in the same rotation. cyclictest against
itself can only differ by chance (the machine's load in its time slots), so its p99 ratio and interval are
the noise floor of the ratio in that same run: a difference between ours and cyclictest means something only
where it clears that floor. With `--baseline` another series runs the same `hal::PeriodicThread` and
measurement body without the firmware tick, so that a difference can be put on the thread (the baseline
differs from cyclictest too) or on the work (only ours differs from the baseline: the tick evicts the kernel's
wake-up path from the caches).

**The statistics.** `p99_ratio` is, as the issue defines it, our pooled p99 over all periods divided by
cyclictest's pooled p99. The pooled p99 is owned by the few slowest segments, so the report also gives the
ratio of each segment's p99s (median and interquartile range) and 95 % intervals from a bootstrap that
resamples whole segments with replacement, ours and cyclictest of the same segment together (2000 resamples,
fixed seed). A target of 1.2 inside the interval means one run on this machine cannot tell whether it is met.

**The workload** in each of our periods is the real `Firmware::tick()` with every module of the configuration
(bus pump, host link, host commands, F/T driver, collision detector, safety supervisor, sequencer, arm
trajectory + IK, arm driver, gripper force-stop and driver, status) fed with the frames its ports received in
a lockstep run of the scenario, at the recorded tick times. The plant is not in the loop: gripkit-fw runs
only the firmware (the plant is another process), and a Simbody step in the periodic thread would measure
the plant. Because the firmware is deterministic, the replay does the same work as the lockstep run did;
the count of sent frames that differ from the recording (reported with the workload above) checks
that.

**Overruns**, one definition for both: a period whose next deadline had passed when the loop went back to
sleep. Both then skip the deadlines that passed (cyclictest advances its next deadline past the time it woke;
`hal::PeriodicThread` with `--catch-up 0`, the default here, past the time its body ended) instead of running
late periods back to back. For ours the count is `hal::PeriodicThread`'s deadline overruns (wake-up latency +
firmware work > period). cyclictest reads the clock and goes back to sleep; its bookkeeping in between (well
under 1 µs) is not timed, so its count is its late wake-ups (latency ≥ period). Ours' late wake-ups alone are
in the table too: the difference between the two columns of ours is periods that the firmware's work pushed
over the deadline.

**Systematic differences between the two loops, checked.** (1) *Where the clock is read:* both read
CLOCK_MONOTONIC first thing after `clock_nanosleep` returns; ours takes the thread's own wake-up time
(`PeriodicThread::wake_ns()`), not a second read inside the body after the thread's own bookkeeping. That
second read would lag by 90 ns (median), 0.23 µs (p99) and at most 0.52 µs (a probe of 10000 periods at
SCHED_FIFO 80, loaded machine), less than 1 µs on any p99. (2) *Skip rule:* as above, the same up to the work.
(3) *A fresh thread per segment:* each of our segments starts a new thread, as each cyclictest segment starts a
new process; the report gives the first periods of ours separately (start effect). (4) *Memory locking and process size:* both
mlockall (ours locks the whole process, about 260 MB with the recording, before the first segment; no page
faults in the loop, see the thread usage). A one-off probe (the bare `hal::PeriodicThread` in a small process
against the same in a process with 260 MB locked and touched, 24 × 1 s ABBA, loaded machine) gave a p99 ratio
of 0.98 (per-segment median 1.15, IQR 0.57–1.70): no effect of the process size that the noise resolves.
(5) *Timer slack:* none for either under SCHED_FIFO (the kernel gives real-time tasks zero slack;
`prctl(PR_GET_TIMERSLACK)` in our loop thread returns 0). (6) *Pinning:* neither is pinned unless `--cpu` is
given, then both are (`-a`); the report counts our thread's CPU migrations (sched_getcpu every period).
(7) *The other threads:* during our segment the process has two threads, the loop and the main thread blocked
in `join()`; cyclictest's main thread wakes every 10 ms to check whether its thread is done (about 100
voluntary switches a second, seen in /proc). *Not resolved:* the bare thread tends to a higher p99 than
cyclictest: the baseline series gave 1.22, 1.40 and 1.33 × cyclictest in three loaded runs, and a one-off
probe of the bare thread in a small process against cyclictest (24 × 1 s ABBA) 1.09 pooled, per-segment
median 1.24 (IQR 0.95–1.69). The two loops differ only in their bookkeeping between wake-ups; whether this is
real or the machine's noise needs the quiet-machine run (the baseline and control rows above).

**Why the tail is what it is here.** {machine_sentence} Three things then bound the tail, and none of them
is in gripkit's control:
1. *The hypervisor.* A vCPU is a host thread. When the host deschedules it (other guests, host work), the
   guest does not run at all: no interrupt, no scheduler, nothing the guest kernel or a SCHED_FIFO priority
   can do. Those gaps appear as wake-up latencies of hundreds of microseconds to milliseconds in both
   histograms alike; they are the maxima.
2. *A non-RT kernel.* Without PREEMPT_RT, interrupt handlers, softirqs and long non-preemptible kernel
   sections (page-cache and memory-management work of the compilers, RCU callbacks) run before the woken
   SCHED_FIFO thread; with `PREEMPT_NONE` a kernel path runs until it reaches a preemption point. PREEMPT_RT
   makes most of these preemptible threads and typically brings cyclictest's maximum on bare metal to tens
   of microseconds.
3. *Timer delivery in a guest* goes through the emulated local APIC (TSC-deadline timer programmed through a
   VM exit) and the hypervisor's own timer, which sets the floor of a few tens of microseconds seen as the
   minimum and median.
So p50 says how quickly this guest wakes up when nothing is in the way, p99 and above say how often the
machine is in the way, and only the *ratio* says something about gripkit. On a PREEMPT_RT kernel on bare
metal with isolated CPUs (`isolcpus`, `nohz_full`, IRQ affinity away from the RT CPU) the same command gives
the figures that matter for a robot.

**Tick cost depends on what ran on the CPU before the tick.** In the periodic loop each tick follows a
sleep during which other processes (here: the compilers) ran on the CPU, so the firmware's code and data come
back from memory; in lockstep the ticks follow each other with only the plant in between. The loop's figure
is the one gripkit-fw sees. `bench tick --priority N` runs each tick inside a SCHED_FIFO window (a system
call just before it) so that no other process preempts it mid-tick, while the plant stays at normal priority:
a plant running flat out at real-time priority would trip the kernel's RT throttling and starve the other
users of that CPU.

**Tick cost** is the wall time of `Firmware::tick()` (and of each module inside it) measured by the
executive's cost hook (`fw::TimeSource`, CLOCK_MONOTONIC), in lockstep runs of the scenario: the same code
and the same inputs as on a robot. Its median is the firmware's cost; its maximum on this machine includes
preemption by the hypervisor and, unless measured on a SCHED_FIFO thread, by the other processes, so it is
an upper bound of the work, not the work.

**Heap allocations** are counted by an interposed malloc (tests/support/alloc_guard.hpp) armed around every
firmware tick after configure (in `bench tick`), and around the whole periodic loop (in `bench loop`, where
nothing else runs in the process): a real count, not an assumption.
"""


def section_limits(f):
    out = []
    if "loop" in f:
        j = f["loop"]
        seg = [s["p99_ratio"] for s in j.get("segments", [])]
        c = j["comparison"]
        sp, ctl = c.get("p99_ratio_spread"), j.get("control")

        def overlap(a, b):
            return a[0] <= b[1] and b[0] <= a[1]

        def holds(iv, v):
            return iv[0] <= v <= iv[1]

        if sp and ctl:
            cs = ctl["p99_ratio_spread"]
            out.append(f"- **Noise against effect.** Two identical cyclictest series in this run differ by a p99 ratio "
                       f"of {ctl['p99_ratio']:.2f} (95 % interval {interval(cs['pooled_ci95'])}, per-segment IQR "
                       f"{interval(cs['segment_iqr'])}); ours against cyclictest: {c['p99_ratio']:.2f} (95 % interval "
                       f"{interval(sp['pooled_ci95'])}, per-segment IQR {interval(sp['segment_iqr'])}). "
                       + ("The two intervals overlap: in this run the difference between ours and cyclictest is not "
                          "distinguishable from the difference between cyclictest and itself."
                          if overlap(sp["pooled_ci95"], cs["pooled_ci95"]) else
                          "The intervals do not overlap: the difference between ours and cyclictest is larger than the "
                          "difference between cyclictest and itself.")
                       + (" The target 1.2 lies inside ours' interval: one run on this machine can neither confirm nor "
                          "refute it." if holds(sp["pooled_ci95"], 1.2) else ""))
            half = (cs["pooled_ci95"][1] - cs["pooled_ci95"][0]) / 2
            n = cs.get("segments", 0)
            if half > 0.1 and n:
                need = int(n * (half / 0.1) ** 2 + 0.999)
                out.append(f"- **How long a run would resolve ±0.1.** The A/A interval is ±{half:.2f} wide with {n} "
                           f"segments; intervals narrow about as 1/√segments, so at this noise about {need} segments "
                           f"(`DURATION={need * j['config']['segment_periods'] * j['config']['period_us'] // 1000000}`, "
                           "per series) would be needed. A quiet machine needs far fewer.")
            out.append(f"- **Overruns are noisy too.** cyclictest against itself: {c['cyclictest_overruns']} against "
                       f"{ctl['overruns']} overruns; ours {c['ours_overruns']}. A difference between ours and cyclictest "
                       "smaller than the A/A difference says nothing.")
        elif seg:
            out.append(f"- **Noise is larger than the effect.** Per-segment p99 ratios range from {min(seg):.2f} to "
                       f"{max(seg):.2f} around the pooled {c['p99_ratio']:.2f}: on this machine a "
                       "difference of ±20 % between ours and cyclictest is within the noise of one run.")
        base = j.get("baseline")
        if base:
            isp, oi = c.get("idle_p99_ratio_spread"), c.get("ours_vs_idle_p99_ratio_spread")
            text = (f"- **Thread or work.** Ours had {c['ours_overruns']} overruns and p99 {j['ours']['p99_us']:.0f} µs, "
                    f"the same thread without the firmware {base['deadline_overruns']} and {base['p99_us']:.0f} µs, "
                    f"cyclictest {c['cyclictest_overruns']} and {j['cyclictest']['p99_us']:.0f} µs.")
            if isp and oi:
                text += (" The bare thread against cyclictest: p99 ratio "
                         f"{isp['pooled']:.2f} ({interval(isp['pooled_ci95'])}, "
                         + ("1 inside: no difference the noise can resolve" if holds(isp["pooled_ci95"], 1.0) else
                            f"1 outside: in this run the bare thread was {'slower' if isp['pooled'] > 1 else 'faster'} "
                            "than cyclictest") + "); ours against the bare thread: "
                         f"{oi['pooled']:.2f} ({interval(oi['pooled_ci95'])}, "
                         + ("1 inside: the firmware's work adds nothing the noise can resolve" if holds(oi["pooled_ci95"], 1.0)
                            else f"1 outside: in this run ours with the firmware was "
                                 f"{'slower' if oi['pooled'] > 1 else 'faster'} than the bare thread") + "). "
                         "These intervals are per comparison; with three comparisons in one run, one of them "
                         "excluding 1 by chance is not rare.")
            out.append(text)
        if j["ours"]["max_us"] > 10 * max(j["cyclictest"]["max_us"], 1):
            out.append(f"- **Single outliers.** Ours' maximum {j['ours']['max_us']:.0f} µs against cyclictest's "
                       f"{j['cyclictest']['max_us']:.0f} µs is one event; the thread usage above says whether the thread "
                       "took a page fault or was preempted inside the guest in it.")
        out.append("- **Sequential, not simultaneous.** Ours and cyclictest never run at the same moment; ABBA/rotating "
                   "segments spread the machine's drift over both, but a burst of load (someone's link step) lands in "
                   "one series only.")
        out.append("- **Replayed inputs.** The firmware's frames arrive exactly as they did in lockstep (all at the tick "
                   "boundary), not asynchronously from a wire; the work per tick is the real one (checked frame by "
                   "frame), the arrival pattern is the simulator's. The replay and the measurement add "
                   f"{j['ours']['work_per_period_us']['p50'] - j['ours']['firmware_tick_us']['p50_us']:.1f} µs per period "
                   "at the median (work per period minus firmware tick).")
        out.append("- **Not pinned, not isolated.** Without `--cpu` both run on whichever vCPU the scheduler picks; "
                   "nothing is isolated (`isolcpus`, IRQ affinity), as on a robot it would be.")
    if "tick" in f:
        pf = f["tick"].get("potential_field", {})
        if pf and not pf.get("in_firmware_tick", True):
            out.append("- **The hand tick above has no potential field.** The hand module runs it only while exploring; "
                       "the potential field is measured on its own (table above): add its step cost at the source "
                       "count in use to the hand tick of an exploration.")
        for cfg in f["tick"]["configurations"]:
            if cfg["grasp_outcome"] in ("incomplete", "timeout"):
                out.append(f"- **{cfg['scenario']} does not finish its grasp within the measured ticks** (outcome "
                           f"`{cfg['grasp_outcome']}`): its tick figures cover the part of the sequence reached in that time.")
        out.append("- **Tick maxima include the hypervisor.** SCHED_FIFO keeps other guest processes out of a tick, "
                   "not the host: a descheduled vCPU shows as a slow tick.")
    if "bus" in f:
        out.append("- **Measured bus load is what lockstep sends.** The host bus carries no 30 Hz vision stream in "
                   "these scenarios, so its measured load is far below the schedule's worst case; the in-process bus "
                   "uses the same worst-case stuffing model as the computation, so computed and measured agree by "
                   "construction on periodic traffic and differ only by the traffic actually sent.")
    if "plant" in f:
        out.append("- **RTF on a loaded machine.** Wall-time RTF depends on how many engineers compile at the moment; "
                   "the CPU-time column is the more stable figure.")
    return "\n".join(out)


def section_fuzz(z):
    m = z["machine"]
    load = m.get("load_average", [0, 0, 0])
    rows = []
    for t in z["targets"]:
        def grown(k):
            return f"{num(t[k + '_start'])} → {num(t[k])}" if t.get(k + "_start") is not None else num(t[k])
        rows.append([f"`fuzz_{t['target']}`", num(t["executions"]), num(t["exec_per_s"]), grown("cov"), grown("ft"),
                     f"{t['seed_inputs']} / {t['seed_bytes'] / 1024:.1f}", f"{t['corpus_inputs']} / {t['corpus_bytes'] / 1024:.1f}",
                     "**crash**" if t["crashed"] else "none"])
    return "\n".join([
        f"Command: `tools/bench/fuzz_campaign --seconds {z['seconds_per_target']} --json OUT/fuzz.json` "
        f"({m.get('compiler', '?')}, {m.get('cpus_online', '?')} CPUs, load average "
        f"{load[0]:.2f} before and {m.get('load_average_after', [0])[0]:.2f} after). Each target of `tests/fuzz` runs "
        f"{z['seconds_per_target']} s, one after the other, from a copy of its seed corpus `tests/fuzz/corpus/<name>/`; "
        "the figures are libFuzzer's final statistics. The default is 600 s per target (`--seconds`); "
        "`--targets a,b` picks targets, `--minimize-into DIR` writes each merged corpus (how the seed corpora "
        "are made). The campaign is not part of `run_all.sh`; put its JSON in OUT to have this section.",
        "",
        table(["target", "executions", "exec/s", "cov (edges)", "ft (features)", "seeds (inputs / KB)",
               "corpus at the end (inputs / KB)", "crash"], rows),
        "",
        "The targets are the `fuzz` preset's: clang, `-O0 -g` (Debug) with ASan and UBSan, so exec/s is that of a "
        "checked build on a shared CPU, not the parsers' speed. *cov* counts covered edges and *ft* libFuzzer's "
        "features (edges with hit counts), after loading the seeds → at the end when the JSON has both; a run "
        "that adds few of either over its seeds means the seed corpus already reaches what the target can reach "
        "in that time."])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json", nargs="+", help="gripkit bench --json files (loop, tick, bus, plant)")
    ap.add_argument("--docs-dir", default="docs", help="where the report goes, to find img/bench-*.png (default docs)")
    a = ap.parse_args()
    f = load(a.json)
    fuzz = f.pop("fuzz", None)
    if not f:
        fail("a fuzz campaign JSON needs at least one gripkit bench JSON next to it")
    out = ["# Benchmarks", "",
           "<!-- Generated by tools/bench/report/make_report.py from the JSON figures of `gripkit bench`; do not edit. -->",
           "",
           "The figures of the firmware and the plant (firmware tick cost, loop wake-up latency against cyclictest in the same "
           "run, heap allocations after configure, bus load, plant real-time factor), measured by `gripkit bench`. "
           "**One command, from the repository root, rebuilds `gripkit`, measures every JSON and figure, and "
           "regenerates this page:**",
           "",
           "```sh",
           "tools/bench/report/run_all.sh",
           "```",
           "",
           "It builds the `gripkit` target in `build/h-bench` (unless `GRIPKIT=path/to/gripkit` is given), writes "
           "`build/bench/{loop,tick,bus,plant}.json` (`OUT=dir` to change) and `docs/img/bench-{loop,pf}.png`, and "
           "then runs `python3 tools/bench/report/make_report.py OUT/*.json > docs/benchmarks.md`. `DURATION=s` "
           "(default 60) is the length of each of the four loop series (ours, cyclictest, the bare thread, the A/A "
           "cyclictest), so the loop bench takes about 4 × DURATION plus the recording; `PRIORITY=n` (default 80).",
           "",
           ("**Load conditions, honestly:** these figures were measured on a 2-CPU virtual machine while other "
            "engineers were compiling and testing on it (a 1-minute load average above 1 before a bench; see the "
            "load averages below). Latency tails and cost maxima are the machine's; medians and the ours-to-cyclictest "
            "ratio, read against the A/A control, are the meaningful part."
            if loaded(f) else
            "**Load conditions:** measured on a 2-CPU virtual machine with a 1-minute load average at or below 1 "
            "before each bench (see below), i.e. without other users' builds. The tails are still the "
            "hypervisor's and the kernel's (see *What the numbers mean*).")
           + " Targets are reported here, never asserted in tests.",
           "",
           "## Summary", "", section_summary(f), "",
           "## Machine", "", section_machine(f), ""]
    missing = [k for k in KINDS if k not in f]
    if missing:
        out += [f"*Not measured in this report: {', '.join(missing)}.*", ""]
    if "loop" in f:
        out += ["## 1. Loop wake-up latency against cyclictest", "", section_loop(f, a.docs_dir), ""]
    if "tick" in f:
        out += ["## 2. Firmware tick cost and heap allocations", "", section_tick(f, a.docs_dir), ""]
    if "bus" in f:
        out += ["## 3. CAN bus load", "", section_bus(f), ""]
    if "plant" in f:
        out += ["## 4. Plant real-time factor", "", section_plant(f), ""]
    if fuzz:
        out += ["## 5. Fuzz campaign", "", section_fuzz(fuzz), ""]
    limits = section_limits(f)
    if limits:
        out += ["## Limitations of these figures", "", limits, ""]
    m = next(iter(f.values()))["machine"]
    v = m.get("virtualisation", {})
    kind = ("a Firecracker microVM" if v.get("kernel_cmdline_mentions_firecracker") else
            "a virtual machine" if v.get("cpuid_hypervisor_flag") else "bare metal (no hypervisor flag)")
    preempt = [c.split("=")[0].replace("CONFIG_", "") for c in m.get("kernel_config", []) if c.startswith("CONFIG_PREEMPT")]
    sentence = (f"This machine is {kind} (CPUID hypervisor flag {num(v.get('cpuid_hypervisor_flag'))}, clock source "
                f"`{v.get('clocksource')}`) running kernel {m.get('kernel_release')} built "
                f"{'/'.join('`' + p + '`' for p in preempt) or 'with an unknown preemption model'}, "
                f"{'with' if m.get('preempt_rt') else 'not'} PREEMPT_RT, with {m.get('cpus_online')} CPUs"
                + (" shared with other engineers compiling C++ at the same time." if loaded(f) else "."))
    out.append(EXPLANATION.replace("{machine_sentence}", sentence))
    sys.stdout.write("\n".join(out))


if __name__ == "__main__":
    main()
