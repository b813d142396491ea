// Affordance execution (firmware/control/affordance_execution.hpp), stage by stage: each stage's targets,
// transitions, timeouts and grip forces on a real plan (the box pair 0.15 m under the TCP of the hand's
// start pose), plus the first stages end to end with an ideal plant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "firmware/control/affordance_execution.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/affordance_fixture.hpp"

namespace gk::fw {
namespace {

constexpr double kEps = 1e-9;

using testing::box_pair;

// The controller's kinematics at the hand's start pose, an execution on it and a clock. The controller
// (~300 kB) lives on the heap.
struct Rig {
  Rig() : ctl(std::make_unique<PotentialFieldController>()) {
    EXPECT_EQ(ctl->configure(PotentialFieldControllerConfig{}), Status::kOk);
    in.arm_q << 3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0;
    for (int f = 0; f < kHandFingers; ++f)
      in.hand_q.segment<4>(4 * f) << (f == kThumb ? 1.0 : 0.1), 0.5, 0.5, 0.5;
    exec.configure(config, hand());
    kin();
  }
  const HandKinematics& hand() const { return ctl->vmc().hand(); }
  void kin() { ctl->vmc().kinematics(in.arm_q, in.hand_q, &k); }
  // The box pair 0.15 m under the TCP.
  Affordance under_tcp(double width = 0.06) const {
    return box_pair(width, k.position[kRcpTcp] - Vec3(0.49, 0.09, 0.04) - Vec3(0, 0, 0.15));
  }
  // This tick's inputs at `now` (advances the execution's clocks); the caller may edit them.
  ExecutionTick at(double elapsed_s = 0.0) {
    ExecutionTick t = exec.begin_tick(now, elapsed_s, k.palm, k.position, in, touching, nullptr);
    now += ms(3);
    return t;
  }
  // plan_to_clear(), then `stage`.
  void planned_at(ApproachStage stage) {
    plan_to_clear();
    exec.state().stage = stage;
  }
  // Starts under_tcp() (no start shape) and runs the plan stage to its end (stage kClear).
  void plan_to_clear() {
    ASSERT_EQ(exec.start(under_tcp(), k.palm, k.position), AffordanceReason::kNone);
    for (int i = 0; i < 100 && exec.approach_stage() == ApproachStage::kPlan; ++i) {
      ControllerStepOptions o;
      ASSERT_FALSE(exec.plan_palm(at(), o).finish);
    }
    ASSERT_EQ(exec.approach_stage(), ApproachStage::kClear);
  }
  // Where fingertip f sits at palm-frame point `goal_palm` with the tick's palm.
  static Vec3 at_palm(const ExecutionTick& t, const Vec3& goal_palm) {
    return t.palm_origin_m + t.palm_rotation * goal_palm;
  }
  // Fingertip f's velocity relative to the rigid motion of the hand (TCP velocity, palm rate).
  static Vec3 relative(const ExecutionTick& t, const ControllerStepOptions& o, std::size_t f) {
    return o.velocity_m_s[f] - o.velocity_m_s[kRcpTcp] -
           o.palm_angular_velocity_rad_s.cross(t.x[f] - t.x[kRcpTcp]);
  }

  AffordanceExecutionConfig config{};
  std::unique_ptr<PotentialFieldController> ctl;
  PotentialFieldControllerInputs in;
  RcpKinematics k;
  AffordanceExecution exec;
  std::array<bool, kHandFingers> touching{};
  TimeNs now = seconds(1);
};

TEST(AffordanceExecutionRise, TcpGoesStraightUpWithRigidTipsThenReshapes) {
  Rig r;
  r.exec.set_start_shape(r.in.hand_q);
  ASSERT_EQ(r.exec.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kNone);
  ASSERT_EQ(r.exec.approach_stage(), ApproachStage::kRise);
  const Vec3 tcp = r.k.position[kRcpTcp];
  EXPECT_NEAR((r.exec.state().tcp_rise_m - tcp).z(), r.config.reshape_rise_m, kEps);
  ExecutionTick t = r.at();
  ControllerStepOptions o;
  EXPECT_FALSE(r.exec.rise(t, o).change_phase);
  const Vec3 v = o.velocity_m_s[kRcpTcp];
  EXPECT_NEAR(v.x(), 0.0, kEps);
  EXPECT_NEAR(v.y(), 0.0, kEps);
  EXPECT_NEAR(v.z(), r.config.tcp_max_speed_m_s, kEps);  // 4 cm at 2 /s: the speed limit
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
    EXPECT_LT((o.velocity_m_s[f] - v).norm(), kEps) << "tip " << f << " moves with the palm";
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kRise);
  t.x[kRcpTcp] = r.exec.state().tcp_rise_m - Vec3(0, 0, 0.5 * r.config.approach_tolerance_m);
  (void)r.exec.rise(t, o);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kReshape);
  // The rise stops at the workspace top.
  r.config.workspace_max_m.z() = tcp.z() + 0.01;
  r.exec.configure(r.config, r.hand());
  r.exec.set_start_shape(r.in.hand_q);
  ASSERT_EQ(r.exec.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kNone);
  EXPECT_NEAR(r.exec.state().tcp_rise_m.z(), tcp.z() + 0.01, kEps);
}

TEST(AffordanceExecutionReshape, JointReferenceMovesToTheStartShapeThenPlansAgain) {
  Rig r;
  const HandJointVec start = r.in.hand_q;
  r.exec.set_start_shape(start);
  ASSERT_EQ(r.exec.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kNone);
  r.exec.state().stage = ApproachStage::kReshape;
  r.in.hand_q(2) += 0.5;  // index joint 2 bent by exploration, thumb joint 1 the other way
  r.in.hand_q(13) -= 0.3;
  r.kin();
  ControllerStepOptions o;
  ExecutionTick t = r.at();
  EXPECT_FALSE(r.exec.reshape(t, o).finish);
  EXPECT_TRUE(o.override_hand_qdot);
  EXPECT_NEAR(o.hand_qdot(2), -r.config.reshape_speed_rad_s, kEps);  // P law capped at the joint rate
  EXPECT_NEAR(o.hand_qdot(13), r.config.reshape_speed_rad_s, kEps);
  EXPECT_NEAR(o.hand_qdot(0), 0.0, kEps);
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
    EXPECT_LT((o.velocity_m_s[f] - o.velocity_m_s[kRcpTcp]).norm(), kEps);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kReshape);
  // A load keeps the joints off the shape while the PD reference is there: on after 1 s.
  PotentialFieldControllerOutputs last;
  last.hand_q_ref = start;
  int ticks = 0;
  while (r.exec.approach_stage() == ApproachStage::kReshape && ticks < 1000) {
    t = r.exec.begin_tick(r.now, 0.0, r.k.palm, r.k.position, r.in, r.touching, &last);
    r.now += ms(3);
    ControllerStepOptions step;
    ASSERT_FALSE(r.exec.reshape(t, step).finish);
    ++ticks;
  }
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kPlan);
  EXPECT_NEAR(ticks * 0.003, 1.0, 0.0061);
  EXPECT_NEAR(r.exec.reshape_error_rad(), 0.5, kEps);
  // The plan starts again from the tips as they are now.
  const Vec3 tip_palm =
      r.k.palm.block<3, 3>(0, 0).transpose() * (r.k.position[0] - r.k.palm.block<3, 1>(0, 3));
  EXPECT_LT((r.exec.state().start_palm[0] - tip_palm).norm(), kEps);
  EXPECT_FALSE(r.exec.state().planner.done());
}

TEST(AffordanceExecutionPlan, HandHoldsStillWhileTheSearchRunsThenSetsTheGraspAndClearPoints) {
  Rig r;
  ASSERT_EQ(r.exec.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kNone);
  ASSERT_EQ(r.exec.approach_stage(), ApproachStage::kPlan);
  int ticks = 0;
  test::AllocGuard guard;
  while (r.exec.approach_stage() == ApproachStage::kPlan && ticks < 100) {
    ControllerStepOptions o;
    const ExecutionTick t = r.at();
    ASSERT_FALSE(r.exec.plan_palm(t, o).finish);
    EXPECT_LT(o.velocity_m_s[kRcpTcp].norm(), kEps);
    EXPECT_LT(o.palm_angular_velocity_rad_s.norm(), kEps);
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
      EXPECT_LT(o.velocity_m_s[f].norm(), kEps);  // the tips are at their start positions
    ++ticks;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  const int per_tick = AffordanceExecution::kPlanCandidatesPerTick;
  EXPECT_EQ(ticks, (kPlanMaxCandidates + per_tick - 1) / per_tick);
  ASSERT_EQ(r.exec.approach_stage(), ApproachStage::kClear);
  const AffordancePlan& p = r.exec.plan();
  ASSERT_EQ(p.reason, AffordanceReason::kNone);
  ASSERT_TRUE(p.opposition);
  const Mat4& T = r.hand().config().tcp_to_palm;
  const Vec3 tcp_to_palm = T.block<3, 3>(0, 0).transpose() * T.block<3, 1>(0, 3);
  const AffordanceExecutionState& s = r.exec.state();
  EXPECT_LT((s.tcp_goal_m + p.palm_rotation * tcp_to_palm - p.palm_position_m).norm(), kEps);
  const double back = r.config.approach_standoff_m + AffordanceExecution::kClearM;
  EXPECT_LT((s.tcp_clear_m - (s.tcp_goal_m - back * p.approach)).norm(), kEps);
  // Faces 0.30 m apart: the search ends with the thumb out of reach.
  Rig wide;
  ASSERT_EQ(wide.exec.start(wide.under_tcp(0.30), wide.k.palm, wide.k.position), AffordanceReason::kNone);
  ExecutionTransition end;
  for (int i = 0; i < 100 && !end.finish; ++i) {
    ControllerStepOptions o;
    end = wide.exec.plan_palm(wide.at(), o);
  }
  EXPECT_TRUE(end.finish);
  EXPECT_EQ(end.outcome, ExecutionOutcome::kFailed);
  EXPECT_EQ(end.reason, AffordanceReason::kTargetUnreachable);
  EXPECT_TRUE(end.change_phase);
  EXPECT_EQ(end.phase, ExecutionPhase::kIdle);
}

TEST(AffordanceExecutionClear, RisesFirstWhenBelowThenGoesAcrossAtItsHeight) {
  Rig r;
  r.plan_to_clear();
  const Vec3 c = r.exec.state().tcp_clear_m;
  ExecutionTick t = r.at();
  ControllerStepOptions o;
  t.x[kRcpTcp] = c + Vec3(0.04, 0.0, -0.05);  // below and beside: straight up
  (void)r.exec.clear(t, o);
  EXPECT_NEAR(o.velocity_m_s[kRcpTcp].x(), 0.0, kEps);
  EXPECT_NEAR(o.velocity_m_s[kRcpTcp].y(), 0.0, kEps);
  EXPECT_GT(o.velocity_m_s[kRcpTcp].z(), 0.0);
  EXPECT_LT(o.palm_angular_velocity_rad_s.norm(), kEps);  // turning is the orient stage's
  t.x[kRcpTcp] = c + Vec3(0.04, 0.0, 0.05);               // above: across at the present height, never down
  (void)r.exec.clear(t, o);
  EXPECT_LT(o.velocity_m_s[kRcpTcp].x(), -0.01);
  EXPECT_NEAR(o.velocity_m_s[kRcpTcp].z(), 0.0, kEps);
  // A fingertip contact (outward normal +x) takes the TCP's push into the surface out.
  PotentialFieldControllerOutputs last;
  last.contacts[1].valid = true;
  last.contacts[1].normal = Vec3::UnitX();
  t.last = &last;
  (void)r.exec.clear(t, o);
  EXPECT_NEAR(o.velocity_m_s[kRcpTcp].x(), 0.0, kEps);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kClear);
  t.last = nullptr;
  t.x[kRcpTcp] = c + Vec3(0.0, 0.0, 0.5 * r.config.approach_tolerance_m);
  (void)r.exec.clear(t, o);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kOrient);
}

TEST(AffordanceExecutionOrient, PalmTurnsAtABoundedRateAndTheTcpGoesDownOnlyOnceTurned) {
  Rig r;
  r.planned_at(ApproachStage::kOrient);
  const Vec3 c = r.exec.state().tcp_clear_m;
  ExecutionTick t = r.at();
  ASSERT_GT(t.rotation_error.norm(), 0.5);  // the plan turns the palm
  EXPECT_NEAR(t.palm_rate_rad_s.norm(), 1.0, kEps);
  EXPECT_NEAR(t.palm_rate_rad_s.normalized().dot(t.rotation_error.normalized()), 1.0, kEps);
  ControllerStepOptions o;
  t.x[kRcpTcp] = c + Vec3(0.0, 0.0, 0.05);
  (void)r.exec.orient(t, o);
  EXPECT_LT((o.palm_angular_velocity_rad_s - t.palm_rate_rad_s).norm(), kEps);
  EXPECT_NEAR(o.velocity_m_s[kRcpTcp].z(), 0.0, kEps);  // not turned: holds its height
  // Tips towards their open goals (relative to the turning palm).
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    const Vec3 to_goal = Rig::at_palm(t, r.exec.plan().open_palm[f]) - t.x[f];
    if (to_goal.norm() > 1e-3) {
      EXPECT_GT(Rig::relative(t, o, f).dot(to_goal), 0.0) << f;
    }
  }
  // Turned: down to the clear point.
  t.rotation_error = Vec3(0.0, 0.0, 0.1);
  t.palm_rate_rad_s = r.config.tcp_gain_per_s * t.rotation_error;
  (void)r.exec.orient(t, o);
  EXPECT_LT(o.velocity_m_s[kRcpTcp].z(), -0.01);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kOrient);
  // At the clear point, tips open, 0.08 rad off: only after 4 s in the stage.
  t.x[kRcpTcp] = c;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
    t.x[f] = Rig::at_palm(t, r.exec.plan().open_palm[f]);
  t.rotation_error = Vec3(0.0, 0.08, 0.0);
  t.stage_s = 3.9;
  (void)r.exec.orient(t, o);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kOrient);
  t.stage_s = 4.1;
  (void)r.exec.orient(t, o);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kDescend);
  // Within 0.05 rad and the tips open: at once.
  r.exec.state().stage = ApproachStage::kOrient;
  t.rotation_error = Vec3(0.0, 0.04, 0.0);
  t.stage_s = 0.0;
  (void)r.exec.orient(t, o);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kDescend);
}

TEST(AffordanceExecutionDescend, ClosesAtTheGraspPoseOnceTheTipsAreOpenOrAfterTwoSeconds) {
  Rig r;
  r.planned_at(ApproachStage::kDescend);
  const Vec3 goal = r.exec.state().tcp_goal_m;
  const Vec3 approach = r.exec.plan().approach;
  ExecutionTick t = r.at();
  ControllerStepOptions o;
  t.x[kRcpTcp] = goal - 0.05 * approach;
  EXPECT_FALSE(r.exec.descend(t, o).change_phase);
  EXPECT_NEAR(o.velocity_m_s[kRcpTcp].normalized().dot(approach), 1.0, kEps);  // along the approach
  // There with the tips open: close.
  t.x[kRcpTcp] = goal;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
    t.x[f] = Rig::at_palm(t, r.exec.plan().open_palm[f]);
  ExecutionTransition tr = r.exec.descend(t, o);
  EXPECT_TRUE(tr.change_phase);
  EXPECT_EQ(tr.phase, ExecutionPhase::kClose);
  EXPECT_FALSE(tr.finish);
  EXPECT_EQ(r.exec.approach_stage(), ApproachStage::kDone);
  // A stuck tip: the close begins 2 s after the hand got there.
  r.exec.state().stage = ApproachStage::kDescend;
  r.exec.state().descend_there_ns = -1;
  t.x[0] += Vec3(0.0, 0.0, 0.05);
  EXPECT_FALSE(r.exec.descend(t, o).change_phase);
  t.now_ns += seconds(1);
  EXPECT_FALSE(r.exec.descend(t, o).change_phase);
  t.now_ns += seconds(1);
  tr = r.exec.descend(t, o);
  EXPECT_TRUE(tr.change_phase);
  EXPECT_EQ(tr.phase, ExecutionPhase::kClose);
}

// The close with every tip at its touch point and the TCP at the grasp pose.
struct CloseRig : Rig {
  CloseRig() { planned_at(ApproachStage::kDone); }
  ExecutionTick touch_tick(double elapsed_s = 0.0) {
    ExecutionTick t = at(elapsed_s);
    t.x[kRcpTcp] = exec.state().tcp_goal_m;
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
      t.x[f] = at_palm(t, exec.plan().touch_palm[f]);
    return t;
  }
};

TEST(AffordanceExecutionClose, FreeTipsAdvanceToSqueezeTouchingTipsGripThenLift) {
  CloseRig r;
  const AffordancePlan& p = r.exec.plan();
  ASSERT_TRUE(p.used[kThumb]);
  ControllerStepOptions o;
  ExecutionTick t = r.touch_tick();
  EXPECT_FALSE(r.exec.close(t, o).change_phase);
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!p.used[f]) continue;
    const Vec3 rel = Rig::relative(t, o, f);
    EXPECT_LE(rel.norm(), r.config.close_speed_m_s + kEps) << f;
    EXPECT_GT(rel.normalized().dot(t.palm_rotation * p.inward_palm[f]), 0.999)
        << f << ": towards the squeeze goal, into the object";
  }
  EXPECT_LT(r.exec.grip_torque_n_m().norm(), kEps);  // nothing touches yet
  // Every used tip touches: no advance, the grip ramps in; lift once ramped (0.21 s) and settled.
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) r.touching[f] = p.used[f];
  int ticks = 0;
  ExecutionTransition tr;
  while (!tr.change_phase && ticks < 500) {
    t = r.touch_tick(0.1 + ticks * 0.003);
    ControllerStepOptions step;
    tr = r.exec.close(t, step);
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
      if (p.used[f]) {
        EXPECT_LT(Rig::relative(t, step, f).norm(), kEps) << f;
      }
    if (ticks == 1) {
      EXPECT_GT(r.exec.grip_torque_n_m().norm(), 1e-4);
    }
    ++ticks;
  }
  EXPECT_EQ(tr.phase, ExecutionPhase::kLift);
  EXPECT_FALSE(tr.finish);
  EXPECT_NEAR(ticks * 0.003, 0.7 * 0.3, 0.01);
  // The thumb's grip: J^T (F inward), F = grip_force_n times its ramp.
  const double ramp = r.exec.state().grip_ramp[kThumb];
  EXPECT_GE(ramp, 0.7);
  const auto b = static_cast<Eigen::Index>(kHandJointsPerFinger * kThumb);
  const FingertipKinematics k = r.hand().fingertip(kThumb, r.in.hand_q.segment<kHandJointsPerFinger>(b));
  const FingerJointVec expected =
      k.jacobian.transpose() * (ramp * r.config.grip_force_n * p.inward_palm[kThumb]);
  EXPECT_LT((r.exec.grip_torque_n_m().segment<kHandJointsPerFinger>(b) - expected).norm(), kEps);
  // The lift holds the tips a little inside where they touched.
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!p.used[f]) continue;
    EXPECT_NEAR((r.exec.state().hold_palm[f] - p.touch_palm[f]).dot(p.inward_palm[f]), 0.003, 1e-6) << f;
  }
  EXPECT_NEAR(r.exec.state().lift_z0_m, r.exec.state().tcp_goal_m.z(), kEps);
}

TEST(AffordanceExecutionClose, AFingerThatNeverTouchesIsDroppedAndTheCloseTimesOut) {
  CloseRig r;
  const AffordancePlan& p = r.exec.plan();
  std::size_t missing = 3;
  for (std::size_t f = 0; f < 3; ++f)
    if (p.used[f]) missing = f;
  ASSERT_LT(missing, 3u) << "a used finger";
  int used_fingers = 0;
  for (std::size_t f = 0; f < 3; ++f) used_fingers += p.used[f] ? 1 : 0;
  ASSERT_GE(used_fingers, 2);
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
    r.touching[f] = p.used[f] && f != missing;
  ExecutionTransition tr;
  int ticks = 0;
  while (!tr.change_phase && ticks < 1000) {
    ControllerStepOptions o;
    tr = r.exec.close(r.touch_tick(0.1 + ticks * 0.003), o);
    ++ticks;
  }
  EXPECT_EQ(tr.phase, ExecutionPhase::kLift);
  EXPECT_FALSE(p.used[missing]);
  EXPECT_NE(p.dropped & (1u << missing), 0u);
  // Gripping from 0.21 s, dropped 1 s later: the lift follows at once.
  EXPECT_NEAR(ticks * 0.003, 0.21 + 1.0, 0.01);
  // Nothing touches: kCloseTimeout after close_timeout_s.
  CloseRig none;
  ControllerStepOptions o;
  EXPECT_FALSE(none.exec.close(none.touch_tick(none.config.close_timeout_s - 0.01), o).finish);
  const ExecutionTransition late = none.exec.close(none.touch_tick(none.config.close_timeout_s + 0.01), o);
  EXPECT_TRUE(late.finish);
  EXPECT_EQ(late.outcome, ExecutionOutcome::kFailed);
  EXPECT_EQ(late.reason, AffordanceReason::kCloseTimeout);
  EXPECT_EQ(late.phase, ExecutionPhase::kIdle);
}

// Lift and hold with every used tip touching and gripping, the TCP at the grasp pose (z0).
struct CarryRig : CloseRig {
  CarryRig() {
    const AffordancePlan& p = exec.plan();
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
      touching[f] = p.used[f];
      exec.state().grip_ramp[f] = p.used[f] ? 1.0 : 0.0;
      exec.state().hold_palm[f] = p.touch_palm[f];
    }
    exec.state().lift_z0_m = exec.state().tcp_goal_m.z();
  }
  ExecutionTick lifted(double dz, double elapsed_s = 1.0) {
    ExecutionTick t = touch_tick(elapsed_s);
    for (Vec3& x : t.x) x.z() += dz;
    return t;
  }
};

TEST(AffordanceExecutionLift, RisesAtTheLiftSpeedToTheLiftHeightOrFails) {
  CarryRig r;
  ControllerStepOptions o;
  ExecutionTick t = r.lifted(0.05);
  EXPECT_FALSE(r.exec.lift(t, o).change_phase);
  EXPECT_LT((o.velocity_m_s[kRcpTcp] - Vec3(0, 0, r.config.lift_speed_m_s)).norm(), kEps);
  EXPECT_NEAR(r.exec.lift_height_m(), 0.05, kEps);
  EXPECT_GT(r.exec.grip_torque_n_m().norm(), 1e-4);  // the grip holds
  t = r.lifted(0.1 + 1e-9);                          // z - z0 at the lift height
  ExecutionTransition tr = r.exec.lift(t, o);
  EXPECT_TRUE(tr.change_phase);
  EXPECT_FALSE(tr.finish);
  EXPECT_EQ(tr.phase, ExecutionPhase::kHold);
  EXPECT_EQ(r.exec.state().held_since_ns, t.now_ns);
  // The thumb slips off: lost.
  r.touching[kThumb] = false;
  tr = r.exec.lift(r.lifted(0.05), o);
  EXPECT_TRUE(tr.finish);
  EXPECT_EQ(tr.outcome, ExecutionOutcome::kLost);
  EXPECT_EQ(tr.phase, ExecutionPhase::kIdle);
  EXPECT_LT(r.exec.grip_torque_n_m().norm(), kEps);
  // Not up after lift_timeout_s: kLiftFailed.
  r.touching[kThumb] = true;
  EXPECT_FALSE(r.exec.lift(r.lifted(0.05, r.config.lift_timeout_s - 0.01), o).finish);
  tr = r.exec.lift(r.lifted(0.05, r.config.lift_timeout_s + 0.01), o);
  EXPECT_TRUE(tr.finish);
  EXPECT_EQ(tr.outcome, ExecutionOutcome::kFailed);
  EXPECT_EQ(tr.reason, AffordanceReason::kLiftFailed);
}

TEST(AffordanceExecutionHold, HeldAfterTheHoldTimeAndOneSlippingFingerIsTolerated) {
  CarryRig r;
  const AffordancePlan& p = r.exec.plan();
  ControllerStepOptions o;
  ExecutionTick t = r.lifted(0.1);
  r.exec.state().held_since_ns = t.now_ns;
  // One finger off while another still holds: tolerated (if two fingers are used).
  std::size_t off = 3;
  int fingers = 0;
  for (std::size_t f = 0; f < 3; ++f) {
    if (!p.used[f]) continue;
    ++fingers;
    off = f;
  }
  if (fingers >= 2) r.touching[off] = false;
  t = r.lifted(0.1);
  t.now_ns = r.exec.state().held_since_ns + from_seconds(r.config.hold_time_s - 0.01);
  EXPECT_FALSE(r.exec.hold(t, o).finish);
  EXPECT_LT(o.velocity_m_s[kRcpTcp].norm(), kEps);  // holds still
  t.now_ns = r.exec.state().held_since_ns + from_seconds(r.config.hold_time_s);
  ExecutionTransition tr = r.exec.hold(t, o);
  EXPECT_TRUE(tr.finish);
  EXPECT_EQ(tr.outcome, ExecutionOutcome::kHeld);
  EXPECT_FALSE(tr.change_phase);  // keeps holding
  // Reported once; a later slip no longer ends it.
  r.touching[kThumb] = false;
  EXPECT_FALSE(r.exec.hold(t, o).finish);
  // Before the hold time the thumb slipping off is a loss.
  CarryRig early;
  early.exec.state().held_since_ns = early.now;
  early.touching[kThumb] = false;
  tr = early.exec.hold(early.lifted(0.1), o);
  EXPECT_TRUE(tr.finish);
  EXPECT_EQ(tr.outcome, ExecutionOutcome::kLost);
}

TEST(AffordanceExecution, EveryApproachStageTimesOut) {
  Rig r;
  ASSERT_EQ(r.exec.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kNone);
  ControllerStepOptions o;
  EXPECT_FALSE(
      r.exec.step(ExecutionPhase::kApproach, r.now, 0.0, r.k.palm, r.k.position, r.in, r.touching, nullptr, o)
          .finish);
  EXPECT_FALSE(o.run_field);
  const TimeNs late = r.now + from_seconds(r.config.approach_timeout_s + 0.01);
  const ExecutionTransition tr =
      r.exec.step(ExecutionPhase::kApproach, late, 0.0, r.k.palm, r.k.position, r.in, r.touching, nullptr, o);
  EXPECT_TRUE(tr.finish);
  EXPECT_EQ(tr.outcome, ExecutionOutcome::kFailed);
  EXPECT_EQ(tr.reason, AffordanceReason::kApproachTimeout);
}

TEST(AffordanceExecution, StartChecksTheAffordance) {
  Rig r;
  Affordance a = r.under_tcp();
  a.used = {};
  EXPECT_EQ(r.exec.start(a, r.k.palm, r.k.position), AffordanceReason::kNoFingerAssigned);
  a = r.under_tcp();
  a.target_m[2].z() = r.config.workspace_min_m.z() - 0.01;
  EXPECT_EQ(r.exec.start(a, r.k.palm, r.k.position), AffordanceReason::kTargetOutsideWorkspace);
  a.target_m[2] = r.under_tcp().target_m[2];
  a.approach = Vec3::Zero();
  EXPECT_EQ(r.exec.start(a, r.k.palm, r.k.position), AffordanceReason::kInvalidInput);
  r.config.arm_enabled = false;
  r.exec.configure(r.config, r.hand());
  EXPECT_EQ(r.exec.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kLiftFailed);
  AffordanceExecution unconfigured;
  EXPECT_EQ(unconfigured.start(r.under_tcp(), r.k.palm, r.k.position), AffordanceReason::kNotConfigured);
}

// Execution's first stages with an ideal plant (joints follow the controller: arm at its CSP target, hand
// at its PD reference): with a shape recorded at kStart the TCP rises by explore.reshape_rise_m, then the
// hand joints return to that shape (within reshape_tolerance_rad) and the plan starts from there.
// Without a recorded shape the execution plans at once.
struct IdealRig {
  IdealRig() {
    PotentialFieldControllerConfig c;
    EXPECT_EQ(ctl.configure(c), Status::kOk);
    in.arm_q << 3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0;
    for (int f = 0; f < kHandFingers; ++f)
      in.hand_q.segment<4>(4 * f) << (f == kThumb ? 1.0 : 0.1), 0.5, 0.5, 0.5;
    exec.configure(config, ctl.vmc().hand());
  }
  void kin() { ctl.vmc().kinematics(in.arm_q, in.hand_q, &k); }
  // One 3 ms tick; true while the execution goes on.
  bool tick() {
    kin();
    ControllerStepOptions o;
    std::array<bool, kHandFingers> touching{};
    const ExecutionTransition t = exec.step(ExecutionPhase::kApproach, now, to_seconds(now - seconds(1)),
                                            k.palm, k.position, in, touching, have ? &out : nullptr, o);
    Tick tk;
    tk.now_ns = now;
    tk.period_ns = ms(3);
    out = ctl.step(tk, in, o);
    have = true;
    in.arm_q = out.arm_q_target;
    in.hand_q = out.hand_q_ref;
    now += ms(3);
    return !t.finish && !t.change_phase;
  }
  AffordanceExecutionConfig config{};
  PotentialFieldController ctl;
  PotentialFieldControllerInputs in;
  PotentialFieldControllerOutputs out;
  RcpKinematics k;
  AffordanceExecution exec;
  bool have = false;
  TimeNs now = seconds(1);
};

TEST(AffordanceExecution, IdealPlantRiseAndReshapeReturnTheHandToItsStartShapeBeforePlanning) {
  static IdealRig rig;
  const HandJointVec start = rig.in.hand_q;
  rig.exec.set_start_shape(start);
  // Exploration bent the fingers: 0.5 rad off on some joints.
  for (int f = 0; f < kHandFingers; ++f) rig.in.hand_q(4 * f + 2) += (f % 2 == 0 ? 0.5 : -0.4);
  rig.kin();
  const double z0 = rig.k.position[kRcpTcp].z();
  // The pair under the TCP, 0.15 m down.
  const Affordance a = box_pair(0.06, rig.k.position[kRcpTcp] - Vec3(0.49, 0.09, 0.04) - Vec3(0, 0, 0.15));
  ASSERT_EQ(rig.exec.start(a, rig.k.palm, rig.k.position), AffordanceReason::kNone);
  EXPECT_EQ(rig.exec.approach_stage(), ApproachStage::kRise);
  double top = z0;
  int ticks = 0;
  test::AllocGuard guard;
  while (rig.exec.approach_stage() != ApproachStage::kPlan && ticks < 5000 && rig.tick()) {
    rig.kin();
    top = std::fmax(top, rig.k.position[kRcpTcp].z());
    ++ticks;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  ASSERT_EQ(rig.exec.approach_stage(), ApproachStage::kPlan) << "after " << ticks << " ticks";
  EXPECT_NEAR(top - z0, rig.config.reshape_rise_m, 0.012);
  EXPECT_GE(rig.exec.reshape_error_rad(), 0.0);
  EXPECT_LE(rig.exec.reshape_error_rad(), rig.config.reshape_tolerance_rad);
  EXPECT_LE((rig.in.hand_q - start).cwiseAbs().maxCoeff(), rig.config.reshape_tolerance_rad + 0.02);
  // Bounded: 0.5 rad at <= 1 rad/s and 4 cm at 5 cm/s take well under 3 s.
  EXPECT_LT(ticks * 0.003, 3.0);
  std::printf("rise + reshape: %d ticks, rise %.3f m, joint error %.3f rad\n", ticks, top - z0,
              rig.exec.reshape_error_rad());
  // The plan then runs to completion from the reshaped hand.
  int plan_ticks = 0;
  while (rig.exec.approach_stage() == ApproachStage::kPlan && plan_ticks < 200 && rig.tick()) ++plan_ticks;
  EXPECT_EQ(rig.exec.approach_stage(), ApproachStage::kClear);
  // No recorded shape: plan at once.
  static IdealRig plain;
  plain.kin();
  ASSERT_EQ(plain.exec.start(a, plain.k.palm, plain.k.position), AffordanceReason::kNone);
  EXPECT_EQ(plain.exec.approach_stage(), ApproachStage::kPlan);
  EXPECT_LT(plain.exec.reshape_error_rad(), 0.0);
  // Thumb + one finger: index and ring join on the middle's face, 30 mm either side across the approach.
  Affordance pinch = a;
  pinch.used[0] = false;
  pinch.used[2] = false;
  static IdealRig two;
  two.kin();
  ASSERT_EQ(two.exec.start(pinch, two.k.palm, two.k.position), AffordanceReason::kNone);
  const Affordance& widened = two.exec.affordance();
  const Vec3 mid = widened.target_m[1];
  for (std::size_t f : {std::size_t{0}, std::size_t{2}}) {
    ASSERT_TRUE(widened.used[f]) << f;
    const Vec3 d = widened.target_m[f] - mid;
    EXPECT_NEAR(d.norm(), 0.03, 1e-9) << f;
    EXPECT_NEAR(std::abs(d.y()), 0.03, 1e-9) << f;  // approach -z, grasp axis +-x: across is y
  }
}

}  // namespace
}  // namespace gk::fw
