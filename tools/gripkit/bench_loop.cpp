// gripkit bench loop: wake-up latency of the firmware's periodic loop against cyclictest, same period,
// priority and duration, in short interleaved segments (ours, cyclictest, cyclictest, ours, ...: ABBA, so
// that slow drifts of the machine's load hit both alike), with an A/A control (cyclictest against a second
// cyclictest series) and optionally the bare thread, and bootstrap intervals over the segments.
// See docs/benchmarks.md.
#include <sched.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hal/platform/clock.hpp"
#include "hal/platform/periodic_thread.hpp"
#include "hal/platform/realtime.hpp"
#include "support/alloc_counter/alloc_counter.hpp"
#include "tools/gripkit/bench_commands.hpp"
#include "tools/gripkit/bench_cyclictest.hpp"
#include "tools/gripkit/bench_machine.hpp"
#include "tools/gripkit/bench_plot.hpp"
#include "tools/gripkit/bench_replay.hpp"
#include "tools/gripkit/bench_rt.hpp"
#include "tools/gripkit/bench_stats.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools::bench {

namespace {

using json = nlohmann::json;

json cost_json(const fw::CostStats& c) {
  auto us = [](DurationNs ns) { return std::round(static_cast<double>(ns) * 1e-1) / 100.0; };
  return {{"runs", c.count()},
          {"p50_us", us(c.percentile_ns(0.5))},
          {"p99_us", us(c.percentile_ns(0.99))},
          {"max_us", us(c.max_ns())},
          {"mean_us", us(c.mean_ns())}};
}

json latency_json(const UsHistogram& h, int period_us) {
  const Summary s = h.summary();
  return {{"samples", s.count},
          {"min_us", s.min},
          {"p50_us", s.p50},
          {"p99_us", s.p99},
          {"p99_9_us", s.p999},
          {"max_us", s.max},
          {"mean_us", std::round(s.mean * 100.0) / 100.0},
          {"late_wakeups", h.count_at_or_above(static_cast<std::uint64_t>(period_us))},
          {"histogram", h.to_json()}};
}

// One segment of our loop on hal::PeriodicThread: the body takes the wake-up time the thread read right after
// clock_nanosleep returned (PeriodicThread::wake_ns(), as cyclictest reads the clock first), records its
// latency against the deadline in the Tick (the same 1 us truncation as cyclictest), ticks the replayed
// firmware, and stops the thread after `periods` ticks.
struct Segment {
  ReplayFirmware* replay = nullptr;  // nullptr: the baseline, the same thread with no work
  UsHistogram* latency = nullptr;
  UsHistogram* first = nullptr;  // the first kStartPeriods latencies of the segment (start effect)
  std::vector<double>* work_us = nullptr;
  hal::PeriodicThread* thread = nullptr;
  std::uint64_t periods = 0;
  std::uint64_t done = 0;
  std::optional<gk::AllocGuard> guard;  // armed from the first tick to the last
  std::uint64_t allocations = 0;
  rusage usage_first{}, usage_last{};  // the thread's faults and context switches, first to last tick

  // The CPU the thread woke on (sched_getcpu: rseq/vDSO, no system call): migrations, and where the largest
  // latency of the segment happened.
  int cpu = -1;
  std::uint64_t migrations = 0;
  DurationNs max_latency_ns = -1;
  std::uint64_t max_period = 0;
  int max_cpu = -1;

  static constexpr std::uint64_t kStartPeriods = 20;

  static void body(void* ctx, const Tick& tick) {
    auto* s = static_cast<Segment*>(ctx);
    const TimeNs woke = s->thread->wake_ns();
    const DurationNs lat = woke - tick.now_ns;
    s->latency->add_ns(lat);
    if (s->done < kStartPeriods) s->first->add_ns(lat);
    const int cpu = sched_getcpu();
    if (s->done > 0 && cpu != s->cpu) ++s->migrations;
    s->cpu = cpu;
    if (lat > s->max_latency_ns) {
      s->max_latency_ns = lat;
      s->max_period = s->done;
      s->max_cpu = cpu;
    }
    if (s->done == 0) {
      getrusage(RUSAGE_THREAD, &s->usage_first);
      s->guard.emplace();
    }
    if (s->replay) s->replay->tick();
    s->work_us->push_back(static_cast<double>(hal::monotonic_ns() - woke) * 1e-3);  // reserved: no allocation
    if (++s->done == s->periods) {
      s->allocations = s->guard->allocations();
      s->guard.reset();
      getrusage(RUSAGE_THREAD, &s->usage_last);
      s->thread->request_stop();
    }
  }
};

struct Usage {
  long minor_faults = 0, major_faults = 0, involuntary_switches = 0, voluntary_switches = 0;
  void add(const rusage& a, const rusage& b) {
    minor_faults += b.ru_minflt - a.ru_minflt;
    major_faults += b.ru_majflt - a.ru_majflt;
    involuntary_switches += b.ru_nivcsw - a.ru_nivcsw;
    voluntary_switches += b.ru_nvcsw - a.ru_nvcsw;
  }
  json to_json() const {
    return {{"minor_page_faults", minor_faults},
            {"major_page_faults", major_faults},
            {"involuntary_context_switches", involuntary_switches},
            {"voluntary_context_switches", voluntary_switches}};
  }
};

// One interleaved series: ours (the firmware on hal::PeriodicThread), cyclictest, the baseline (the same
// thread and body without the firmware) or the control (a second, independent cyclictest series: the A/A
// comparison that shows how far the ratio of two identical programs strays from 1 in this run).
enum class Kind { kOurs, kCyclictest, kBaseline, kControl };

struct Series {
  Kind kind;
  std::string name;  // in the segment order text
  UsHistogram pooled;
  UsHistogram first;  // ours/baseline: the first Segment::kStartPeriods periods of every segment
  std::vector<UsHistogram> segments;
  std::vector<double> work_us;
  std::uint64_t deadline_overruns = 0, skipped = 0;  // ours/baseline (hal::PeriodicThread's count)
  Usage usage;
  std::uint64_t migrations = 0;  // ours/baseline: periods woken on another CPU than the one before
  json max_event;                // ours/baseline: where the largest latency happened
  Series(Kind k, std::string n, std::uint32_t hist_max)
      : kind(k), name(std::move(n)), pooled(hist_max), first(hist_max) {}
  bool is_cyclictest() const { return kind == Kind::kCyclictest || kind == Kind::kControl; }
  // The overrun count compared across series (see kOverrunDefinition).
  std::uint64_t overruns(int period_us) const {
    return is_cyclictest() ? pooled.count_at_or_above(static_cast<std::uint64_t>(period_us))
                           : deadline_overruns;
  }
};

constexpr const char* kOverrunDefinition =
    "a period whose next deadline had passed when the loop went back to sleep (it is lost: both skip the "
    "deadlines "
    "that passed instead of running late periods back to back). Ours: hal::PeriodicThread's deadline "
    "overruns "
    "(wake-up latency + work > period). cyclictest goes back to sleep right after reading the clock (its "
    "bookkeeping, "
    "well under 1 us, is not timed), so its count is its late wake-ups (latency >= period, its skip rule)";

constexpr double kTarget = 1.2;

std::string verdict(const RatioSpread& r) {
  if (r.resamples == 0 || r.segments < 4) return "too few segments to tell";
  if (r.pooled_ci_high <= kTarget) return "met beyond noise: the whole 95 % interval is at or below 1.2";
  if (r.pooled_ci_low > kTarget) return "missed beyond noise: the whole 95 % interval is above 1.2";
  return "within noise: 1.2 lies inside the 95 % interval";
}

void say(bool quiet, const char* fmt, auto... args) {
  if (quiet) return;
  std::fprintf(stderr, fmt, args...);
  std::fflush(stderr);
}

}  // namespace

void run_bench_loop(const LoopOptions& o) {
  if (o.period_us < 100 || o.period_us > 100000)
    throw UsageError("bench loop: --period-us must be 100..100000");
  if (o.duration_s < 1 || o.duration_s > 86400) throw UsageError("bench loop: --duration-s must be 1..86400");
  if (o.priority < 0 || o.priority > 99) throw UsageError("bench loop: --priority must be 0..99");
  if (!(o.segment_s >= 0.5 && o.segment_s <= 86400))
    throw UsageError("bench loop: --segment-s must be 0.5..86400");
  if (!(o.record_s >= 0 && o.record_s <= 1e5)) throw UsageError("bench loop: --record-s must be in [0, 1e5]");
  if (!cyclictest_available(o.cyclictest))
    throw UsageError("bench loop: '" + o.cyclictest +
                     "' not found (install rt-tests, or give --cyclictest PATH)");
  const std::uint32_t hist_max =
      o.histogram_max_us ? o.histogram_max_us
                         : std::max<std::uint32_t>(10000, 10u * static_cast<std::uint32_t>(o.period_us));

  json out;
  out["benchmark"] = "loop";
  out["machine"] = machine_description();

  // 1. The workload: a lockstep run of the scenario, recorded at the firmware's ports.
  say(o.quiet, "bench loop: recording %s in lockstep...\n", o.scenario.c_str());
  RecordOptions ro;
  ro.scenario = o.scenario;
  ro.firmware_config = o.config;
  ro.duration_s = o.record_s;
  const Recording rec = record_scenario(ro);
  say(o.quiet, "bench loop: %zu ticks, %llu frames, grasp %s, recorded in %.1f s\n", rec.tick_ns.size(),
      static_cast<unsigned long long>(rec.frames()), rec.outcome.c_str(), rec.wall_s);
  ReplayFirmware replay(rec);
  replay.configure();

  // 2. Memory locked for the whole process (cyclictest -m does the same for itself).
  hal::RealtimeReport mem;
  hal::lock_process_memory(mem);

  const DurationNs period_ns = static_cast<DurationNs>(o.period_us) * 1000;
  const auto total_periods = static_cast<std::uint64_t>(std::llround(o.duration_s * 1e6 / o.period_us));
  const auto seg_periods =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(o.segment_s * 1e6 / o.period_us)));
  const std::uint64_t segments = (total_periods + seg_periods - 1) / seg_periods;

  // The interleaved series; their index is what segment_order() permutes.
  std::vector<Series> series;
  series.emplace_back(Kind::kOurs, "ours", hist_max);
  series.emplace_back(Kind::kCyclictest, "cyclictest", hist_max);
  if (o.baseline) series.emplace_back(Kind::kBaseline, "baseline", hist_max);
  if (o.control) series.emplace_back(Kind::kControl, "control", hist_max);
  auto find = [&](Kind k) -> Series* {
    for (Series& x : series)
      if (x.kind == k) return &x;
    return nullptr;
  };
  Series& ours = *find(Kind::kOurs);
  Series& theirs = *find(Kind::kCyclictest);
  Series* idle = find(Kind::kBaseline);
  Series* control = find(Kind::kControl);
  ours.work_us.reserve(total_periods);
  if (idle) idle->work_us.reserve(total_periods);

  std::uint64_t allocations = 0;
  bool dma_all = true;
  hal::RealtimeReport rt;
  json seg_json = json::array();
  json ct_meta;
  std::string ct_stderr;

  // One segment of ours or the baseline into `seg`.
  auto run_ours = [&](Series& x, std::uint64_t n, UsHistogram& seg) {
    DmaLatencyRequest dma;
    dma_all = dma_all && dma.held();
    hal::PeriodicThread thread;
    Segment ctx;
    ctx.replay = x.kind == Kind::kOurs ? &replay : nullptr;
    ctx.latency = &seg;
    ctx.first = &x.first;
    ctx.work_us = &x.work_us;
    ctx.thread = &thread;
    ctx.periods = n;
    hal::PeriodicConfig pc;
    pc.period_ns = period_ns;
    pc.realtime.fifo = o.priority > 0;
    pc.realtime.priority = o.priority > 0 ? o.priority : 1;
    pc.realtime.cpu = o.cpu;
    pc.max_catch_up_periods = o.catch_up;
    if (thread.start(pc, &Segment::body, &ctx) != Status::kOk)
      throw Failure("bench loop: the periodic thread did not start");
    thread.join();
    rt = thread.realtime();
    const hal::PeriodicStats st = thread.snapshot();
    x.usage.add(ctx.usage_first, ctx.usage_last);
    x.migrations += ctx.migrations;
    if (x.max_event.is_null() || ctx.max_latency_ns > x.max_event["latency_ns"].get<DurationNs>())
      x.max_event = {{"segment", x.segments.size() + 1},
                     {"period", ctx.max_period},
                     {"latency_ns", ctx.max_latency_ns},
                     {"cpu", ctx.max_cpu}};
    x.deadline_overruns += st.overruns;
    x.skipped += st.skipped;
    if (x.kind == Kind::kOurs) allocations += ctx.allocations;
  };
  // One cyclictest run of n periods into `seg`.
  auto run_theirs = [&](std::uint64_t n, UsHistogram& seg) {
    CyclictestOptions co;
    co.program = o.cyclictest;
    co.priority = o.priority;
    co.period_us = o.period_us;
    co.loops = n;
    co.histogram_max_us = hist_max;
    co.cpu = o.cpu;
    CyclictestRun r;
    try {
      r = run_cyclictest(co);
    } catch (const std::exception& e) {
      throw Failure(std::string("bench loop: ") + e.what());
    }
    if (ct_meta.is_null()) {
      std::string cmd;
      for (const std::string& a : r.argv)
        cmd += (cmd.empty() ? "" : " ") + (a.rfind("--json=", 0) == 0 ? "--json=FILE" : a);
      ct_meta = {
          {"version", r.result.version}, {"command", cmd}, {"realtime_kernel", r.result.realtime_kernel}};
    }
    if (!r.stderr_text.empty() && ct_stderr.empty())
      ct_stderr = r.stderr_text.substr(0, r.stderr_text.find('\n'));
    seg = r.result.histogram;
  };

  std::string names;
  for (const Series& x : series) names += (names.empty() ? "" : ", ") + x.name;
  say(o.quiet, "bench loop: %llu segments of %llu periods of %d us; series %s in balanced rotating order\n",
      static_cast<unsigned long long>(segments), static_cast<unsigned long long>(seg_periods), o.period_us,
      names.c_str());
  out["load_before"] = load_snapshot();
  for (std::uint64_t i = 0; i < segments; ++i) {
    const std::uint64_t n = std::min(seg_periods, total_periods - i * seg_periods);
    const std::vector<int> order = segment_order(static_cast<int>(series.size()), i);
    const json before = load_snapshot();
    std::string order_text;
    const std::uint64_t ours_overruns_before = ours.deadline_overruns;
    for (int which : order) {
      Series& x = series[static_cast<std::size_t>(which)];
      UsHistogram seg(hist_max);
      if (x.is_cyclictest()) {
        run_theirs(n, seg);
      } else {
        run_ours(x, n, seg);
      }
      x.pooled.merge(seg);
      x.segments.push_back(std::move(seg));
      order_text += (order_text.empty() ? "" : ",") + x.name;
    }
    const UsHistogram& so_seg = ours.segments.back();
    const UsHistogram& st_seg = theirs.segments.back();
    const double p99_o = so_seg.percentile_us(0.99), p99_t = st_seg.percentile_us(0.99);
    json sj = {{"order", order_text},
               {"periods", n},
               {"ours_p99_us", p99_o},
               {"ours_max_us", so_seg.max_us()},
               {"ours_deadline_overruns", ours.deadline_overruns - ours_overruns_before},
               {"cyclictest_p99_us", p99_t},
               {"cyclictest_max_us", st_seg.max_us()},
               {"cyclictest_overruns", st_seg.count_at_or_above(static_cast<std::uint64_t>(o.period_us))},
               {"p99_ratio", std::round(ratio(p99_o, p99_t) * 1000.0) / 1000.0},
               {"load_before", before},
               {"load", load_snapshot()}};
    if (idle) sj["idle_p99_us"] = idle->segments.back().percentile_us(0.99);
    if (control) {
      const double p99_c = control->segments.back().percentile_us(0.99);
      sj["control_p99_us"] = p99_c;
      sj["control_p99_ratio"] = std::round(ratio(p99_t, p99_c) * 1000.0) / 1000.0;
    }
    seg_json.push_back(sj);
    say(o.quiet,
        "bench loop: segment %llu/%llu  ours p99 %.0f us max %llu  cyclictest p99 %.0f us max %llu%s\n",
        static_cast<unsigned long long>(i + 1), static_cast<unsigned long long>(segments), p99_o,
        static_cast<unsigned long long>(so_seg.max_us()), p99_t,
        static_cast<unsigned long long>(st_seg.max_us()),
        control ? ("  control p99 " +
                   std::to_string(static_cast<long>(control->segments.back().percentile_us(0.99))) + " us")
                      .c_str()
                : "");
  }
  out["load_after"] = load_snapshot();

  const Summary so = ours.pooled.summary(), st = theirs.pooled.summary();
  const std::uint64_t ct_overruns = theirs.overruns(o.period_us);
  out["config"] = {
      {"period_us", o.period_us},
      {"duration_s", o.duration_s},
      {"priority", o.priority},
      {"cpu", o.cpu},
      {"segment_periods", seg_periods},
      {"segments", segments},
      {"series", names},
      {"histogram_max_us", hist_max},
      {"catch_up_periods", o.catch_up},
      {"bootstrap_resamples", o.resamples},
      {"start_periods", Segment::kStartPeriods},
      {"method",
       "sequential interleaved segments; in each segment every series runs once, in an order rotated by "
       "one per segment and reversed every other round (two series: ABBA); ours is hal::PeriodicThread "
       "(the gripkit-fw thread), cyclictest its own; both use clock_nanosleep(CLOCK_MONOTONIC, "
       "TIMER_ABSTIME), one thread, the same SCHED_FIFO priority, mlockall and /dev/cpu_dma_latency=0; "
       "latency = CLOCK_MONOTONIC read right after the sleep returns minus the deadline, truncated to "
       "whole us; percentiles nearest-rank on the same 1 us histogram; intervals: bootstrap over whole "
       "segments (paired), 95 %"},
      {"overrun_definition", kOverrunDefinition}};
  out["workload"] = {
      {"scenario", rec.scenario},
      {"firmware_config", rec.firmware_config},
      {"recorded_ticks", rec.tick_ns.size()},
      {"recorded_frames", rec.frames()},
      {"recorded_grasp_outcome", rec.outcome},
      {"recorded_grasp_outcome_time_s", rec.outcome_time_s},
      {"record_wall_s", rec.wall_s},
      {"replayed_ticks", replay.ticks()},
      {"stream_wraps", replay.wraps()},
      {"replay_tx_mismatches", replay.tx_mismatches()},
      {"what",
       "the real Firmware (every module of the configuration) ticked once per period against the "
       "frames its ports received in a lockstep run of the scenario, at the recorded tick times"}};
  json modules = json::array();
  for (std::size_t i = 0; i < replay.module_count(); ++i) {
    json m = cost_json(replay.module_cost(i));
    m["name"] = replay.module_name(i);
    modules.push_back(m);
  }
  // The first periods of each fresh thread against all of them.
  auto start_json = [&](const Series& x) {
    return json{
        {"first_periods_per_segment", Segment::kStartPeriods}, {"first_p50_us", x.first.percentile_us(0.5)},
        {"first_p99_us", x.first.percentile_us(0.99)},         {"first_max_us", x.first.max_us()},
        {"all_p50_us", x.pooled.percentile_us(0.5)},           {"all_p99_us", x.pooled.percentile_us(0.99)}};
  };
  std::vector<double> work = ours.work_us;
  const Summary sw = summarize(work);
  out["ours"] = latency_json(ours.pooled, o.period_us);
  out["ours"]["deadline_overruns"] = ours.deadline_overruns;
  out["ours"]["missed_periods"] = ours.skipped;
  out["ours"]["work_per_period_us"] = to_json(sw);
  out["ours"]["firmware_tick_us"] = cost_json(replay.tick_cost());
  out["ours"]["modules"] = modules;
  out["ours"]["heap_allocations_in_loop"] = allocations;
  out["ours"]["thread_usage"] = ours.usage.to_json();
  out["ours"]["start_effect"] = start_json(ours);
  out["ours"]["cpu_migrations"] = ours.migrations;
  out["ours"]["max_event"] = ours.max_event;
  out["ours"]["sched_fifo_granted"] = rt.fifo;
  out["ours"]["sched_fifo_priority"] = rt.priority;
  out["ours"]["mlockall_granted"] = mem.memory_locked;
  out["ours"]["realtime_warnings"] =
      std::string(mem.warning.data()) + (mem.warning[0] && rt.warning[0] ? "; " : "") + rt.warning.data();
  out["ours"]["dma_latency_held"] = dma_all;
  out["ours"]["pinned_cpu"] = rt.pinned ? o.cpu : -1;
  out["ours"]["periodic_thread"] = "hal::PeriodicThread (hal/platform/periodic_thread.hpp), as gripkit-fw";
  if (idle) {
    std::vector<double> iw = idle->work_us;
    out["baseline"] = latency_json(idle->pooled, o.period_us);
    out["baseline"]["deadline_overruns"] = idle->deadline_overruns;
    out["baseline"]["thread_usage"] = idle->usage.to_json();
    out["baseline"]["work_per_period_us"] = to_json(summarize(iw));
    out["baseline"]["start_effect"] = start_json(*idle);
    out["baseline"]["cpu_migrations"] = idle->migrations;
    out["baseline"]["max_event"] = idle->max_event;
    out["baseline"]["what"] =
        "the same hal::PeriodicThread and body with no firmware tick: separates the thread from its work";
  }
  out["cyclictest"] = latency_json(theirs.pooled, o.period_us);
  out["cyclictest"].update(ct_meta);
  out["cyclictest"]["first_stderr_line"] = ct_stderr;
  // cyclictest warns on stderr when it cannot set its policy or lock its memory.
  const bool ct_warned = ct_stderr.find("WARN") != std::string::npos ||
                         ct_stderr.find("sched") != std::string::npos ||
                         ct_stderr.find("ermission") != std::string::npos ||
                         ct_stderr.find("not permitted") != std::string::npos;
  out["cyclictest"]["sched_fifo_granted"] = o.priority > 0 && !ct_warned;
  out["cyclictest"]["mlockall_granted"] = !ct_warned;

  const RatioSpread main_spread = ratio_spread(ours.segments, theirs.segments, 0.99, o.resamples, 1);
  const double p99_ratio = main_spread.pooled;
  out["comparison"] = {
      {"p99_ratio", std::round(p99_ratio * 1000.0) / 1000.0},
      {"p99_ratio_segment_median", std::round(main_spread.segment_median * 1000.0) / 1000.0},
      {"p99_ratio_spread", to_json(main_spread)},
      {"p99_9_ratio", std::round(ratio(so.p999, st.p999) * 1000.0) / 1000.0},
      {"max_ratio", std::round(ratio(so.max, st.max) * 1000.0) / 1000.0},
      {"ours_overruns", ours.overruns(o.period_us)},
      {"ours_late_wakeups", ours.pooled.count_at_or_above(static_cast<std::uint64_t>(o.period_us))},
      {"cyclictest_overruns", ct_overruns},
      {"target", "ours p99 <= 1.2 x cyclictest p99, no more overruns"},
      {"target_met", p99_ratio <= kTarget && ours.overruns(o.period_us) <= ct_overruns},
      {"p99_verdict", verdict(main_spread)}};
  if (idle) {
    const RatioSpread is = ratio_spread(idle->segments, theirs.segments, 0.99, o.resamples, 2);
    const RatioSpread oi = ratio_spread(ours.segments, idle->segments, 0.99, o.resamples, 3);
    out["comparison"]["idle_p99_ratio"] = std::round(is.pooled * 1000.0) / 1000.0;
    out["comparison"]["idle_p99_ratio_spread"] = to_json(is);
    out["comparison"]["idle_p50_ratio"] =
        std::round(ratio(idle->pooled.percentile_us(0.5), st.p50) * 1000.0) / 1000.0;
    out["comparison"]["ours_vs_idle_p99_ratio_spread"] = to_json(oi);
  }
  out["comparison"]["p50_ratio"] = std::round(ratio(so.p50, st.p50) * 1000.0) / 1000.0;
  if (control) {
    const RatioSpread cs = ratio_spread(theirs.segments, control->segments, 0.99, o.resamples, 4);
    out["control"] = latency_json(control->pooled, o.period_us);
    out["control"]["what"] =
        "A/A control: a second, independent cyclictest series in the same rotation; cyclictest against it "
        "shows how "
        "far the p99 ratio of two identical programs strays from 1 on this machine in this run (the noise "
        "floor)";
    out["control"]["overruns"] = control->overruns(o.period_us);
    out["control"]["p99_ratio"] = std::round(cs.pooled * 1000.0) / 1000.0;
    out["control"]["p99_ratio_segment_median"] = std::round(cs.segment_median * 1000.0) / 1000.0;
    out["control"]["p99_ratio_spread"] = to_json(cs);
    out["control"]["p50_ratio"] =
        std::round(ratio(st.p50, control->pooled.percentile_us(0.5)) * 1000.0) / 1000.0;
  }
  out["segments"] = seg_json;

  if (!o.png_out.empty()) {
    char aa[48] = "";
    if (control) std::snprintf(aa, sizeof aa, " (A/A %.2f)", out["control"]["p99_ratio"].get<double>());
    char title[256];
    std::snprintf(title, sizeof title, "bench loop %d us, FIFO %d%s, %d s/series, %s: p99 ratio %.2f%s",
                  o.period_us, o.priority, rt.fifo ? "" : " (not granted)", o.duration_s,
                  rec.scenario.c_str(), p99_ratio, aa);
    try {
      std::vector<HistogramSeries> hs = {{"gripkit firmware loop", &ours.pooled, {200, 80, 20}},
                                         {"cyclictest", &theirs.pooled, {30, 120, 240}}};
      if (idle) hs.push_back({"same thread, no firmware (baseline)", &idle->pooled, {120, 170, 60}});
      if (control) hs.push_back({"cyclictest again (A/A control)", &control->pooled, {160, 60, 200}});
      write_latency_png(o.png_out, title, hs, o.period_us);
    } catch (const std::exception& e) {
      throw Failure(std::string("bench loop: ") + e.what());
    }
  }
  write_output(o.json_out, out.dump(2) + "\n");
  say(o.quiet,
      "bench loop: ours p50 %.0f p99 %.0f p99.9 %.0f max %.0f us, overruns %llu | cyclictest p50 %.0f p99 "
      "%.0f p99.9 %.0f "
      "max %.0f us, overruns %llu | p99 ratio %.2f [95%% %.2f..%.2f], segment median %.2f IQR %.2f..%.2f%s | "
      "firmware "
      "tick p99 %.1f us | %llu allocations | replay mismatches %llu\n",
      so.p50, so.p99, so.p999, so.max, static_cast<unsigned long long>(ours.overruns(o.period_us)), st.p50,
      st.p99, st.p999, st.max, static_cast<unsigned long long>(ct_overruns), p99_ratio,
      main_spread.pooled_ci_low, main_spread.pooled_ci_high, main_spread.segment_median,
      main_spread.segment_p25, main_spread.segment_p75,
      control ? (" | A/A control p99 ratio " + out["control"]["p99_ratio"].dump()).c_str() : "",
      static_cast<double>(replay.tick_cost().percentile_ns(0.99)) * 1e-3,
      static_cast<unsigned long long>(allocations), static_cast<unsigned long long>(replay.tx_mismatches()));
}

}  // namespace gk::tools::bench
