// Grasp plan of an affordance (firmware/runtime/affordance_plan.hpp): finger IK, the opposition frame,
// reachability (dropped fingers, unreachable thumb) and bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "firmware/runtime/affordance_execution.hpp"
#include "firmware/runtime/affordance_plan.hpp"
#include "tests/support/alloc_guard.hpp"

namespace gk::fw {
namespace {

hal::Vec3 h(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// A 60 mm wide box face pair seen from above: fingers on the face at x = -0.03, thumb on x = +0.03,
// face centres 40 mm above the table; approach straight down.
hal::AffordanceSpec box_pair(double width = 0.06, bool index = true, bool ring = true) {
  hal::AffordanceSpec a;
  const Vec3 c(0.49, 0.09, 0.04);
  a.fingers[0] = {h(c + Vec3(-width / 2, -0.03, 0.0)), index};
  a.fingers[1] = {h(c + Vec3(-width / 2, 0.0, 0.0)), true};
  a.fingers[2] = {h(c + Vec3(-width / 2, 0.03, 0.0)), ring};
  a.fingers[3] = {h(c + Vec3(width / 2, 0.0, 0.0)), true};
  a.approach = {0.0, 0.0, -1.0};
  a.lift_height_m = 0.1;
  return a;
}

Mat3 hand_down() {  // palm z down, palm x = base -y (the plant's start pose)
  Mat3 R;
  R.col(0) = Vec3(0, -1, 0);
  R.col(2) = Vec3(0, 0, -1);
  R.col(1) = R.col(2).cross(R.col(0));
  return R;
}

std::array<Vec3, kHandFingers> tips_now() {
  return zero_array<Vec3, kHandFingers>();
}

TEST(FingerIk, ReachesAReachablePointAndStaysInLimitsOtherwise) {
  const HandKinematics hk;
  for (int f = 0; f < kHandFingers; ++f) {
    FingerJointVec q;
    q << (f == kThumb ? 1.0 : 0.1), 0.7, 0.5, 0.4;
    const Vec3 target = hk.fingertip_position(f, q);
    const FingerIkResult r = finger_ik(hk, f, target, finger_ik_seed(f), 40);
    EXPECT_LT(r.residual_m, 1e-3) << "finger " << f;
    // Far outside the workspace: the residual says so and the joints stay within their limits.
    const FingerIkResult far = finger_ik(hk, f, Vec3(0.5, 0.5, 0.5), finger_ik_seed(f));
    EXPECT_GT(far.residual_m, 0.3);
    for (int j = 0; j < kHandJointsPerFinger; ++j) {
      EXPECT_GE(far.q(j), hk.lower_limits()(4 * f + j) - 1e-12);
      EXPECT_LE(far.q(j), hk.upper_limits()(4 * f + j) + 1e-12);
    }
  }
}

TEST(AffordancePlan, ThumbOppositionFrameAndReachableTouchPoints) {
  const HandKinematics hk;
  const hal::AffordanceSpec a = box_pair();
  const AffordancePlan p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  ASSERT_EQ(p.reason, hal::ExploreReason::kNone);
  ASSERT_TRUE(p.opposition);
  // Palm x along the approach, palm z from the thumb face to the finger face (base -x).
  EXPECT_NEAR(p.palm_rotation.col(0).dot(Vec3(0, 0, -1)), 1.0, 1e-9);
  EXPECT_NEAR(p.palm_rotation.col(2).dot(Vec3(-1, 0, 0)), 1.0, 1e-9);
  EXPECT_NEAR(p.palm_rotation.determinant(), 1.0, 1e-9);
  const double r = hk.config().fingertip_radius_m;
  int used = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!p.used[f]) continue;
    ++used;
    EXPECT_LT(p.residual_m[f], 0.006) << "finger " << f;
    // The touch goal in the base frame is the tip centre one radius outside its target.
    const Vec3 touch = p.palm_position_m + p.palm_rotation * p.touch_palm[f];
    const Vec3 inward = p.palm_rotation * p.inward_palm[f];
    EXPECT_LT((touch - (p.target_m[f] - r * inward)).norm(), 0.0065) << "finger " << f;
    // Open goals lie outside the touch points, squeeze goals inside.
    EXPECT_LT((p.open_palm[f] - p.touch_palm[f]).dot(p.inward_palm[f]), -0.01);
    EXPECT_GT((p.squeeze_palm[f] - p.touch_palm[f]).dot(p.inward_palm[f]), 0.005);
  }
  EXPECT_TRUE(p.used[kThumb]);
  EXPECT_GE(used, 2);
  // The palm is above the grasp (approach from above) and the object is in front of it.
  EXPECT_GT(p.palm_position_m.z(), a.fingers[1].position_m[2] + 0.03);
  EXPECT_GT(p.centre_in_palm_m.x(), 0.02);
  std::printf("box pair: centre in palm %.3f %.3f %.3f, residuals %.4f %.4f %.4f %.4f, used %d%d%d%d\n",
              p.centre_in_palm_m.x(), p.centre_in_palm_m.y(), p.centre_in_palm_m.z(), p.residual_m[0],
              p.residual_m[1], p.residual_m[2], p.residual_m[3], p.used[0], p.used[1], p.used[2], p.used[3]);
}

TEST(AffordancePlan, FingerTargetsAreReorderedByPalmY) {
  const HandKinematics hk;
  hal::AffordanceSpec a = box_pair();
  const AffordancePlan ref = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  std::swap(a.fingers[0].position_m, a.fingers[2].position_m);  // index and ring targets mirrored
  const AffordancePlan p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  ASSERT_EQ(p.reason, hal::ExploreReason::kNone);
  for (std::size_t f = 0; f < 3; ++f) EXPECT_LT((p.target_m[f] - ref.target_m[f]).norm(), 1e-12) << f;
  EXPECT_GT((p.palm_rotation.transpose() * p.target_m[0]).y(),
            (p.palm_rotation.transpose() * p.target_m[2]).y());
}

TEST(AffordancePlan, UnreachableThumbIsRejectedAndFarFingersAreDropped) {
  const HandKinematics hk;
  // 0.30 m between the faces: beyond the hand.
  const AffordancePlan wide =
      plan_affordance(box_pair(0.30), hand_down(), tips_now(), hk, AffordancePlanConfig{});
  EXPECT_EQ(wide.reason, hal::ExploreReason::kTargetUnreachable);
  // A ring target 0.12 m off along the face: the ring finger cannot get there, the others still grasp.
  hal::AffordanceSpec a = box_pair();
  a.fingers[2].position_m[1] += 0.12;
  const AffordancePlan p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  ASSERT_EQ(p.reason, hal::ExploreReason::kNone);
  EXPECT_NE(p.dropped, 0);
  int used = 0;
  for (bool u : p.used) used += u ? 1 : 0;
  EXPECT_EQ(used, 3);
  EXPECT_TRUE(p.used[kThumb]);
}

TEST(AffordancePlan, BadInputIsRejectedWithTheReason) {
  const HandKinematics hk;
  hal::AffordanceSpec none = box_pair();
  for (auto& t : none.fingers) t.used = false;
  EXPECT_EQ(plan_affordance(none, hand_down(), tips_now(), hk, {}).reason,
            hal::ExploreReason::kNoFingerAssigned);
  hal::AffordanceSpec nan = box_pair();
  nan.fingers[3].position_m[0] = std::nan("");
  EXPECT_EQ(plan_affordance(nan, hand_down(), tips_now(), hk, {}).reason, hal::ExploreReason::kInvalidInput);
  hal::AffordanceSpec zero = box_pair();
  zero.approach = {0.0, 0.0, 0.0};
  EXPECT_EQ(plan_affordance(zero, hand_down(), tips_now(), hk, {}).reason, hal::ExploreReason::kInvalidInput);
}

TEST(AffordancePlan, AllocationFreeAndBounded) {
  const HandKinematics hk;
  const hal::AffordanceSpec a = box_pair();
  AffordancePlan p;
  const auto t0 = std::chrono::steady_clock::now();
  {
    test::AllocGuard guard;
    for (int i = 0; i < 10; ++i) p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
    EXPECT_EQ(guard.allocations(), 0u);
  }
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / 10.0;
  std::printf("plan_affordance: %.0f us per plan\n", us);
  EXPECT_EQ(p.reason, hal::ExploreReason::kNone);
}

TEST(AffordancePlanner, SteppedSearchGivesTheOneShotPlanWithinItsBound) {
  const HandKinematics hk;
  const hal::AffordanceSpec a = box_pair();
  const AffordancePlan once = plan_affordance(a, hand_down(), tips_now(), hk, {});
  ASSERT_EQ(once.reason, hal::ExploreReason::kNone);
  AffordancePlanner planner;
  double worst_us = 0.0;
  int calls = 0;
  {
    test::AllocGuard guard;
    ASSERT_EQ(planner.begin(a, hand_down(), tips_now(), hk, {}), hal::ExploreReason::kNone);
    EXPECT_FALSE(planner.done());
    bool done = false;
    while (!done && calls < 1000) {
      const auto t0 = std::chrono::steady_clock::now();
      done = planner.step(6);
      worst_us = std::fmax(
          worst_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      ++calls;
    }
    EXPECT_EQ(guard.allocations(), 0u);
  }
  std::printf("planner: %d calls of step(6), worst %.0f us\n", calls, worst_us);
  EXPECT_TRUE(planner.done());
  EXPECT_EQ(planner.evaluated(), kPlanMaxCandidates);
  EXPECT_EQ(calls, (kPlanMaxCandidates + 5) / 6);
  const AffordancePlan& p = planner.plan();
  EXPECT_EQ(p.reason, hal::ExploreReason::kNone);
  EXPECT_LT((p.palm_position_m - once.palm_position_m).norm(), 1e-12);
  EXPECT_LT((p.centre_in_palm_m - once.centre_in_palm_m).norm(), 1e-12);
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    EXPECT_EQ(p.used[f], once.used[f]);
    EXPECT_LT((p.touch_palm[f] - once.touch_palm[f]).norm(), 1e-12);
  }
  // More steps after the end change nothing.
  EXPECT_TRUE(planner.step(6));
  EXPECT_EQ(planner.evaluated(), kPlanMaxCandidates);
  // The grasp centre sits near the preferred palm distance (not the nearest reachable one).
  EXPECT_GT(p.centre_in_palm_m.x(), 0.06);
}

TEST(AffordancePlanner, ThumblessPlanIsOneStepAndBadInputEndsAtBegin) {
  const HandKinematics hk;
  hal::AffordanceSpec a = box_pair();
  a.fingers[3].used = false;
  AffordancePlanner planner;
  ASSERT_EQ(planner.begin(a, hand_down(), tips_now(), hk, {}), hal::ExploreReason::kNone);
  EXPECT_TRUE(planner.step(1));
  EXPECT_EQ(planner.evaluated(), 1);
  EXPECT_FALSE(planner.plan().opposition);
  hal::AffordanceSpec nan = box_pair();
  nan.fingers[1].position_m[2] = std::nan("");
  EXPECT_EQ(planner.begin(nan, hand_down(), tips_now(), hk, {}), hal::ExploreReason::kInvalidInput);
  EXPECT_TRUE(planner.done());
  EXPECT_EQ(planner.plan().reason, hal::ExploreReason::kInvalidInput);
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
    params.arm_enabled = true;
    exec.configure(params, ctl.vmc().hand());
  }
  void kin() { ctl.vmc().kinematics(in.arm_q, in.hand_q, &k); }
  // One 3 ms tick; true while the execution goes on.
  bool tick() {
    kin();
    ControllerStepOptions o;
    std::array<bool, kHandFingers> touching{};
    const ExecutionTransition t = exec.step(hal::ExplorePhase::kApproach, now, to_seconds(now - seconds(1)),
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
  ExploreParams params{};
  PotentialFieldController ctl;
  PotentialFieldControllerInputs in;
  PotentialFieldControllerOutputs out;
  RcpKinematics k;
  AffordanceExecution exec;
  bool have = false;
  TimeNs now = seconds(1);
};

TEST(AffordanceExecution, RiseAndReshapeReturnTheHandToItsStartShapeBeforePlanning) {
  static IdealRig rig;
  const HandJointVec start = rig.in.hand_q;
  rig.exec.set_start_shape(start);
  // Exploration bent the fingers: 0.5 rad off on some joints.
  for (int f = 0; f < kHandFingers; ++f) rig.in.hand_q(4 * f + 2) += (f % 2 == 0 ? 0.5 : -0.4);
  rig.kin();
  const double z0 = rig.k.position[kRcpTcp].z();
  // The pair under the TCP, 0.15 m down.
  hal::AffordanceSpec a = box_pair();
  const Vec3 below = rig.k.position[kRcpTcp] - Vec3(0.49, 0.09, 0.04) - Vec3(0, 0, 0.15);
  for (hal::FingerTarget& t : a.fingers)
    t.position_m = h(Vec3(Vec3(t.position_m[0], t.position_m[1], t.position_m[2]) + below));
  ASSERT_EQ(rig.exec.start(a, rig.k.palm, rig.k.position), hal::ExploreReason::kNone);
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
  EXPECT_NEAR(top - z0, rig.params.reshape_rise_m, 0.012);
  EXPECT_GE(rig.exec.reshape_error_rad(), 0.0);
  EXPECT_LE(rig.exec.reshape_error_rad(), rig.params.reshape_tolerance_rad);
  EXPECT_LE((rig.in.hand_q - start).cwiseAbs().maxCoeff(), rig.params.reshape_tolerance_rad + 0.02);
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
  ASSERT_EQ(plain.exec.start(a, plain.k.palm, plain.k.position), hal::ExploreReason::kNone);
  EXPECT_EQ(plain.exec.approach_stage(), ApproachStage::kPlan);
  EXPECT_LT(plain.exec.reshape_error_rad(), 0.0);
  // Thumb + one finger: index and ring join on the middle's face, 30 mm either side across the approach.
  hal::AffordanceSpec pinch = a;
  pinch.fingers[0].used = false;
  pinch.fingers[2].used = false;
  static IdealRig two;
  two.kin();
  ASSERT_EQ(two.exec.start(pinch, two.k.palm, two.k.position), hal::ExploreReason::kNone);
  const auto& fs = two.exec.affordance().fingers;
  const Vec3 mid(fs[1].position_m[0], fs[1].position_m[1], fs[1].position_m[2]);
  for (std::size_t f : {std::size_t{0}, std::size_t{2}}) {
    ASSERT_TRUE(fs[f].used) << f;
    const Vec3 d = Vec3(fs[f].position_m[0], fs[f].position_m[1], fs[f].position_m[2]) - mid;
    EXPECT_NEAR(d.norm(), 0.03, 1e-9) << f;
    EXPECT_NEAR(std::abs(d.y()), 0.03, 1e-9) << f;  // approach -z, grasp axis +-x: across is y
  }
}

}  // namespace
}  // namespace gk::fw
