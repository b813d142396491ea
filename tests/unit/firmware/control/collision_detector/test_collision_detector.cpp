#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "firmware/control/collision_detector.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class CollisionDetectorTest : public testing::GuardedTest {};

constexpr DurationNs kPeriod = ms(1);  // 1 kHz F/T

struct Rig {
  CollisionDetector det;
  CollisionInput in;
  CollisionOutput out;
  Tick tick{0, kPeriod, 0};
  Vec3 bias = Vec3(3.0, -2.0, 11.0);  // gravity of the tool plus sensor offset
  Vec3 tbias = Vec3(0.2, 0.1, -0.05);
  std::uint64_t noise = 12345;

  explicit Rig(const CollisionDetectorConfig& c = CollisionDetectorConfig{}) : det(c) {}
  double jitter(double amp) {
    noise = noise * 6364136223846793005ull + 1442695040888963407ull;
    return amp * (static_cast<double>(noise >> 11) / 9007199254740992.0 * 2.0 - 1.0);
  }
  void step(const Vec3& extra_force = Vec3::Zero(), double noise_amp = 0.3) {
    in.force_n = bias + extra_force + Vec3(jitter(noise_amp), jitter(noise_amp), jitter(noise_amp));
    in.torque_n_m = tbias;
    in.valid = true;
    out = det.step(tick, in);
    tick.now_ns += kPeriod;
    ++tick.index;
  }
  void tare() {
    in.tare_request_id++;
    for (int k = 0; k < det.config().tare_samples + 1; ++k) step();
  }
};

TEST_F(CollisionDetectorTest, TareRemovesTheBias) {
  Rig r;
  EXPECT_FALSE(r.out.tared);
  r.in.tare_request_id = 7;
  r.step();
  EXPECT_TRUE(r.out.taring);
  for (int k = 0; k < 60; ++k) r.step();
  EXPECT_TRUE(r.out.tared);
  EXPECT_EQ(r.out.tare_id, 7u);
  EXPECT_LT(r.out.force_magnitude_n, 1.0);
  EXPECT_LT((r.det.state().force_bias - r.bias).norm(), 0.2);
}

// A 20 N step (threshold 8 N) at 1 kHz is detected 1 ms after it appears with the default debounce of 2,
// and within 2 ms in any case.
TEST_F(CollisionDetectorTest, ForceStepIsDetectedWithinTwoMilliseconds) {
  Rig r;
  r.in.armed = true;
  r.tare();
  for (int k = 0; k < 100; ++k) r.step();
  ASSERT_FALSE(r.out.collision);
  const TimeNs step_at = r.tick.now_ns;
  std::uint64_t allocations = 0;
  int samples = 0;
  {
    test::AllocGuard guard;
    while (!r.out.collision && samples < 100) {
      r.step(Vec3(0.0, 20.0, 0.0));
      ++samples;
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_TRUE(r.out.collision);
  EXPECT_EQ(samples, 2);
  const DurationNs latency = r.out.detected_at_ns - step_at;
  EXPECT_EQ(latency, ms(1));
  EXPECT_LE(latency, ms(2));
  EXPECT_GT(r.out.detected_force_n, 15.0);
}

TEST_F(CollisionDetectorTest, SingleSampleSpikeIsDebouncedAway) {
  Rig r;
  r.in.armed = true;
  r.tare();
  for (int k = 0; k < 1000; ++k) r.step(k % 50 == 0 ? Vec3(0.0, 0.0, 30.0) : Vec3::Zero());
  EXPECT_FALSE(r.out.collision);
  EXPECT_EQ(r.det.counters().detections.value(), 0u);
}

TEST_F(CollisionDetectorTest, LongerDebounceGivesProportionalLatency) {
  CollisionDetectorConfig c;
  c.debounce_samples = 5;
  Rig r(c);
  r.in.armed = true;
  r.tare();
  const TimeNs step_at = r.tick.now_ns;
  for (int k = 0; k < 10 && !r.out.collision; ++k) r.step(Vec3(15.0, 0.0, 0.0));
  ASSERT_TRUE(r.out.collision);
  EXPECT_EQ(r.out.detected_at_ns - step_at, ms(4));
}

TEST_F(CollisionDetectorTest, TorqueAloneTriggers) {
  Rig r;
  r.in.armed = true;
  r.tare();
  r.tbias += Vec3(0.0, 2.0, 0.0);  // torque step, no force change
  r.step();
  r.step();
  EXPECT_TRUE(r.out.collision);
}

TEST_F(CollisionDetectorTest, DisarmedOrUntaredNeverDetectsAndLatchClears) {
  Rig r;
  r.in.armed = true;
  for (int k = 0; k < 10; ++k) r.step(Vec3(0.0, 0.0, 50.0));
  EXPECT_FALSE(r.out.collision);  // no bias yet
  r.in.armed = false;
  r.tare();
  for (int k = 0; k < 10; ++k) r.step(Vec3(0.0, 0.0, 50.0));
  EXPECT_FALSE(r.out.collision);  // disarmed
  r.in.armed = true;
  for (int k = 0; k < 3; ++k) r.step(Vec3(0.0, 0.0, 50.0));
  EXPECT_TRUE(r.out.collision);
  for (int k = 0; k < 10; ++k) r.step();
  EXPECT_TRUE(r.out.collision);  // latched after the force is gone
  r.in.clear = true;
  r.step();
  r.in.clear = false;
  EXPECT_FALSE(r.out.collision);
}

TEST_F(CollisionDetectorTest, InvalidSamplesBreakTheRunAndEventuallyFlagTheSensor) {
  Rig r;
  r.in.armed = true;
  r.tare();
  r.step(Vec3(0.0, 0.0, 50.0));
  CollisionInput bad = r.in;
  bad.force_n.x() = std::numeric_limits<double>::quiet_NaN();
  r.out = r.det.step(r.tick, bad);
  r.step(Vec3(0.0, 0.0, 50.0));
  EXPECT_FALSE(r.out.collision);  // the NaN sample broke the run of 2
  r.step(Vec3(0.0, 0.0, 50.0));
  EXPECT_TRUE(r.out.collision);
  bad.valid = false;
  for (int k = 0; k < 25; ++k) r.out = r.det.step(r.tick, bad);
  EXPECT_TRUE(r.out.sensor_fault);
  EXPECT_GE(r.det.counters().invalid_samples.value(), 26u);
}

TEST_F(CollisionDetectorTest, RejectsBadConfig) {
  CollisionDetector d;
  CollisionDetectorConfig c;
  c.debounce_samples = 0;
  EXPECT_EQ(d.configure(c), Status::kInvalid);
  c = CollisionDetectorConfig{};
  c.force_threshold_n = -1.0;
  EXPECT_EQ(d.configure(c), Status::kInvalid);
  EXPECT_EQ(d.config().debounce_samples, 2);
}

TEST_F(CollisionDetectorTest, TenThousandQuietSamplesDoNotAllocateOrFalseTrigger) {
  Rig r;
  r.in.armed = true;
  r.tare();
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int k = 0; k < 10000; ++k) r.step(Vec3::Zero(), 1.0);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_FALSE(r.out.collision);
}

}  // namespace
}  // namespace gk::fw
