// gripkit bench: tick cost, loop latency, heap use, bus load, plant speed (docs/benchmarks.md is generated
// from their JSON).
//
//   gripkit bench loop  --period-us P --duration-s D [--priority N] [--cpu C] [--json OUT] [--png OUT]
//   gripkit bench tick  [--ticks N] [--json OUT] [--png OUT]
//   gripkit bench bus   [--schedule FILE] [--json OUT]
//   gripkit bench plant [--duration-s S] [--json OUT]
// Without --json the JSON goes to stdout; progress and a summary go to stderr (-q: none).
// Exit status: 0 measured (targets are reported in the JSON, never asserted), 1 run-time failure,
// 2 bad input.
#include <cstdio>
#include <fstream>
#include <memory>

#include "tools/gripkit/bench_commands.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools::bench {

void write_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return;
  }
  std::ofstream out(path);
  out << text;
  if (!out) throw Failure("cannot write '" + path + "'");
}

}  // namespace gk::tools::bench

namespace {

using namespace gk::tools::bench;

void add_bench(CLI::App& app) {
  CLI::App* bench =
      app.add_subcommand("bench", "benchmarks: loop latency vs cyclictest, tick cost, bus load, plant RTF");
  bench->require_subcommand(1);

  auto lo = std::make_shared<LoopOptions>();
  CLI::App* loop = bench->add_subcommand("loop",
                                         "wake-up latency of the firmware's periodic loop (a recorded "
                                         "lockstep scenario replayed through the real "
                                         "Firmware every period) against cyclictest at the same period, "
                                         "priority and duration, in interleaved segments");
  loop->add_option("--period-us", lo->period_us, "period in microseconds (default 1000)")
      ->check(CLI::Range(100, 100000));
  loop->add_option("--duration-s", lo->duration_s, "seconds for each of ours and cyclictest (default 60)")
      ->check(CLI::Range(1, 86400));
  loop->add_option("--priority", lo->priority, "SCHED_FIFO priority of both, 0 = SCHED_OTHER (default 80)")
      ->check(CLI::Range(0, 99));
  loop->add_option("--cpu", lo->cpu, "pin both to this CPU (default: not pinned)");
  loop->add_option(
      "--segment-s", lo->segment_s,
      "length of one segment in seconds; every series runs this long once per segment (default 1)");
  loop->add_option("--scenario", lo->scenario,
                   "scenario whose firmware workload is replayed (default pick-box)");
  loop->add_option("--config", lo->config, "firmware parameters (default: as gripkit run)");
  loop->add_option("--record-s", lo->record_s,
                   "virtual seconds recorded; the stream wraps (default: the scenario's)");
  loop->add_option("--cyclictest", lo->cyclictest, "cyclictest program (default: cyclictest on $PATH)");
  loop->add_option("--histogram-max-us", lo->histogram_max_us,
                   "histogram range, both (default max(10 x period, 10000))");
  loop->add_option(
          "--catch-up", lo->catch_up,
          "late ticks run back to back up to this many periods behind (default 0: missed deadlines are "
          "skipped, as cyclictest does)")
      ->check(CLI::Range(0, 1000));
  loop->add_flag(
      "--baseline", lo->baseline,
      "also run the same periodic thread with no firmware work, interleaved as a third series (separates "
      "the thread from its work; takes 3 x the duration)");
  loop->add_flag(
      "--control,!--no-control", lo->control,
      "A/A control: also run a second cyclictest series in the same rotation, so that the report states how "
      "far the ratio of two identical programs strays from 1 in this run (default on; takes 1 x the "
      "duration)");
  loop->add_option("--resamples", lo->resamples, "bootstrap resamples for the 95 % intervals (default 2000)")
      ->check(CLI::Range(0, 100000));
  loop->add_option("--json", lo->json_out, "write the figures as JSON to OUT (default stdout)")
      ->type_name("OUT");
  loop->add_option("--png", lo->png_out, "write the latency histograms (log counts) as PNG")
      ->type_name("OUT");
  loop->add_flag("-q,--quiet", lo->quiet, "no progress on stderr");
  loop->callback([lo] {
    if (lo->cpu < -1) throw gk::tools::UsageError("bench loop: --cpu must be >= 0");
    run_bench_loop(*lo);
  });

  auto to = std::make_shared<TickOptions>();
  CLI::App* tick = bench->add_subcommand(
      "tick",
      "per-module and total firmware tick cost (gripper and hand configurations), heap allocations after "
      "configure, potential-field cost against source count");
  tick->add_option("--ticks", to->ticks, "lockstep ticks per configuration (default 10000)");
  tick->add_option("--scenario", to->scenarios, "scenarios (default pick-box hand-sphere)");
  tick->add_option("--config", to->config, "firmware parameters (default: as gripkit run)");
  tick->add_option("--pf-sources", to->pf_sources,
                   "potential-field source counts (default 256 512 ... 8192)");
  tick->add_option("--pf-steps", to->pf_steps, "potential-field steps per source count (default 2000)");
  tick->add_option("--priority", to->priority,
                   "run each firmware tick (and each potential-field run) at SCHED_FIFO of this priority, "
                   "the plant at SCHED_OTHER; 0 = as started (default 0)")
      ->check(CLI::Range(0, 99));
  tick->add_option("--json", to->json_out, "write the figures as JSON to OUT (default stdout)")
      ->type_name("OUT");
  tick->add_option("--png", to->png_out, "write the potential-field cost curve as PNG")->type_name("OUT");
  tick->add_flag("-q,--quiet", to->quiet, "no progress on stderr");
  tick->callback([to] { run_bench_tick(*to); });

  auto bo = std::make_shared<BusOptions>();
  CLI::App* bus = bench->add_subcommand("bus",
                                        "CAN load per bus computed from the schedule and measured on the "
                                        "in-process buses of lockstep runs, and the "
                                        "highest control rate under the budget for classic CAN and CAN FD");
  bus->add_option("--schedule", bo->schedule, "schedule file (default config/schedules/default.txt)");
  bus->add_option("--scenario", bo->scenarios, "scenarios to measure (default pick-box hand-sphere)");
  bus->add_option("--config", bo->config, "firmware parameters (default: as gripkit run)");
  bus->add_option("--duration-s", bo->duration_s,
                  "virtual seconds per run (default: until 0.3 s after the outcome)");
  bus->add_option("--budget", bo->budget_percent, "load budget in percent (default 60)");
  bus->add_option("--json", bo->json_out, "write the figures as JSON to OUT (default stdout)")
      ->type_name("OUT");
  bus->add_flag("-q,--quiet", bo->quiet, "no progress on stderr");
  bus->callback([bo] { run_bench_bus(*bo); });

  auto po = std::make_shared<PlantOptions>();
  CLI::App* plant = bench->add_subcommand("plant",
                                          "real-time factor per scenario at its 1 ms step (plant alone, "
                                          "whole lockstep step, and CPU-time based)");
  plant->add_option("--scenario", po->scenarios, "scenarios (default pick-box hand-sphere)");
  plant->add_option("--config", po->config, "firmware parameters (default: as gripkit run)");
  plant->add_option("--duration-s", po->duration_s, "virtual seconds per scenario (default 10)");
  plant->add_option("--json", po->json_out, "write the figures as JSON to OUT (default stdout)")
      ->type_name("OUT");
  plant->add_flag("-q,--quiet", po->quiet, "no progress on stderr");
  plant->callback([po] { run_bench_plant(*po); });
}

}  // namespace

GK_REGISTER_COMMAND(bench, add_bench);
