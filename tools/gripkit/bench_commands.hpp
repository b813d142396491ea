#pragma once
// The `gripkit bench` sub-commands (cmd_bench.cpp parses, these run). Each writes its figures as JSON
// (--json OUT, or stdout) and a short summary on stderr unless quiet. Throws UsageError for bad input,
// Failure for run-time failures (tools/gripkit/command.hpp). Not real-time code (the loop body inside
// bench loop is).

#include <cstdint>
#include <string>
#include <vector>

namespace gk::tools::bench {

struct LoopOptions {
  int period_us = 1000;
  int duration_s = 60;     // ours and cyclictest each run this long (interleaved segments)
  int priority = 80;       // SCHED_FIFO priority (0: SCHED_OTHER)
  int cpu = -1;            // pin both to this CPU (-1: not pinned)
  double segment_s = 1.0;  // segment length (each series runs this long once per segment)
  std::string scenario = "pick-box";
  std::string config;     // firmware parameter file ("" = gripkit run's default)
  double record_s = 0.0;  // virtual seconds recorded (0 = the scenario's duration)
  std::string cyclictest = "cyclictest";
  std::uint32_t histogram_max_us = 0;  // 0: max(10 x period, 10000 us)
  bool baseline = false;  // also run the same thread without the firmware (a third interleaved series)
  bool control = true;    // also run a second cyclictest series: the A/A noise floor of the ratio
  int resamples = 2000;   // bootstrap resamples of the segments for the 95 % intervals
  int catch_up = 0;  // hal::PeriodicConfig::max_catch_up_periods (0: skip missed deadlines, as cyclictest)
  std::string json_out;
  std::string png_out;
  bool quiet = false;
};
void run_bench_loop(const LoopOptions& options);

struct TickOptions {
  std::uint64_t ticks = 10000;  // per configuration
  std::vector<std::string> scenarios{"pick-box", "hand-sphere"};
  std::string config;
  std::vector<int> pf_sources{256, 512, 1024, 2048, 4096, 8192};
  int pf_steps = 2000;
  int priority = 0;  // > 0: SCHED_FIFO inside each firmware tick (the plant stays SCHED_OTHER)
  std::string json_out;
  std::string png_out;  // potential-field cost against sources
  bool quiet = false;
};
void run_bench_tick(const TickOptions& options);

struct BusOptions {
  std::string schedule;  // default: schedules/default.txt of the config directory (hal/platform/data_dir.hpp)
  std::vector<std::string> scenarios{"pick-box", "hand-sphere"};
  std::string config;
  double duration_s = 0.0;  // 0: each scenario's (the run stops 0.3 s after the grasp outcome)
  double budget_percent = 60.0;
  std::string json_out;
  bool quiet = false;
};
void run_bench_bus(const BusOptions& options);

struct PlantOptions {
  std::vector<std::string> scenarios{"pick-box", "hand-sphere"};
  std::string config;
  double duration_s = 10.0;  // virtual seconds per scenario
  std::string json_out;
  bool quiet = false;
};
void run_bench_plant(const PlantOptions& options);

// Writes `text` to `path`, or to stdout for "" or "-". Throws Failure when it cannot.
void write_output(const std::string& path, const std::string& text);

}  // namespace gk::tools::bench
