// Executive: rate groups by divider and phase, per-module Tick contents, cost measurement only with
// an injected TimeSource, overrun counting, schedule lateness.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "firmware/runtime/cost_stats.hpp"
#include "firmware/runtime/executive.hpp"
#include "firmware/runtime/topic.hpp"

namespace gk::fw {
namespace {

struct Recorder final : Module {
  explicit Recorder(const char* n, std::vector<std::pair<const char*, std::uint64_t>>* log = nullptr)
      : name_(n), log_(log) {}
  const char* name() const override { return name_; }
  void run(const Tick& t) override {
    ticks.push_back(t);
    if (log_) log_->push_back({name_, static_cast<std::uint64_t>(t.now_ns)});
  }
  const char* name_;
  std::vector<std::pair<const char*, std::uint64_t>>* log_;
  std::vector<Tick> ticks;
};

// A fake cost clock: each read advances by `step` ns (so a module run costs `step`).
struct SteppingClock final : TimeSource {
  TimeNs now_ns() override { return t += step; }
  TimeNs t = 0;
  TimeNs step = 100;
};

TEST(Executive, RateGroupsRunAtTheirDividerAndPhase) {
  Executive exec;
  ASSERT_EQ(exec.configure(ms(1)), Status::kOk);
  Recorder fast("fast"), arm("arm"), hand("hand"), status("status");
  ASSERT_EQ(exec.add(fast, 1), Status::kOk);
  ASSERT_EQ(exec.add(arm, 4, 0), Status::kOk);
  ASSERT_EQ(exec.add(hand, 3, 1), Status::kOk);
  ASSERT_EQ(exec.add(status, 33, 5), Status::kOk);
  for (int k = 0; k < 1000; ++k) exec.tick(ms(k));
  EXPECT_EQ(fast.ticks.size(), 1000u);
  EXPECT_EQ(arm.ticks.size(), 250u);
  EXPECT_EQ(hand.ticks.size(), 333u);   // ticks 1, 4, ..., 997
  EXPECT_EQ(status.ticks.size(), 31u);  // ticks 5, 38, ..., 995
  EXPECT_EQ(arm.ticks[1].now_ns, ms(4));
  EXPECT_EQ(arm.ticks[1].period_ns, ms(4));
  EXPECT_EQ(arm.ticks[1].index, 1u);
  EXPECT_EQ(hand.ticks[0].now_ns, ms(1));
  EXPECT_EQ(hand.ticks[0].period_ns, ms(3));
  EXPECT_EQ(status.ticks[0].now_ns, ms(5));
  EXPECT_EQ(exec.ticks(), 1000u);
  EXPECT_EQ(exec.entry(1).runs, 250u);
}

TEST(Executive, RegistrationOrderIsRunOrder) {
  std::vector<std::pair<const char*, std::uint64_t>> log;
  Executive exec;
  exec.configure(ms(1));
  Recorder a("a", &log), b("b", &log);
  exec.add(b, 1);
  exec.add(a, 2);
  exec.tick(0);
  exec.tick(ms(1));
  ASSERT_EQ(log.size(), 3u);
  EXPECT_STREQ(log[0].first, "b");
  EXPECT_STREQ(log[1].first, "a");
  EXPECT_STREQ(log[2].first, "b");
}

TEST(Executive, RejectsBadSchedules) {
  Executive exec;
  EXPECT_EQ(exec.configure(0), Status::kInvalid);
  ASSERT_EQ(exec.configure(ms(1)), Status::kOk);
  Recorder m("m");
  EXPECT_EQ(exec.add(m, 0), Status::kInvalid);
  EXPECT_EQ(exec.add(m, 4, 4), Status::kInvalid);
  for (std::size_t i = 0; i < Executive::kMaxModules; ++i) ASSERT_EQ(exec.add(m, 1), Status::kOk);
  EXPECT_EQ(exec.add(m, 1), Status::kFull);
}

TEST(Executive, MeasuresCostOnlyWithATimeSource) {
  Executive exec;
  exec.configure(ms(1));
  Recorder m("m");
  exec.add(m, 1);
  exec.tick(0);
  EXPECT_EQ(exec.entry(0).cost.count(), 0u);
  EXPECT_EQ(exec.tick_cost().count(), 0u);

  SteppingClock clock;
  exec.set_time_source(&clock);
  exec.tick(ms(1));
  EXPECT_EQ(exec.entry(0).cost.count(), 1u);
  EXPECT_EQ(exec.entry(0).cost.last_ns(), 100);
  EXPECT_EQ(exec.tick_cost().last_ns(), 300);  // tick start, module start, module end, tick end
  EXPECT_EQ(exec.overruns(), 0u);
  clock.step = ms(1);
  exec.tick(ms(2));
  EXPECT_EQ(exec.overruns(), 1u);
}

TEST(Executive, TracksLatenessAndTimeAnomalies) {
  Executive exec;
  exec.configure(ms(1));
  exec.tick(ms(10));
  exec.tick(ms(11));
  exec.tick(ms(12) + us(300));  // 300 us late
  exec.tick(ms(12) + us(300));  // time did not advance
  EXPECT_EQ(exec.max_lateness_ns(), us(300));
  EXPECT_EQ(exec.time_anomalies(), 1u);
}

TEST(Executive, NextRun) {
  EXPECT_EQ(Executive::next_run(0, 4, 0), 0u);
  EXPECT_EQ(Executive::next_run(1, 4, 0), 4u);
  EXPECT_EQ(Executive::next_run(5, 3, 1), 7u);
  EXPECT_EQ(Executive::next_run(7, 3, 1), 7u);
}

TEST(CostStats, PercentilesWithinBucketResolution) {
  CostStats s;
  for (int i = 1; i <= 1000; ++i) s.record(us(i));  // 1 .. 1000 us
  EXPECT_EQ(s.count(), 1000u);
  EXPECT_EQ(s.max_ns(), us(1000));
  const double p50 = static_cast<double>(s.percentile_ns(0.5));
  const double p99 = static_cast<double>(s.percentile_ns(0.99));
  EXPECT_GE(p50, 500e3);
  EXPECT_LE(p50, 500e3 * 1.125 + 1);
  EXPECT_GE(p99, 990e3);
  EXPECT_LE(p99, 1000e3);  // capped at max
  EXPECT_EQ(s.percentile_ns(1.0), us(1000));
  EXPECT_NEAR(static_cast<double>(s.mean_ns()), 500.5e3, 1.0);
  for (DurationNs v :
       {DurationNs{0}, DurationNs{63}, DurationNs{64}, DurationNs{1000}, us(77), ms(3), seconds(5)}) {
    const int b = CostStats::bucket_of(v);
    EXPECT_GE(CostStats::bucket_upper_ns(b), v) << v;
    if (b > 0 && b < CostStats::kBuckets - 1) {
      EXPECT_LT(CostStats::bucket_upper_ns(b - 1), v + 1) << v;
    }
  }
}

TEST(Topic, LatestValueWithGenerationAndCopyOut) {
  Topic<int> t;
  Subscription<int> sub(t);
  int v = -1;
  EXPECT_FALSE(sub.updated());
  EXPECT_FALSE(sub.update(v));
  EXPECT_FALSE(sub.copy(v));
  EXPECT_GT(t.age_ns(0), seconds(1000));
  t.publish(5, ms(2));
  EXPECT_TRUE(sub.updated());
  EXPECT_TRUE(sub.update(v));
  EXPECT_EQ(v, 5);
  EXPECT_FALSE(sub.updated());
  EXPECT_FALSE(sub.update(v));
  t.publish(6, ms(3));
  t.publish(7, ms(4));  // latest value wins, no queue
  EXPECT_TRUE(sub.update(v));
  EXPECT_EQ(v, 7);
  EXPECT_EQ(t.generation(), 3u);
  EXPECT_EQ(t.age_ns(ms(10)), ms(6));
  Subscription<int> late(t);
  EXPECT_TRUE(late.updated());  // a new subscriber sees the current value once
}

}  // namespace
}  // namespace gk::fw
