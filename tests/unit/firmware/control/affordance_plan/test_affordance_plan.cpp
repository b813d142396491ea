// Grasp plan of an affordance (firmware/control/affordance_plan.hpp): finger IK, the opposition frame,
// reachability (dropped fingers, unreachable thumb) and bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "firmware/control/affordance_plan.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/affordance_fixture.hpp"

namespace gk::fw {
namespace {

using testing::box_pair;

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
  const Affordance a = box_pair();
  const AffordancePlan p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  ASSERT_EQ(p.reason, AffordanceReason::kNone);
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
  EXPECT_GT(p.palm_position_m.z(), a.target_m[1].z() + 0.03);
  EXPECT_GT(p.centre_in_palm_m.x(), 0.02);
  std::printf("box pair: centre in palm %.3f %.3f %.3f, residuals %.4f %.4f %.4f %.4f, used %d%d%d%d\n",
              p.centre_in_palm_m.x(), p.centre_in_palm_m.y(), p.centre_in_palm_m.z(), p.residual_m[0],
              p.residual_m[1], p.residual_m[2], p.residual_m[3], p.used[0], p.used[1], p.used[2], p.used[3]);
}

TEST(AffordancePlan, FingerTargetsAreReorderedByPalmY) {
  const HandKinematics hk;
  Affordance a = box_pair();
  const AffordancePlan ref = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  std::swap(a.target_m[0], a.target_m[2]);  // index and ring targets mirrored
  const AffordancePlan p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  ASSERT_EQ(p.reason, AffordanceReason::kNone);
  for (std::size_t f = 0; f < 3; ++f) EXPECT_LT((p.target_m[f] - ref.target_m[f]).norm(), 1e-12) << f;
  EXPECT_GT((p.palm_rotation.transpose() * p.target_m[0]).y(),
            (p.palm_rotation.transpose() * p.target_m[2]).y());
}

TEST(AffordancePlan, UnreachableThumbIsRejectedAndFarFingersAreDropped) {
  const HandKinematics hk;
  // 0.30 m between the faces: beyond the hand.
  const AffordancePlan wide =
      plan_affordance(box_pair(0.30), hand_down(), tips_now(), hk, AffordancePlanConfig{});
  EXPECT_EQ(wide.reason, AffordanceReason::kTargetUnreachable);
  // A ring target 0.12 m off along the face: the ring finger cannot get there, the others still grasp.
  Affordance a = box_pair();
  a.target_m[2].y() += 0.12;
  const AffordancePlan p = plan_affordance(a, hand_down(), tips_now(), hk, AffordancePlanConfig{});
  ASSERT_EQ(p.reason, AffordanceReason::kNone);
  EXPECT_NE(p.dropped, 0);
  int used = 0;
  for (bool u : p.used) used += u ? 1 : 0;
  EXPECT_EQ(used, 3);
  EXPECT_TRUE(p.used[kThumb]);
}

TEST(AffordancePlan, BadInputIsRejectedWithTheReason) {
  const HandKinematics hk;
  Affordance none = box_pair();
  none.used = {};
  EXPECT_EQ(plan_affordance(none, hand_down(), tips_now(), hk, {}).reason,
            AffordanceReason::kNoFingerAssigned);
  Affordance nan = box_pair();
  nan.target_m[3].x() = std::nan("");
  EXPECT_EQ(plan_affordance(nan, hand_down(), tips_now(), hk, {}).reason, AffordanceReason::kInvalidInput);
  Affordance zero = box_pair();
  zero.approach = Vec3::Zero();
  EXPECT_EQ(plan_affordance(zero, hand_down(), tips_now(), hk, {}).reason, AffordanceReason::kInvalidInput);
}

TEST(AffordancePlan, AllocationFreeAndBounded) {
  const HandKinematics hk;
  const Affordance a = box_pair();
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
  EXPECT_EQ(p.reason, AffordanceReason::kNone);
}

TEST(AffordancePlanner, SteppedSearchGivesTheOneShotPlanWithinItsBound) {
  const HandKinematics hk;
  const Affordance a = box_pair();
  const AffordancePlan once = plan_affordance(a, hand_down(), tips_now(), hk, {});
  ASSERT_EQ(once.reason, AffordanceReason::kNone);
  AffordancePlanner planner;
  double worst_us = 0.0;
  int calls = 0;
  {
    test::AllocGuard guard;
    ASSERT_EQ(planner.begin(a, hand_down(), tips_now(), hk, {}), AffordanceReason::kNone);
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
  EXPECT_EQ(p.reason, AffordanceReason::kNone);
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
  Affordance a = box_pair();
  a.used[3] = false;
  AffordancePlanner planner;
  ASSERT_EQ(planner.begin(a, hand_down(), tips_now(), hk, {}), AffordanceReason::kNone);
  EXPECT_TRUE(planner.step(1));
  EXPECT_EQ(planner.evaluated(), 1);
  EXPECT_FALSE(planner.plan().opposition);
  Affordance nan = box_pair();
  nan.target_m[1].z() = std::nan("");
  EXPECT_EQ(planner.begin(nan, hand_down(), tips_now(), hk, {}), AffordanceReason::kInvalidInput);
  EXPECT_TRUE(planner.done());
  EXPECT_EQ(planner.plan().reason, AffordanceReason::kInvalidInput);
}

}  // namespace
}  // namespace gk::fw
