// Streamed joint-velocity input of the trajectory generator (ArmStream).
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/trajectory.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"
#include "tests/unit/firmware/control/trajectory/trajectory_test_support.hpp"

namespace gk::fw {
namespace {

class TrajectoryStreamTest : public testing::GuardedTest {};

using trajectory_test::home;
using trajectory_test::kDt;
using trajectory_test::kPeriod;

// Drives a Trajectory at 1 kHz; `streaming` republishes the stream with the current stamp every tick.
struct StreamHarness {
  Trajectory traj;
  Tick tick{0, kPeriod, 0};
  TrajectoryInput in;
  TrajectoryOutput out;
  TrajectoryOutput prev;
  TrajectoryOutput prev2;
  bool streaming = false;
  JointVec max_speed = JointVec::Zero();
  JointVec max_accel = JointVec::Zero();
  int steps = 0;

  explicit StreamHarness(const TrajectoryConfig& c = TrajectoryConfig{}) : traj(c) {
    in.q_measured = home();
    in.q_measured_valid = true;
    step();
  }
  void stream(const JointVec& qd) {
    streaming = true;
    in.stream.active = true;
    in.stream.qd_rad_s = qd;
  }
  void step() {
    if (streaming) in.stream.stamp_ns = tick.now_ns;
    prev2 = prev;
    prev = out;
    out = traj.step(tick, in);
    ++steps;
    if (steps >= 2) max_speed = max_speed.cwiseMax(((out.q_target - prev.q_target) / kDt).cwiseAbs());
    if (steps >= 3) {
      max_accel = max_accel.cwiseMax(
          ((out.q_target - 2.0 * prev.q_target + prev2.q_target) / (kDt * kDt)).cwiseAbs());
    }
    tick.now_ns += kPeriod;
    ++tick.index;
  }
  void run(int n) {
    for (int k = 0; k < n; ++k) step();
  }
};

JointVec unit(int i, double v) {
  JointVec q = JointVec::Zero();
  q(i) = v;
  return q;
}

TEST_F(TrajectoryStreamTest, FollowsAFreshStreamWithinTheAccelerationLimit) {
  StreamHarness h;
  const JointVec q0 = h.out.q_target;
  JointVec qd = JointVec::Zero();
  qd(0) = 0.2;
  qd(2) = -0.1;
  h.stream(qd);
  h.run(1000);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kStreaming);
  EXPECT_NEAR((h.out.qd_target - qd).norm(), 0.0, 1e-12);
  // Ramp at 3 rad/s^2 to 0.2 rad/s takes 0.067 s (0.0067 rad lost against pure integration).
  EXPECT_NEAR(h.out.q_target(0) - q0(0), 0.2 * 1.0 - 0.5 * 0.2 * 0.2 / 3.0, 2e-3);
  EXPECT_NEAR(h.out.q_target(2) - q0(2), -0.1 * 1.0 + 0.5 * 0.1 * 0.1 / 3.0, 2e-3);
  EXPECT_NEAR(h.out.q_target(1), q0(1), 1e-12);
  EXPECT_LE(h.max_accel.maxCoeff(), 3.0 + 1e-6);
  EXPECT_GT(h.max_accel.maxCoeff(), 2.0);  // it did accelerate at the limit
}

TEST_F(TrajectoryStreamTest, OverSpeedCommandIsScaledAsAWholeKeepingTheDirection) {
  TrajectoryConfig c;
  c.joint_speed_max = JointVec::Constant(0.5);
  StreamHarness h(c);
  JointVec qd = JointVec::Zero();
  qd(0) = 1.0;  // twice the limit
  qd(1) = 0.25;
  h.stream(qd);
  h.run(800);
  EXPECT_NEAR(h.out.qd_target(0), 0.5, 1e-9);
  EXPECT_NEAR(h.out.qd_target(1), 0.125, 1e-9);  // scaled by the same factor, not clipped per joint
  EXPECT_LE(h.max_speed.maxCoeff(), 0.5 + 1e-9);
  EXPECT_GT(h.traj.counters().stream_limited.value(), 0u);
}

TEST_F(TrajectoryStreamTest, InactiveOrStaleStreamDeceleratesToRestAndHolds) {
  for (int variant = 0; variant < 2; ++variant) {
    StreamHarness h;
    h.stream(unit(0, 0.6));
    h.run(500);
    ASSERT_NEAR(h.out.qd_target(0), 0.6, 1e-9);
    if (variant == 0) {
      h.in.stream.active = false;
    } else {
      h.streaming = false;  // the stamp stops advancing: stale after two periods
    }
    const double q_at_stop = h.out.q_target(0);
    h.max_accel.setZero();
    int ticks = 0;
    while (h.out.phase == TrajectoryPhase::kStreaming && ticks < 2000) {
      h.step();
      ++ticks;
    }
    EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding) << variant;
    EXPECT_EQ(h.out.qd_target, JointVec::Zero());
    // 0.6 rad/s at 3 rad/s^2: 0.2 s and 0.06 rad (plus up to two stale periods at full speed).
    EXPECT_NEAR(ticks, 200 + 2 * variant, 3) << variant;
    EXPECT_NEAR(h.out.q_target(0) - q_at_stop, 0.06 + 0.0012 * variant, 2e-3) << variant;
    EXPECT_LE(h.max_accel.maxCoeff(), 3.0 + 1e-6);
    const JointVec held = h.out.q_target;
    h.run(100);
    EXPECT_EQ(h.out.q_target, held);
  }
}

TEST_F(TrajectoryStreamTest, StreamFromTheFutureOrOldStampIsIgnored) {
  StreamHarness h;
  const JointVec q0 = h.out.q_target;
  h.in.stream.active = true;
  h.in.stream.qd_rad_s = unit(0, 0.5);
  h.in.stream.stamp_ns = h.tick.now_ns + ms(5);  // in the future
  h.step();
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  h.in.stream.stamp_ns = h.tick.now_ns - 3 * kPeriod;  // three periods old
  h.step();
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  EXPECT_EQ(h.out.q_target, q0);
}

TEST_F(TrajectoryStreamTest, NeverLeavesTheJointLimitsAndStopsBeforeThem) {
  TrajectoryConfig c;
  c.ik.q_max(0) = 0.3;
  StreamHarness h(c);
  h.stream(unit(0, 1.5));
  for (int k = 0; k < 2000; ++k) {
    h.step();
    ASSERT_LE(h.out.q_target(0), 0.3) << k;
  }
  EXPECT_NEAR(h.out.q_target(0), 0.3, 1e-3);
  EXPECT_NEAR(h.out.qd_target(0), 0.0, 0.1);
  EXPECT_LE(h.max_accel(0), 3.0 * 1.05);
  EXPECT_GT(h.traj.counters().stream_limited.value(), 0u);
}

TEST_F(TrajectoryStreamTest, SafetyStopBrakesTheStreamAndNoStreamStartsWhileSet) {
  StreamHarness h;
  h.stream(unit(1, 0.5));
  h.run(400);
  h.in.stop = true;
  h.max_accel.setZero();
  h.run(300);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  EXPECT_LE(h.max_accel.maxCoeff(), 3.0 + 1e-6);
  const JointVec held = h.out.q_target;
  h.run(100);  // stream still active and fresh, stop still set
  EXPECT_EQ(h.out.q_target, held);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  h.in.stop = false;
  h.run(10);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kStreaming);
}

TEST_F(TrajectoryStreamTest, MoveRequestsAreRejectedWhileStreamingAndWinWhileHolding) {
  StreamHarness h;
  h.stream(unit(0, 0.3));
  h.run(50);
  JointVec goal = home();
  goal(0) += 0.2;
  h.in.request.id = 1;
  h.in.request.kind = ArmMotionKind::kJointMove;
  h.in.request.joint_goal = goal;
  h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kRejected);
  EXPECT_EQ(h.out.request_status, Status::kWouldBlock);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kStreaming);

  // A kStop request ends the stream: decelerate, hold, report done.
  h.in.request.id = 2;
  h.in.request.kind = ArmMotionKind::kStop;
  h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kActive);
  for (int k = 0; k < 300 && h.out.phase != TrajectoryPhase::kHolding; ++k) h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kDone);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  h.step();  // the stream is still active: streaming resumes after the stop
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kStreaming);
  h.in.stream.active = false;
  for (int k = 0; k < 300 && h.out.phase != TrajectoryPhase::kHolding; ++k) h.step();
  ASSERT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  h.in.stream.active = true;

  // While holding, a move request takes the arm even with the stream active; the stream is ignored during it.
  h.in.request.id = 3;
  h.in.request.kind = ArmMotionKind::kJointMove;
  goal = h.out.q_target;
  goal(1) += 0.1;
  h.in.request.joint_goal = goal;
  h.step();
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kMoving);
  for (int k = 0; k < 3000 && h.out.phase == TrajectoryPhase::kMoving; ++k) h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kDone);
  EXPECT_NEAR(h.out.q_target(1), goal(1), 1e-6);
  EXPECT_NEAR(h.out.q_target(0), goal(0), 1e-3);  // the stream did not move joint 0 during the move
}

}  // namespace
}  // namespace gk::fw
