// gripkit bench tick: per-module and total firmware tick cost (the executive's cost hook, fw::CostStats)
// in lockstep runs of the gripper and the hand configuration, heap allocations counted inside every
// firmware tick after configure, and the potential field's step cost against its source count.
#include <pthread.h>
#include <sched.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "firmware/control/potential_field.hpp"
#include "hal/platform/clock.hpp"
#include "hal/platform/realtime.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/session/tick_alloc_counter.hpp"
#include "support/alloc_counter/alloc_counter.hpp"
#include "tools/gripkit/bench_commands.hpp"
#include "tools/gripkit/bench_machine.hpp"
#include "tools/gripkit/bench_plot.hpp"
#include "tools/gripkit/bench_replay.hpp"
#include "tools/gripkit/bench_stats.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools::bench {

namespace {

using json = nlohmann::json;

double us2(DurationNs ns) {
  return std::round(static_cast<double>(ns) * 1e-1) / 100.0;
}

json cost_json(const fw::CostStats& c) {
  return {{"runs", c.count()},
          {"p50_us", us2(c.percentile_ns(0.5))},
          {"p99_us", us2(c.percentile_ns(0.99))},
          {"max_us", us2(c.max_ns())},
          {"mean_us", us2(c.mean_ns())}};
}

class MonotonicClock final : public fw::TimeSource {
 public:
  TimeNs now_ns() override { return hal::monotonic_ns(); }
};

// SCHED_FIFO for the calling thread only while a measured piece of firmware runs, SCHED_OTHER otherwise:
// the firmware tick is then not preempted by other processes, and the lockstep's plant (which
// runs flat out, faster than real time) does not hold a CPU at real-time priority (that would trip the
// kernel's RT throttling and starve everyone else on that CPU).
class FifoWindow {
 public:
  explicit FifoWindow(int priority) : priority_(priority) {}
  void enter() {
    if (priority_ <= 0) return;
    sched_param sp{};
    sp.sched_priority = priority_;
    granted_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0 && granted_;
  }
  void leave() {
    if (priority_ <= 0) return;
    sched_param sp{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  }
  bool granted() const { return priority_ > 0 && granted_; }

 private:
  int priority_;
  bool granted_ = true;
};

// Counts heap allocations inside each firmware tick (armed only around Firmware::tick, as gripkit run),
// with the tick in the FIFO window.
class FifoHooks final : public sim::FirmwareTickHooks {
 public:
  explicit FifoHooks(FifoWindow& fifo) : fifo_(fifo) {}
  void before_firmware_tick(const Tick&) override { fifo_.enter(); }
  void after_firmware_tick(const Tick&) override { fifo_.leave(); }

 private:
  FifoWindow& fifo_;
};

json run_configuration(const std::string& scenario_name, const TickOptions& o, FifoWindow& fifo,
                       std::uint64_t* allocations) {
  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(scenario_name);
  } catch (const sim::ScenarioError& e) {
    throw UsageError(std::string("bench tick: ") + e.what());
  }
  sim::HilOptions opt;
  std::string config;
  opt.params = load_firmware_params(o.config, &config);
  opt.duration_s = static_cast<double>(o.ticks) * scenario.tick_s;
  opt.stop_at_outcome = false;
  FifoHooks fifo_hooks(fifo);
  sim::TickAllocationCounter counter(&fifo_hooks);  // the FIFO window around the guarded tick
  opt.hooks = &counter;
  std::unique_ptr<sim::HilSession> session;
  try {
    session = std::make_unique<sim::HilSession>(scenario, opt);
  } catch (const std::exception& e) {
    throw Failure(std::string("bench tick: ") + scenario_name + ": " + e.what());
  }
  MonotonicClock clock;
  session->firmware().set_time_source(&clock);
  const sim::HilResult r = session->run();
  const fw::Firmware& f = session->firmware();
  const fw::Executive& ex = f.executive();

  json modules = json::array();
  bool all_ran = true;
  for (std::size_t i = 0; i < ex.module_count(); ++i) {
    const fw::Executive::Entry& e = ex.entry(i);
    json m = cost_json(e.cost);
    m["name"] = e.module->name();
    m["rate_hz"] = std::round(1e9 / static_cast<double>(ex.base_period_ns() * e.divider) * 10.0) / 10.0;
    modules.push_back(m);
    all_ran = all_ran && e.runs > 0;
  }
  *allocations = counter.allocations();
  json j;
  j["configuration"] = f.params().hand.enabled ? "hand" : "gripper";
  j["scenario"] = scenario.name;
  j["firmware_config"] = config;
  j["ticks"] = ex.ticks();
  j["grasp_outcome"] = sim::outcome_name(r);
  j["modules"] = modules;
  j["every_module_ran"] = all_ran;
  j["total"] = cost_json(ex.tick_cost());
  j["overruns"] = ex.overruns();
  j["heap_allocations_after_configure"] = counter.allocations();
  j["lockstep_rtf"] = std::round(r.real_time_factor * 100.0) / 100.0;
  return j;
}

// One potential field of `n` sources (3/4 attractors, 1/4 repulsors, random in a 0.4 m box 0.3 m from
// the RCPs: nothing is consumed or inserted), stepped `steps` times with 5 valid RCPs, no contact.
json potential_field_point(fw::PotentialField& pf, int n, int steps, FifoWindow& fifo,
                           std::vector<double>& samples) {
  if (pf.configure(fw::PotentialFieldConfig{}) != Status::kOk)
    throw Failure("bench tick: potential field refused its defaults");
  std::mt19937_64 rng(static_cast<std::uint64_t>(n));
  std::uniform_real_distribution<double> u(0.0, 0.4);
  const int repulsors = n / 4;
  for (int i = 0; i < n; ++i) {
    const fw::Vec3 p(0.3 + u(rng), -0.2 + u(rng), 0.3 + u(rng));
    const auto kind = i < repulsors ? fw::SourceKind::kUserRepulsor : fw::SourceKind::kUserAttractor;
    if (pf.add_source(p, 0.001, kind) != Status::kOk)
      throw Failure("bench tick: potential field full at " + std::to_string(i));
  }
  if (pf.start() != Status::kOk) throw Failure("bench tick: potential field did not start");
  fw::PotentialFieldInputs in;
  for (int k = 0; k < fw::kRcpCount; ++k)
    in.rcp[static_cast<std::size_t>(k)].position_m = fw::Vec3(0.02 * k, 0.0, 0.0);
  samples.clear();
  std::uint64_t allocations = 0;
  fw::PotentialFieldOutputs last;
  {
    fifo.enter();  // the steps of one source count: at most a few hundred ms at FIFO
    gk::AllocGuard guard;
    for (int s = 0; s < steps; ++s) {
      const Tick t{static_cast<TimeNs>(s) * ms(1), ms(1), static_cast<std::uint64_t>(s)};
      const TimeNs a = hal::monotonic_ns();
      last = pf.step(t, in);
      const TimeNs b = hal::monotonic_ns();
      samples.push_back(static_cast<double>(b - a) * 1e-3);  // reserved
    }
    allocations = guard.allocations();
    guard.disarm();
    fifo.leave();
  }
  const Summary s = summarize(samples);
  return {{"sources", n},
          {"attractors", pf.attractor_count()},
          {"repulsors", pf.repulsor_count()},
          {"steps", steps},
          {"p50_us", std::round(s.p50 * 100) / 100},
          {"p99_us", std::round(s.p99 * 100) / 100},
          {"max_us", std::round(s.max * 100) / 100},
          {"mean_us", std::round(s.mean * 100) / 100},
          {"final_mode", fw::to_string(last.mode)},
          {"heap_allocations", allocations}};
}

}  // namespace

void run_bench_tick(const TickOptions& o) {
  if (o.ticks < 100 || o.ticks > 10'000'000) throw UsageError("bench tick: --ticks must be 100..10000000");
  if (o.pf_steps < 10 || o.pf_steps > 1'000'000)
    throw UsageError("bench tick: --pf-steps must be 10..1000000");
  for (int n : o.pf_sources) {
    if (n < 1 || n > static_cast<int>(fw::kPfMaxSources))
      throw UsageError("bench tick: --pf-sources values must be 1.." + std::to_string(fw::kPfMaxSources));
  }
  json out;
  out["benchmark"] = "tick";
  out["machine"] = machine_description();
  out["config"] = {
      {"ticks", o.ticks},
      {"cost_clock", "CLOCK_MONOTONIC through fw::TimeSource (the executive's cost hook)"},
      {"percentiles", "fw::CostStats: upper edge of a log-linear bucket (8 per octave: within 12.5%)"},
      {"allocation_counting", std::string(gk::counting_method()) + ", armed around every Firmware::tick"}};
  out["load_before"] = load_snapshot();
  json configs = json::array();
  json points = json::array();
  std::uint64_t total_alloc = 0;
  LineSeries p50{"p50", {}, {}, {200, 80, 20}}, p99{"p99", {}, {}, {30, 120, 240}},
      mx{"max", {}, {}, {60, 60, 60}};
  FifoWindow fifo(o.priority);
  const std::function<void()> measure = [&] {
    for (const std::string& sc : o.scenarios) {
      if (!o.quiet)
        std::fprintf(stderr, "bench tick: %s, %llu ticks in lockstep...\n", sc.c_str(),
                     static_cast<unsigned long long>(o.ticks));
      std::uint64_t a = 0;
      configs.push_back(run_configuration(sc, o, fifo, &a));
      total_alloc += a;
      const json& c = configs.back();
      if (!o.quiet) {
        std::fprintf(
            stderr, "bench tick: %s (%s): total p50 %.1f p99 %.1f max %.1f us, %llu allocations, grasp %s\n",
            c["configuration"].get<std::string>().c_str(), sc.c_str(), c["total"]["p50_us"].get<double>(),
            c["total"]["p99_us"].get<double>(), c["total"]["max_us"].get<double>(),
            static_cast<unsigned long long>(a), c["grasp_outcome"].get<std::string>().c_str());
      }
    }
    out["configurations"] = configs;
    out["heap_allocations_after_configure"] = total_alloc;

    // Potential field (firmware/control): not in the hand module's tick yet, so measured on its own.
    static fw::PotentialField pf;  // ~190 kB: static storage
    std::vector<double> samples;
    samples.reserve(static_cast<std::size_t>(o.pf_steps));
    for (int n : o.pf_sources) {
      points.push_back(potential_field_point(pf, n, o.pf_steps, fifo, samples));
      const json& p = points.back();
      p50.x.push_back(n);
      p99.x.push_back(n);
      mx.x.push_back(n);
      p50.y.push_back(p["p50_us"].get<double>());
      p99.y.push_back(p["p99_us"].get<double>());
      mx.y.push_back(p["max_us"].get<double>());
      if (!o.quiet) {
        std::fprintf(stderr, "bench tick: potential field %5d sources: p50 %.1f p99 %.1f max %.1f us\n", n,
                     p["p50_us"].get<double>(), p["p99_us"].get<double>(), p["max_us"].get<double>());
      }
    }
    out["potential_field"] = {
        {"rcps", fw::kRcpCount},
        {"in_firmware_tick", false},
        {"note",
         "firmware/control/potential_field.hpp step(), measured alone; the hand module runs it only while "
         "exploring (firmware/runtime/hand_module.hpp), so it is not in the hand tick above"},
        {"points", points}};
  };
  hal::RealtimeReport rt;
  if (o.priority > 0) hal::lock_process_memory(rt);
  measure();
  out["config"]["priority"] = o.priority;
  out["config"]["sched_fifo_granted"] = fifo.granted();
  out["config"]["fifo_scope"] =
      "SCHED_FIFO only inside each Firmware::tick and each potential-field run (plant and host at "
      "SCHED_OTHER)";
  out["config"]["mlockall_granted"] = rt.memory_locked;
  out["config"]["realtime_warnings"] = rt.warning.data();
  out["load_after"] = load_snapshot();
  if (!o.png_out.empty()) {
    try {
      write_line_png(o.png_out, "potential field step() cost, 5 RCPs (gripkit bench tick)", "sources (log2)",
                     "us per step", {p50, p99, mx});
    } catch (const std::exception& e) {
      throw Failure(std::string("bench tick: ") + e.what());
    }
  }
  write_output(o.json_out, out.dump(2) + "\n");
}

}  // namespace gk::tools::bench
