// hal/platform: LatencyHistogram percentiles and bucket edges; PeriodicThread runs its body at exact
// deadline spacing on CLOCK_MONOTONIC, counts ticks, records wake-up latency and cost, stops on request,
// and reports (rather than fails) when SCHED_FIFO or mlockall are not permitted.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/platform/clock.hpp"
#include "hal/platform/latency_histogram.hpp"
#include "hal/platform/periodic_thread.hpp"
#include "hal/platform/realtime.hpp"

namespace gk::hal {
namespace {

TEST(LatencyHistogram, PercentilesWithinABucket) {
  LatencyHistogram h;
  EXPECT_EQ(h.percentile_ns(0.5), 0);
  for (int i = 1; i <= 1000; ++i) h.record(us(i));  // 1 .. 1000 us
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.min_ns(), us(1));
  EXPECT_EQ(h.max_ns(), us(1000));
  EXPECT_NEAR(static_cast<double>(h.mean_ns()), 500.5e3, 1.0);
  const double p50 = static_cast<double>(h.percentile_ns(0.5));
  const double p99 = static_cast<double>(h.percentile_ns(0.99));
  EXPECT_GE(p50, 500e3);
  EXPECT_LE(p50, 500e3 * 1.13);
  EXPECT_GE(p99, 990e3);
  EXPECT_LE(p99, 1000e3);  // capped at the maximum
  EXPECT_EQ(h.percentile_ns(1.0), us(1000));
  h.record(-5);  // clamped
  EXPECT_EQ(h.min_ns(), 0);
  for (DurationNs d : {DurationNs{0}, DurationNs{63}, DurationNs{64}, DurationNs{1000}, ms(3), seconds(2)}) {
    const int b = LatencyHistogram::bucket_of(d);
    EXPECT_LT(d, LatencyHistogram::upper_ns(b)) << d;  // buckets are [lower, upper)
    if (b > 0 && b < LatencyHistogram::kBuckets - 1) {
      EXPECT_GE(d, LatencyHistogram::upper_ns(b - 1)) << d;
    }
  }
}

struct Recorder {
  std::vector<Tick> ticks;
  std::atomic<int> n{0};
};

TEST(PeriodicThread, RunsTheBodyAtExactDeadlines) {
  Recorder rec;
  rec.ticks.reserve(1000);
  PeriodicThread t;
  PeriodicConfig c;
  c.period_ns = ms(1);
  c.realtime.fifo = false;  // plain scheduling: the test must not depend on privileges
  const TimeNs before = monotonic_ns();
  ASSERT_EQ(t.start(
                c,
                [](void* ctx, const Tick& tick) {
                  auto* r = static_cast<Recorder*>(ctx);
                  if (r->ticks.size() < r->ticks.capacity()) r->ticks.push_back(tick);
                  r->n.fetch_add(1);
                },
                &rec),
            Status::kOk);
  EXPECT_EQ(t.start(
                c, [](void*, const Tick&) {}, nullptr),
            Status::kFull);
  while (rec.n.load() < 200) {
    timespec ts{0, 1'000'000};
    nanosleep(&ts, nullptr);
  }
  t.request_stop();
  t.join();
  EXPECT_FALSE(t.running());
  ASSERT_GE(rec.ticks.size(), 200u);
  EXPECT_GT(rec.ticks[0].now_ns, before);
  for (std::size_t i = 1; i < rec.ticks.size(); ++i) {
    EXPECT_EQ(rec.ticks[i].period_ns, ms(1));
    EXPECT_EQ(rec.ticks[i].index, rec.ticks[i - 1].index + 1);
    // Exactly one period apart, unless deadlines were skipped after falling far behind (a loaded machine).
    const DurationNs gap = rec.ticks[i].now_ns - rec.ticks[i - 1].now_ns;
    EXPECT_EQ(gap % ms(1), 0);
    EXPECT_GE(gap, ms(1));
  }
  const PeriodicStats s = t.snapshot();
  EXPECT_EQ(s.ticks, static_cast<std::uint64_t>(rec.n.load()));
  EXPECT_EQ(s.wake_latency.count(), s.ticks);
  EXPECT_EQ(s.cost.count(), s.ticks);
  EXPECT_GE(s.wake_latency.min_ns(), 0);
  EXPECT_EQ(s.first_deadline_ns, rec.ticks[0].now_ns);
  EXPECT_TRUE(t.realtime().ok());  // nothing asked, nothing refused
}

// wake_ns() is the wake-up time the thread measured its latency at: the body sees it after the deadline and
// before its own clock read, and (wake_ns - deadline) over all ticks has the histogram's exact min and max.
TEST(PeriodicThread, WakeTimeIsTheOneTheLatencyIsMeasuredAt) {
  struct Ctx {
    PeriodicThread* thread = nullptr;
    DurationNs min_latency = INT64_MAX, max_latency = -1;
    int bad_order = 0;
    std::atomic<int> n{0};
  } ctx;
  PeriodicThread t;
  ctx.thread = &t;
  PeriodicConfig c;
  c.period_ns = ms(1);
  c.realtime.fifo = false;
  ASSERT_EQ(t.start(
                c,
                [](void* p, const Tick& tick) {
                  auto* x = static_cast<Ctx*>(p);
                  const TimeNs woke = x->thread->wake_ns();
                  const TimeNs now = monotonic_ns();
                  if (woke < tick.now_ns || woke > now) ++x->bad_order;
                  x->min_latency = std::min(x->min_latency, woke - tick.now_ns);
                  x->max_latency = std::max(x->max_latency, woke - tick.now_ns);
                  x->n.fetch_add(1);
                },
                &ctx),
            Status::kOk);
  while (ctx.n.load() < 100) {
    timespec ts{0, 1'000'000};
    nanosleep(&ts, nullptr);
  }
  t.request_stop();
  t.join();
  const PeriodicStats s = t.snapshot();
  EXPECT_EQ(ctx.bad_order, 0);
  EXPECT_EQ(s.wake_latency.min_ns(), ctx.min_latency);
  EXPECT_EQ(s.wake_latency.max_ns(), ctx.max_latency);
}

TEST(PeriodicThread, RefusesABadConfiguration) {
  PeriodicThread t;
  PeriodicConfig c;
  c.period_ns = 0;
  EXPECT_EQ(t.start(
                c, [](void*, const Tick&) {}, nullptr),
            Status::kInvalid);
  c.period_ns = ms(1);
  EXPECT_EQ(t.start(c, nullptr, nullptr), Status::kInvalid);
}

TEST(Realtime, ReportsWhatItCouldNotDo) {
  // SCHED_FIFO may or may not be permitted here: either it is granted, or the report says why (never both).
  PeriodicThread t;
  PeriodicConfig c;
  c.realtime.fifo = true;
  c.realtime.priority = 10;
  ASSERT_EQ(t.start(
                c, [](void*, const Tick&) {}, nullptr),
            Status::kOk);
  const RealtimeReport r = t.realtime();
  t.request_stop();
  t.join();
  EXPECT_NE(r.fifo, std::string(r.warning.data()).find("SCHED_FIFO") != std::string::npos);
  if (r.fifo) {
    EXPECT_EQ(r.priority, 10);
  }
}

}  // namespace
}  // namespace gk::hal
