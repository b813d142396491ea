#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "firmware/control/arm_kinematics.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class ArmKinematicsTest : public testing::GuardedTest {};

constexpr double kPi = 3.14159265358979323846;

// Small deterministic generator (no <random> state surprises across platforms).
struct Lcg {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};

JointVec random_q(Lcg& rng) {
  JointVec q;
  for (int i = 0; i < kNumJoints; ++i) q(i) = rng.uniform(-kPi, kPi);
  return q;
}

TEST_F(ArmKinematicsTest, Ur5ZeroPoseMatchesPublishedFlangePosition) {
  const ArmKinematics k;
  const Mat4 t = k.forward(JointVec::Zero());
  // UR5 at all-zero joints: flange at (a2 + a3, -(d4 + d6), d1 - d5).
  EXPECT_NEAR(t(0, 3), -0.81725, 1e-9);
  EXPECT_NEAR(t(1, 3), -0.19145, 1e-9);
  EXPECT_NEAR(t(2, 3), -0.005491, 1e-9);
}

TEST_F(ArmKinematicsTest, HomePosePointsToolDown) {
  const ArmKinematics k;
  JointVec q;
  q << 0, -kPi / 2, 0, -kPi / 2, 0, 0;  // upright arm
  const Mat4 t = k.forward(q);
  EXPECT_NEAR(t(2, 3), 0.089159 + 0.425 + 0.39225 + 0.09465, 1e-9);
  EXPECT_NEAR(t(0, 3), 0.0, 1e-9);
  EXPECT_NEAR(t(1, 3), -(0.10915 + 0.0823), 1e-9);
}

TEST_F(ArmKinematicsTest, ToolOffsetMovesTcpAlongFlangeAxis) {
  ArmKinematicsConfig c = ArmKinematicsConfig::ur5();
  c.tool(2, 3) = 0.15;
  ArmKinematics with_tool;
  ASSERT_EQ(with_tool.configure(c), Status::kOk);
  const ArmKinematics bare;
  Lcg rng;
  for (int n = 0; n < 50; ++n) {
    const JointVec q = random_q(rng);
    const Mat4 f = bare.forward(q);
    const Mat4 t = with_tool.forward(q);
    const Vec3 expected = f.topRightCorner<3, 1>() + 0.15 * f.block<3, 1>(0, 2);
    EXPECT_LT((t.topRightCorner<3, 1>() - expected).norm(), 1e-12);
  }
}

TEST_F(ArmKinematicsTest, CalibrationErrorChangesTheModel) {
  ArmKinematicsConfig plant = ArmKinematicsConfig::ur5();
  plant.dh[1].a_m += 0.002;              // 2 mm upper-arm length error
  plant.dh[2].theta_offset_rad = 0.003;  // 3 mrad elbow zero offset
  const ArmKinematics nominal;
  const ArmKinematics real(plant);
  JointVec q;
  q << 0.3, -1.2, 1.4, -1.7, -1.57, 0.2;
  const double d =
      (nominal.forward(q).topRightCorner<3, 1>() - real.forward(q).topRightCorner<3, 1>()).norm();
  EXPECT_GT(d, 1e-3);
  EXPECT_LT(d, 1e-2);
}

TEST_F(ArmKinematicsTest, RejectsNonRigidToolAndNaN) {
  ArmKinematics k;
  ArmKinematicsConfig c = ArmKinematicsConfig::ur5();
  c.tool(0, 0) = 2.0;
  EXPECT_EQ(k.configure(c), Status::kInvalid);
  c = ArmKinematicsConfig::ur5();
  c.dh[3].d_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(k.configure(c), Status::kInvalid);
  // The old config stays.
  EXPECT_NEAR(k.forward(JointVec::Zero())(0, 3), -0.81725, 1e-9);
}

// The geometric Jacobian matches central differences of the forward kinematics, linear and angular rows.
TEST_F(ArmKinematicsTest, JacobianMatchesFiniteDifferences) {
  ArmKinematicsConfig c = ArmKinematicsConfig::ur5();
  c.tool(1, 3) = 0.02;
  c.tool(2, 3) = 0.12;
  const ArmKinematics k(c);
  Lcg rng;
  constexpr double h = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const JointVec q = random_q(rng);
    const Mat6 j = k.jacobian(q);
    for (int i = 0; i < kNumJoints; ++i) {
      JointVec qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Pose pp = k.forward_pose(qp), pm = k.forward_pose(qm);
      const Vec3 v = (pp.position - pm.position) / (2 * h);
      const Vec3 w = rotation_vector(pp.orientation * pm.orientation.conjugate()) / (2 * h);
      EXPECT_LT((j.block<3, 1>(0, i) - v).norm(), 1e-6) << "joint " << i;
      EXPECT_LT((j.block<3, 1>(3, i) - w).norm(), 1e-6) << "joint " << i;
    }
  }
}

TEST_F(ArmKinematicsTest, ForwardAndJacobianAgreeWithSeparateCallsWithoutAllocating) {
  const ArmKinematics k;
  Lcg rng;
  std::array<JointVec, 64> qs;
  for (auto& q : qs) q = random_q(rng);
  double worst = 0.0;
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int rep = 0; rep < 200; ++rep) {
      for (const JointVec& q : qs) {
        Mat4 t;
        Mat6 j;
        k.forward_and_jacobian(q, &t, &j);
        worst = std::max(worst, (t - k.forward(q)).cwiseAbs().maxCoeff());
        worst = std::max(worst, (j - k.jacobian(q)).cwiseAbs().maxCoeff());
      }
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace gk::fw
