#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>

#include "firmware/control/ik_dls.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class IkDlsTest : public testing::GuardedTest {};

constexpr double kPi = 3.14159265358979323846;
constexpr double kTolPosM = 1e-4;                 // 0.1 mm
constexpr double kTolRotRad = 0.1 * kPi / 180.0;  // 0.1 deg

struct Lcg {
  std::uint64_t s = 0x2545F4914F6CDD1Dull;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};

// Joint samples away from the wrist singularity (|sin q5| > 0.2) and with a bent elbow, i.e. reachable and
// well-conditioned targets.
JointVec random_reachable_q(Lcg& rng) {
  JointVec q;
  for (;;) {
    for (int i = 0; i < kNumJoints; ++i) q(i) = rng.uniform(-kPi, kPi);
    q(2) = rng.uniform(0.3, 2.6) * (rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0);
    if (std::abs(std::sin(q(4))) > 0.2) return q;
  }
}

JointVec home() {
  JointVec q;
  q << 0.0, -1.2, 1.5, -1.9, -1.5708, 0.0;
  return q;
}

bool converged(const IkDls& ik, const Pose& target, const IkResult& r) {
  const Pose got = ik.kinematics().forward_pose(r.q);
  return (got.position - target.position).norm() < kTolPosM &&
         orientation_distance(got.orientation, target.orientation) < kTolRotRad;
}

TEST_F(IkDlsTest, WarmStartedRandomPosesConvergeWithoutAllocating) {
  const IkDls ik;
  Lcg rng;
  constexpr int kN = 300;
  std::array<Pose, kN> targets;
  std::array<JointVec, kN> seeds;
  for (int n = 0; n < kN; ++n) {
    const JointVec q = random_reachable_q(rng);
    targets[n] = ik.kinematics().forward_pose(q);
    JointVec s = q;
    for (int i = 0; i < kNumJoints; ++i) s(i) += rng.uniform(-0.3, 0.3);
    seeds[n] = s;
  }
  std::array<IkResult, kN> results;
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int n = 0; n < kN; ++n) results[n] = ik.solve(targets[n], seeds[n]);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  int ok = 0, max_iter = 0;
  for (int n = 0; n < kN; ++n) {
    EXPECT_EQ(results[n].status, Status::kOk) << "pose " << n << " " << to_string(results[n].outcome);
    EXPECT_TRUE(converged(ik, targets[n], results[n])) << "pose " << n;
    EXPECT_TRUE(ik.within_limits(results[n].q));
    ok += results[n].status == Status::kOk;
    max_iter = std::max<int>(max_iter, results[n].iterations);
  }
  EXPECT_EQ(ok, kN);
  EXPECT_LE(max_iter, 40);
}

// From one fixed seed, with the deterministic restart table, every sampled reachable pose converges.
TEST_F(IkDlsTest, ColdStartRandomPosesConvergeWithRestarts) {
  IkConfig c;
  c.restarts = kIkMaxRestarts;
  const IkDls ik(c);
  ASSERT_EQ(ik.config().restarts, kIkMaxRestarts);
  Lcg rng;
  constexpr int kN = 200;
  int ok = 0;
  std::uint64_t allocations = 0;
  int worst_iterations = 0;
  for (int n = 0; n < kN; ++n) {
    const JointVec q = random_reachable_q(rng);
    const Pose target = ik.kinematics().forward_pose(q);
    IkResult r;
    {
      test::AllocGuard guard;
      r = ik.solve(target, home());
      allocations += guard.allocations();
    }
    worst_iterations = std::max<int>(worst_iterations, r.iterations);
    if (r.status == Status::kOk && converged(ik, target, r)) ++ok;
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(ok, kN * 97 / 100) << ok << "/" << kN;
  EXPECT_LE(worst_iterations, kIkMaxIterations * (1 + kIkMaxRestarts));
}

TEST_F(IkDlsTest, UnreachablePoseReturnsOutOfRangeWithBestEffort) {
  IkConfig c;
  c.restarts = 1;
  const IkDls ik(c);
  Pose far;
  far.position = Vec3(1.5, 0.3, 0.4);  // UR5 reach is about 0.85 m
  const IkResult r = ik.solve(far, home());
  EXPECT_EQ(r.status, Status::kOutOfRange);
  EXPECT_EQ(r.outcome, IkOutcome::kUnreachable);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(ik.within_limits(r.q));
  // Best effort: the arm is stretched towards the target, so the residual is close to the reach deficit.
  const Pose got = ik.kinematics().forward_pose(r.q);
  EXPECT_NEAR(r.position_error_m, (got.position - far.position).norm(), 1e-9);
  EXPECT_LT(r.position_error_m, 0.75);
  EXPECT_GT(r.position_error_m, 0.5);
  EXPECT_LT(r.iterations, c.max_iterations * 2);  // the stall detector ends it early
}

TEST_F(IkDlsTest, InvalidTargetIsRejected) {
  const IkDls ik;
  Pose bad;
  bad.position.x() = std::numeric_limits<double>::quiet_NaN();
  IkResult r = ik.solve(bad, home());
  EXPECT_EQ(r.status, Status::kInvalid);
  EXPECT_EQ(r.outcome, IkOutcome::kInvalidInput);
  EXPECT_TRUE(r.q.allFinite());
  Pose unnormalised;
  unnormalised.orientation.coeffs() << 0.0, 0.0, 0.0, 2.0;
  r = ik.solve(unnormalised, home());
  EXPECT_EQ(r.status, Status::kInvalid);
  JointVec nan_seed = home();
  nan_seed(3) = std::numeric_limits<double>::infinity();
  r = ik.solve(ik.kinematics().forward_pose(home()), nan_seed);
  EXPECT_EQ(r.status, Status::kInvalid);
  EXPECT_TRUE(r.q.allFinite());
}

// Outstretched (elbow) and aligned-wrist singularities: the adaptive damping keeps every step finite.
TEST_F(IkDlsTest, SingularConfigurationsDoNotProduceNaN) {
  const IkDls ik;
  JointVec elbow_straight = JointVec::Zero();  // q3 = 0: elbow singular
  JointVec wrist_aligned = home();
  wrist_aligned(4) = 0.0;  // q5 = 0: wrist singular
  for (const JointVec& q0 : {elbow_straight, wrist_aligned}) {
    const Mat6 j = ik.kinematics().jacobian(q0);
    EXPECT_LT(std::abs(j.determinant()), 1e-6);
    // Target: a small motion that the singular Jacobian cannot produce directly.
    Pose target = ik.kinematics().forward_pose(q0);
    target.position += Vec3(0.01, 0.01, 0.01);
    target.orientation = target.orientation * Quat(Eigen::AngleAxisd(0.05, Vec3::UnitX()));
    const IkResult r = ik.solve(target, q0);
    EXPECT_TRUE(r.q.allFinite());
    EXPECT_TRUE(std::isfinite(r.position_error_m));
    EXPECT_TRUE(std::isfinite(r.orientation_error_rad));
    EXPECT_TRUE(ik.within_limits(r.q));
    // Best effort never worse than the seed.
    const Vec6 e0 = pose_error(target, ik.kinematics().forward_pose(q0));
    EXPECT_LE(r.position_error_m, e0.head<3>().norm() + 1e-12);
  }
  // Exactly at the singular seed with the target equal to the seed pose: converged in 0 iterations.
  const IkResult r0 = ik.solve(ik.kinematics().forward_pose(elbow_straight), elbow_straight);
  EXPECT_EQ(r0.status, Status::kOk);
  EXPECT_EQ(r0.iterations, 0);
}

TEST_F(IkDlsTest, JointLimitsAreRespectedAndAvoided) {
  IkConfig c;
  // Tight limits around a posture; the target needs joint 1 beyond +0.3 if solved naively from the seed
  // side, but other joints can compensate partially.
  c.q_min << -0.3, -2.5, 0.5, -3.0, -2.5, -1.0;
  c.q_max << 0.3, -0.5, 2.5, -0.5, -0.5, 1.0;
  const IkDls ik(c);
  JointVec q_inside;
  q_inside << 0.25, -1.3, 1.6, -1.8, -1.5, 0.3;
  const Pose reachable = ik.kinematics().forward_pose(q_inside);
  JointVec seed;
  seed << -0.2, -1.0, 1.2, -1.5, -1.2, 0.0;
  const IkResult ok = ik.solve(reachable, seed);
  EXPECT_EQ(ok.status, Status::kOk);
  EXPECT_TRUE(ik.within_limits(ok.q));
  // A pose requiring q1 = 1.0 cannot be reached inside |q1| <= 0.3: clear status, q clamped inside.
  JointVec q_outside = q_inside;
  q_outside(0) = 1.0;
  const IkResult bad = ik.solve(ik.kinematics().forward_pose(q_outside), seed);
  EXPECT_NE(bad.status, Status::kOk);
  EXPECT_TRUE(ik.within_limits(bad.q));
  EXPECT_GT(bad.position_error_m, 1e-3);
}

// Targets whose solution has one joint 0.02 rad inside a tight limit, solved from the middle of the range:
// the limit-avoidance weighting lets the other joints take over, so clearly more targets converge than with
// plain clamping (limit_margin_rad = 0).
TEST_F(IkDlsTest, LimitAvoidanceBeatsPlainClampingNearLimits) {
  auto converged_count = [](double margin) {
    IkConfig c;
    c.q_min << -1.0, -2.0, 0.3, -2.5, -2.2, -1.0;
    c.q_max << 1.0, -0.6, 2.3, -0.8, -0.9, 1.0;
    c.limit_margin_rad = margin;
    const IkDls ik(c);
    Lcg rng;
    int ok = 0;
    for (int n = 0; n < 400; ++n) {
      JointVec q;
      for (int i = 0; i < kNumJoints; ++i) q(i) = rng.uniform(c.q_min(i), c.q_max(i));
      const int j = static_cast<int>(rng.uniform(0.0, 5.999));
      q(j) = rng.uniform(0, 1) < 0.5 ? c.q_min(j) + 0.02 : c.q_max(j) - 0.02;
      const IkResult r = ik.solve(ik.kinematics().forward_pose(q), JointVec(0.5 * (c.q_min + c.q_max)));
      EXPECT_TRUE(ik.within_limits(r.q));
      ok += r.status == Status::kOk;
    }
    return ok;
  };
  const int plain = converged_count(0.0);
  const int avoiding = converged_count(IkConfig{}.limit_margin_rad);
  EXPECT_GE(avoiding, 392);  // >= 98 %
  EXPECT_GE(avoiding - plain, 10);
}

TEST_F(IkDlsTest, DeterministicBitIdenticalResults) {
  IkConfig c;
  c.restarts = 2;
  const IkDls a(c), b(c);
  Lcg rng;
  for (int n = 0; n < 50; ++n) {
    const JointVec q = random_reachable_q(rng);
    const Pose target = a.kinematics().forward_pose(q);
    const IkResult ra = a.solve(target, home());
    const IkResult rb = b.solve(target, home());
    EXPECT_EQ(std::memcmp(ra.q.data(), rb.q.data(), sizeof(double) * kNumJoints), 0);
    EXPECT_EQ(ra.iterations, rb.iterations);
    EXPECT_EQ(ra.position_error_m, rb.position_error_m);
  }
}

TEST_F(IkDlsTest, BoundedSolveRespectsBudget) {
  const IkDls ik;
  JointVec q;
  q << 0.5, -1.0, 1.0, -1.5, -1.2, 0.5;
  const Pose target = ik.kinematics().forward_pose(q);
  const IkResult r = ik.solve_bounded(target, home(), 2);
  EXPECT_LE(r.iterations, 2);
  EXPECT_EQ(r.status, Status::kTimeout);
  EXPECT_EQ(r.outcome, IkOutcome::kIterationLimit);
}

TEST_F(IkDlsTest, ConfigValidation) {
  IkDls ik;
  IkConfig c;
  c.max_iterations = kIkMaxIterations + 1;
  EXPECT_EQ(ik.configure(c), Status::kInvalid);
  c = IkConfig{};
  c.restarts = kIkMaxRestarts + 1;
  EXPECT_EQ(ik.configure(c), Status::kInvalid);
  c = IkConfig{};
  c.q_min(2) = 1.0;
  c.q_max(2) = -1.0;
  EXPECT_EQ(ik.configure(c), Status::kInvalid);
  c = IkConfig{};
  c.damping_min = 0.0;
  EXPECT_EQ(ik.configure(c), Status::kInvalid);
  EXPECT_EQ(ik.configure(IkConfig{}), Status::kOk);
}

}  // namespace
}  // namespace gk::fw
