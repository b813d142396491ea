#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "firmware/control/trajectory.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"
#include "tests/unit/firmware/control/trajectory/trajectory_test_support.hpp"

namespace gk::fw {
namespace {

class TrajectoryTest : public testing::GuardedTest {};

using trajectory_test::home;
using trajectory_test::kDt;
using trajectory_test::kPeriod;

// Drives a Trajectory at 1 kHz and records every target (fixed capacity, no heap).
struct Harness {
  static constexpr int kMaxSamples = 20000;
  Trajectory traj;
  Tick tick{0, kPeriod, 0};
  TrajectoryInput in;
  TrajectoryOutput out;
  std::array<JointVec, kMaxSamples> q{};
  std::array<Vec3, kMaxSamples> p{};
  int n = 0;

  explicit Harness(const TrajectoryConfig& c = TrajectoryConfig{}) : traj(c) {
    in.q_measured = home();
    in.q_measured_valid = true;
    step();
  }
  void step() {
    out = traj.step(tick, in);
    if (n < kMaxSamples && out.valid) {
      q[n] = out.q_target;
      p[n] = out.tcp_target.position;
      ++n;
    }
    tick.now_ns += kPeriod;
    ++tick.index;
  }
  // Runs until the request settles (done/stopped/failed/rejected) or max ticks.
  int run_until_settled(int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      step();
      if (out.request_state != RequestState::kActive && out.phase == TrajectoryPhase::kHolding) return k;
    }
    return max_ticks;
  }
  void request(std::uint32_t id, ArmMotionKind kind, const JointVec& goal, const Pose& pose = Pose{}) {
    in.request.id = id;
    in.request.kind = kind;
    in.request.joint_goal = goal;
    in.request.pose_goal = pose;
    in.request.speed_scale = 1.0;
  }
  // Largest |second difference| / dt^2 per joint over recorded samples [from, n).
  JointVec max_accel(int from = 0) const {
    JointVec m = JointVec::Zero();
    for (int k = from + 1; k + 1 < n; ++k)
      m = m.cwiseMax(((q[k + 1] - 2 * q[k] + q[k - 1]) / (kDt * kDt)).cwiseAbs());
    return m;
  }
  JointVec max_speed(int from = 0) const {
    JointVec m = JointVec::Zero();
    for (int k = from + 1; k < n; ++k) m = m.cwiseMax(((q[k] - q[k - 1]) / kDt).cwiseAbs());
    return m;
  }
};

TEST_F(TrajectoryTest, OutputsInvalidUntilAMeasurementArrives) {
  Trajectory t;
  TrajectoryInput in;
  TrajectoryOutput out = t.step(Tick{0, kPeriod, 0}, in);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.phase, TrajectoryPhase::kUninitialized);
  in.q_measured = home();
  in.q_measured_valid = true;
  out = t.step(Tick{kPeriod, kPeriod, 1}, in);
  EXPECT_TRUE(out.valid);
  EXPECT_EQ(out.phase, TrajectoryPhase::kHolding);
  EXPECT_EQ(out.q_target, home());
  EXPECT_EQ(out.qd_target, JointVec::Zero());
}

TEST_F(TrajectoryTest, JointMoveIsSynchronisedAndWithinLimitsWithoutAllocating) {
  Harness h;
  const TrajectoryConfig& c = h.traj.config();
  JointVec goal = home();
  goal << 1.2, -0.8, 0.9, -1.2, -1.0, 2.0;
  const JointVec start = home();
  h.request(1, ArmMotionKind::kJointMove, goal);
  std::uint64_t allocations = 0;
  int ticks = 0;
  {
    test::AllocGuard guard;
    ticks = h.run_until_settled(10000);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(h.out.request_state, RequestState::kDone);
  EXPECT_EQ(h.out.request_id, 1u);
  EXPECT_LT(ticks, 10000);
  EXPECT_EQ(h.out.q_target, goal);
  const JointVec vmax = h.max_speed(), amax = h.max_accel();
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_LE(vmax(i), c.joint_speed_max(i) * (1 + 1e-9)) << i;
    EXPECT_LE(amax(i), c.joint_accel_max(i) * (1 + 1e-6)) << i;
  }
  // The limiting joint (joint 6, 2 rad: a triangular profile) saturates its acceleration: time-optimal.
  EXPECT_GT(amax(5), 0.99 * c.joint_accel_max(5));
  EXPECT_GT(vmax(5), 0.99 * std::sqrt(c.joint_accel_max(5) * 2.0));
  // Synchronised: every joint is at the same fraction of its way at every sample (a straight joint-space
  // line).
  const JointVec delta = goal - start;
  for (int k = 0; k < h.n; ++k) {
    const double f0 = (h.q[k](0) - start(0)) / delta(0);
    for (int i = 1; i < kNumJoints; ++i) EXPECT_NEAR((h.q[k](i) - start(i)) / delta(i), f0, 1e-9);
  }
}

TEST_F(TrajectoryTest, RejectsOutOfLimitAndMalformedRequests) {
  Harness h;
  JointVec goal = home();
  goal(1) = 7.0;  // beyond +2 pi
  h.request(5, ArmMotionKind::kJointMove, goal);
  h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kRejected);
  EXPECT_EQ(h.out.request_status, Status::kOutOfRange);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  goal(1) = std::numeric_limits<double>::quiet_NaN();
  h.request(6, ArmMotionKind::kJointMove, goal);
  h.step();
  EXPECT_EQ(h.out.request_status, Status::kInvalid);
  h.request(7, ArmMotionKind::kJointMove, home());
  h.in.request.speed_scale = 0.0;
  h.step();
  EXPECT_EQ(h.out.request_status, Status::kInvalid);
  EXPECT_EQ(h.out.q_target, home());
  EXPECT_EQ(h.traj.counters().rejected.value(), 3u);
}

TEST_F(TrajectoryTest, CartesianMoveFollowsAStraightLineWithinSpeedLimits) {
  Harness h;
  const TrajectoryConfig& c = h.traj.config();
  const Pose start = h.out.tcp_target;
  Pose goal = start;
  goal.position += Vec3(0.10, -0.15, -0.12);
  goal.orientation = start.orientation * Quat(Eigen::AngleAxisd(0.4, Vec3(0.3, 0.2, 1.0).normalized()));
  h.request(2, ArmMotionKind::kCartesianMove, JointVec::Zero(), goal);
  const int first = h.n;
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    h.run_until_settled(10000);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  ASSERT_EQ(h.out.request_state, RequestState::kDone) << to_string(h.out.request_state);
  EXPECT_LT((h.out.tcp_target.position - goal.position).norm(), 1e-4);
  EXPECT_LT(orientation_distance(h.out.tcp_target.orientation, goal.orientation), 1e-3);
  const Vec3 dir = (goal.position - start.position).normalized();
  double worst_dev = 0.0, worst_speed = 0.0;
  for (int k = first; k < h.n; ++k) {
    const Vec3 d = h.p[k] - start.position;
    worst_dev = std::max(worst_dev, (d - d.dot(dir) * dir).norm());
    if (k > first) worst_speed = std::max(worst_speed, (h.p[k] - h.p[k - 1]).norm() / kDt);
  }
  EXPECT_LT(worst_dev, 1e-4);  // within the tracking tolerance of the line
  EXPECT_LE(worst_speed, c.linear_speed_max_m_s * (1 + 1e-3));
  EXPECT_GT(worst_speed, 0.5 * c.linear_speed_max_m_s);
  const JointVec vj = h.max_speed(first);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_LE(vj(i), c.joint_speed_max(i) * c.joint_speed_margin);
}

TEST_F(TrajectoryTest, LateAndSkippedTicksDoNotFailACartesianMove) {
  // A real-time loop wakes late and sometimes skips ticks; the path follows the time that really passed.
  Harness h;
  Pose goal = h.out.tcp_target;
  goal.position += Vec3(0.10, -0.15, -0.12);
  h.request(3, ArmMotionKind::kCartesianMove, JointVec::Zero(), goal);
  int k = 0;
  for (; k < 10000; ++k) {
    h.step();
    if (k % 7 == 3) h.tick.now_ns += 2 * kPeriod;       // two ticks skipped
    if (k % 5 == 1) h.tick.now_ns += kPeriod * 4 / 10;  // 0.4 ms late wake-up
    if (h.out.request_state != RequestState::kActive && h.out.phase == TrajectoryPhase::kHolding) break;
  }
  ASSERT_EQ(h.out.request_state, RequestState::kDone) << to_string(h.out.request_state);
  EXPECT_EQ(h.traj.counters().joint_speed_exceeded.value(), 0u);
  EXPECT_EQ(h.traj.counters().joint_accel_exceeded.value(), 0u);
  EXPECT_GE(h.traj.counters().time_slips.value(), 1u);  // three-period gaps exceed kMaxPathStepPeriods
  EXPECT_LT((h.out.tcp_target.position - goal.position).norm(), 1e-4);
}

TEST_F(TrajectoryTest, StalledLoopDelaysTheMoveInsteadOfJumpingTheTarget) {
  Harness h;
  const TrajectoryConfig& c = h.traj.config();
  Pose goal = h.out.tcp_target;
  goal.position.z() -= 0.2;
  h.request(4, ArmMotionKind::kCartesianMove, JointVec::Zero(), goal);
  for (int k = 0; k < 300; ++k) h.step();  // well into the move
  ASSERT_EQ(h.out.phase, TrajectoryPhase::kMoving);
  const Vec3 before = h.out.tcp_target.position;
  h.tick.now_ns += 30 * kPeriod;  // the loop stalled for 30 ms
  h.step();
  const double jump = (h.out.tcp_target.position - before).norm();
  EXPECT_LE(jump, c.linear_speed_max_m_s * to_seconds(kMaxPathStepPeriods * kPeriod) + 1e-5);  // IK tolerance
  EXPECT_GT(jump, 0.0);
  EXPECT_EQ(h.traj.counters().time_slips.value(), 1u);
  h.run_until_settled(10000);
  EXPECT_EQ(h.out.request_state, RequestState::kDone) << to_string(h.out.request_state);
  EXPECT_LT((h.out.tcp_target.position - goal.position).norm(), 1e-4);
}

TEST_F(TrajectoryTest, StopMidMoveDeceleratesWithinLimitsThenHolds) {
  Harness h;
  const TrajectoryConfig& c = h.traj.config();
  JointVec goal = home();
  goal(0) += 2.5;
  goal(2) -= 1.0;
  h.request(3, ArmMotionKind::kJointMove, goal);
  for (int k = 0; k < 600; ++k) h.step();  // cruising
  ASSERT_EQ(h.out.phase, TrajectoryPhase::kMoving);
  const double v_before = std::abs(h.out.qd_target(0));
  EXPECT_GT(v_before, 1.0);
  h.request(4, ArmMotionKind::kStop, JointVec::Zero());
  std::uint64_t allocations = 0;
  int ticks = 0;
  {
    test::AllocGuard guard;
    ticks = h.run_until_settled(5000);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(h.out.request_id, 4u);
  EXPECT_EQ(h.out.request_state, RequestState::kDone);
  // Braking takes v / a (joint 1 is the limiting joint here).
  EXPECT_NEAR(ticks * kDt, v_before / c.joint_accel_max(0), 0.01);
  const JointVec amax = h.max_accel();
  for (int i = 0; i < kNumJoints; ++i) EXPECT_LE(amax(i), c.joint_accel_max(i) * (1 + 1e-6)) << i;
  // Then it holds: constant target, zero velocity, short of the goal.
  const JointVec held = h.out.q_target;
  for (int k = 0; k < 100; ++k) h.step();
  EXPECT_EQ(h.out.q_target, held);
  EXPECT_EQ(h.out.qd_target, JointVec::Zero());
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  EXPECT_LT(held(0), goal(0) - 0.1);
}

// A slow move (speed_scale 0.25) still brakes at the full acceleration limit: the stop distance is v^2 /
// 2a_max.
TEST_F(TrajectoryTest, ScaledMoveBrakesAtTheFullAccelerationLimit) {
  Harness h;
  const TrajectoryConfig& c = h.traj.config();
  JointVec goal = home();
  goal(0) += 2.0;
  h.request(60, ArmMotionKind::kJointMove, goal);
  h.in.request.speed_scale = 0.25;
  for (int k = 0; k < 2000; ++k) h.step();  // cruising (accelerates for 1.05 s, decelerates after 2.55 s)
  ASSERT_EQ(h.out.phase, TrajectoryPhase::kMoving);
  const double v = h.out.qd_target(0);
  EXPECT_NEAR(v, 0.25 * c.joint_speed_max(0), 1e-9);
  const double q_at_stop = h.out.q_target(0);
  h.traj.stop();
  const int ticks = h.run_until_settled(5000);
  EXPECT_NEAR(ticks * kDt, v / c.joint_accel_max(0), 0.003);
  EXPECT_NEAR(h.out.q_target(0) - q_at_stop, v * v / (2 * c.joint_accel_max(0)), 2e-3);
}

TEST_F(TrajectoryTest, SafetyStopBrakesTheMoveAndRejectsNewMovesWhileSet) {
  Harness h;
  Pose goal = h.out.tcp_target;
  goal.position.z() -= 0.2;
  h.request(10, ArmMotionKind::kCartesianMove, JointVec::Zero(), goal);
  for (int k = 0; k < 400; ++k) h.step();
  ASSERT_EQ(h.out.phase, TrajectoryPhase::kMoving);
  const int from = h.n;
  h.in.stop = true;
  h.run_until_settled(5000);
  EXPECT_EQ(h.out.request_id, 10u);
  EXPECT_EQ(h.out.request_state, RequestState::kStopped);
  EXPECT_GT(h.out.progress, 0.1);
  EXPECT_LT(h.out.progress, 1.0);
  // Decelerated along the line: TCP speed decreases monotonically (within IK noise).
  double prev = 1e9;
  for (int k = from + 1; k < h.n; ++k) {
    const double v = (h.p[k] - h.p[k - 1]).norm() / kDt;
    EXPECT_LE(v, prev + 1e-3);
    prev = v;
  }
  h.request(11, ArmMotionKind::kJointMove, home());
  h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kRejected);
  EXPECT_EQ(h.out.request_status, Status::kFault);
  h.in.stop = false;
  h.request(12, ArmMotionKind::kJointMove, home());
  h.run_until_settled(10000);
  EXPECT_EQ(h.out.request_state, RequestState::kDone);
  EXPECT_LT((h.out.q_target - home()).norm(), 1e-12);
}

TEST_F(TrajectoryTest, BusyRequestIsRejectedWithoutDisturbingTheMove) {
  Harness h;
  JointVec goal = home();
  goal(3) += 0.5;
  h.request(20, ArmMotionKind::kJointMove, goal);
  for (int k = 0; k < 50; ++k) h.step();
  h.request(21, ArmMotionKind::kJointMove, home());
  h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kRejected);
  EXPECT_EQ(h.out.request_status, Status::kWouldBlock);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kMoving);
  h.run_until_settled(10000);
  EXPECT_EQ(h.out.q_target, goal);
}

TEST_F(TrajectoryTest, UnreachableCartesianGoalIsRejected) {
  Harness h;
  Pose goal = h.out.tcp_target;
  goal.position = Vec3(1.4, 0.2, 0.3);
  h.request(30, ArmMotionKind::kCartesianMove, JointVec::Zero(), goal);
  h.step();
  EXPECT_EQ(h.out.request_state, RequestState::kRejected);
  EXPECT_EQ(h.out.request_status, Status::kOutOfRange);
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  EXPECT_EQ(h.out.q_target, home());
}

// When a Cartesian sample would need more joint speed than allowed, the generator brakes in joint space
// within the acceleration limits and reports kFailed.
TEST_F(TrajectoryTest, JointSpeedExcessFallsBackToJointSpaceBrake) {
  TrajectoryConfig c;
  c.joint_speed_max = JointVec::Constant(0.3);  // slower joints than the Cartesian limits imply
  c.joint_accel_max = JointVec::Constant(6.0);
  c.joint_speed_margin = 1.0;
  c.linear_speed_max_m_s = 0.5;
  Harness h(c);
  Pose goal = h.out.tcp_target;
  goal.position.x() += 0.3;
  h.request(40, ArmMotionKind::kCartesianMove, JointVec::Zero(), goal);
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    h.run_until_settled(10000);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(h.out.request_state, RequestState::kFailed);
  EXPECT_EQ(h.out.request_status, Status::kOutOfRange);
  EXPECT_GE(h.traj.counters().joint_speed_exceeded.value(), 1u);
  EXPECT_TRUE(h.out.q_target.allFinite());
  const JointVec amax = h.max_accel();
  for (int i = 0; i < kNumJoints; ++i) EXPECT_LE(amax(i), c.joint_accel_max(i) * 1.05) << i;
  const JointVec vmax = h.max_speed();
  for (int i = 0; i < kNumJoints; ++i) EXPECT_LE(vmax(i), 0.3 * 1.0 + 1e-6) << i;
}

TEST_F(TrajectoryTest, HoldWhileHoldingIsANoOpAndDirectStopBrakes) {
  Harness h;
  h.traj.hold();
  h.step();
  EXPECT_EQ(h.out.phase, TrajectoryPhase::kHolding);
  EXPECT_EQ(h.out.q_target, home());
  JointVec goal = home();
  goal(0) += 1.0;
  h.request(50, ArmMotionKind::kJointMove, goal);
  for (int k = 0; k < 300; ++k) h.step();
  h.traj.stop();
  h.run_until_settled(5000);
  EXPECT_EQ(h.out.request_state, RequestState::kStopped);
  EXPECT_LT(h.out.q_target(0), goal(0));
}

TEST_F(TrajectoryTest, TenThousandTicksOfMixedMotionDoNotAllocate) {
  Harness h;
  std::uint64_t allocations = 0;
  std::uint32_t id = 100;
  {
    test::AllocGuard guard;
    for (int round = 0; round < 6; ++round) {
      JointVec goal = home();
      goal(0) += (round % 2 ? -0.4 : 0.4);
      h.request(++id, ArmMotionKind::kJointMove, goal);
      h.run_until_settled(3000);
      Pose p = h.out.tcp_target;
      p.position.z() += (round % 2 ? -0.05 : 0.05);
      h.request(++id, ArmMotionKind::kCartesianMove, JointVec::Zero(), p);
      h.run_until_settled(3000);
    }
    for (int k = 0; k < 2000; ++k) h.step();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(h.tick.index, 10000u);
  EXPECT_EQ(h.out.request_state, RequestState::kDone);
}

}  // namespace
}  // namespace gk::fw
