// Allegro hand kinematics: the firmware's copy of the numbers matches the plant's, zero-pose fingertips,
// Jacobians vs finite differences, pad contact mapping, config checks.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/hand_kinematics.hpp"
#include "sim/plant/allegro_data.hpp"  // tests may read the plant's constants (header-only)
#include "tests/unit/firmware/control/potential_field/guard_fixture.hpp"

namespace gk::fw {
namespace {

class HandKinematicsTest : public pftest::Guarded {};

FingerJointVec random_q(pftest::Lcg& rng, const HandKinematicsConfig& c, int f) {
  FingerJointVec q;
  for (int j = 0; j < kHandJointsPerFinger; ++j) {
    const HandJointRow& r = c.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)];
    q(j) = rng.uniform(r.lower_rad, r.upper_rad);
  }
  return q;
}

TEST_F(HandKinematicsTest, FirmwareCopyMatchesThePlantsAllegroData) {
  const HandKinematicsConfig c = HandKinematicsConfig::allegro_right();
  EXPECT_DOUBLE_EQ(c.fingertip_radius_m, sim::allegro::kFingertipRadius);
  for (int f = 0; f < kHandFingers; ++f) {
    const auto fs = static_cast<std::size_t>(f);
    EXPECT_DOUBLE_EQ(c.tip_offset_m[fs], sim::allegro::kTipOffset[fs]);
    for (int j = 0; j < kHandJointsPerFinger; ++j) {
      const auto js = static_cast<std::size_t>(j);
      const HandJointRow& a = c.joints[fs][js];
      const sim::allegro::JointRow& b = sim::allegro::kFingerJoints[fs][js];
      for (int k = 0; k < 3; ++k) {
        const auto ks = static_cast<std::size_t>(k);
        EXPECT_DOUBLE_EQ(a.origin_xyz(k), b.origin_xyz[ks]) << f << "/" << j;
        EXPECT_DOUBLE_EQ(a.origin_rpy(k), b.origin_rpy[ks]) << f << "/" << j;
        EXPECT_DOUBLE_EQ(a.axis(k), b.axis[ks]) << f << "/" << j;
      }
      EXPECT_DOUBLE_EQ(a.lower_rad, b.lower);
      EXPECT_DOUBLE_EQ(a.upper_rad, b.upper);
    }
  }
  // The TCP convention of the plant: on the palm's inner face.
  EXPECT_NEAR(-c.tcp_to_palm(0, 3), sim::allegro::kPalmBoxCenter[0] + sim::allegro::kPalmBoxSize[0] / 2,
              1e-12);
  EXPECT_NEAR(allegro_flange_to_tcp(0.0333)(2, 3), 0.0333 + sim::allegro::kPalmHeight, 1e-12);
}

TEST_F(HandKinematicsTest, StraightMiddleFingerPointsAlongPalmZ) {
  const HandKinematics k;
  const Vec3 p = k.fingertip_position(1, FingerJointVec::Zero());
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 0.0007 + 0.0164 + 0.054 + 0.0384 + 0.0267, 1e-12);
  // Index at +y, ring at -y, tilted outwards by their 5 degree base roll.
  const Vec3 index = k.fingertip_position(0, FingerJointVec::Zero());
  const Vec3 ring = k.fingertip_position(2, FingerJointVec::Zero());
  EXPECT_GT(index.y(), 0.0435);
  EXPECT_LT(ring.y(), -0.0435);
  EXPECT_NEAR(index.y(), -ring.y(), 1e-12);
  // Flexion moves the tip towards +x (the palm side).
  FingerJointVec q = FingerJointVec::Zero();
  q(1) = 0.5;
  EXPECT_GT(k.fingertip_position(1, q).x(), 0.05);
  // The thumb sits on the palm side, below the finger bases.
  const Vec3 thumb = k.fingertip_position(kThumb, FingerJointVec::Zero());
  EXPECT_LT(thumb.z(), 0.0);
}

TEST_F(HandKinematicsTest, JacobianMatchesFiniteDifferences) {
  const HandKinematics k;
  pftest::Lcg rng;
  const double h = 1e-7;
  for (int f = 0; f < kHandFingers; ++f) {
    for (int trial = 0; trial < 20; ++trial) {
      const FingerJointVec q = random_q(rng, k.config(), f);
      const FingertipKinematics tk = k.fingertip(f, q);
      for (int j = 0; j < kHandJointsPerFinger; ++j) {
        FingerJointVec qp = q, qm = q;
        qp(j) += h;
        qm(j) -= h;
        const Vec3 fd = (k.fingertip_position(f, qp) - k.fingertip_position(f, qm)) / (2 * h);
        EXPECT_LT((tk.jacobian.col(j) - fd).norm(), 1e-7) << "finger " << f << " joint " << j;
      }
      EXPECT_LT((tk.frame.block<3, 1>(0, 3) - k.fingertip_position(f, q)).norm(), 1e-15);
      EXPECT_TRUE((tk.frame.block<3, 3>(0, 0) * tk.frame.block<3, 3>(0, 0).transpose()).isIdentity(1e-12));
    }
  }
}

TEST_F(HandKinematicsTest, ForwardFillsAllFingersFromTheSixteenJointVector) {
  const HandKinematics k;
  pftest::Lcg rng;
  HandJointVec q;
  for (int i = 0; i < kHandJoints; ++i) q(i) = rng.uniform(0.0, 0.4);
  HandKinematicsResult r;
  k.forward(q, &r);
  for (int f = 0; f < kHandFingers; ++f) {
    const Vec3 p = k.fingertip_position(f, q.segment<4>(4 * f));
    EXPECT_LT((r.tips[static_cast<std::size_t>(f)].frame.block<3, 1>(0, 3) - p).norm(), 1e-15);
  }
}

TEST_F(HandKinematicsTest, PadContactLiesOnTheFingertipSphere) {
  const HandKinematics k;
  FingerJointVec q;
  q << 0.1, 0.4, 0.3, 0.2;
  const Mat4 t = k.fingertip_frame(0, q);
  const Vec3 c = t.block<3, 1>(0, 3);
  const Vec3 x = t.block<3, 1>(0, 0), y = t.block<3, 1>(0, 1), z = t.block<3, 1>(0, 2);
  const double r = k.config().fingertip_radius_m;
  const PadContact centre = k.pad_contact(t, 0.0, 0.0);
  EXPECT_LT((centre.point - (c + r * x)).norm(), 1e-12);
  EXPECT_LT((centre.normal + x).norm(), 1e-12);
  // u towards the tip, v along -y; always on the sphere, normal pointing back to the centre.
  const PadContact u = k.pad_contact(t, 0.005, 0.0);
  EXPECT_GT((u.point - centre.point).dot(z), 0.004);
  const PadContact v = k.pad_contact(t, 0.0, 0.005);
  EXPECT_GT((v.point - centre.point).dot(-y), 0.004);
  for (const PadContact& p : {u, v, k.pad_contact(t, -0.007, 0.006)}) {
    EXPECT_NEAR((p.point - c).norm(), r, 1e-12);
    EXPECT_LT((p.normal - (c - p.point) / r).norm(), 1e-12);
  }
}

TEST_F(HandKinematicsTest, LimitsAndConfigChecks) {
  HandKinematics k;
  const HandJointVec lo = k.lower_limits(), hi = k.upper_limits();
  EXPECT_DOUBLE_EQ(lo(4 * kThumb), 0.263);
  EXPECT_DOUBLE_EQ(hi(1), 1.61);
  const HandJointVec c = k.clamp_to_limits(HandJointVec::Constant(5.0));
  EXPECT_EQ(c, hi);
  HandKinematicsConfig bad = HandKinematicsConfig::allegro_right();
  bad.joints[1][2].axis = Vec3(0, 2, 0);
  EXPECT_EQ(k.configure(bad), Status::kInvalid);
  bad = HandKinematicsConfig::allegro_right();
  bad.joints[0][0].lower_rad = 1.0;
  bad.joints[0][0].upper_rad = 0.0;
  EXPECT_EQ(k.configure(bad), Status::kInvalid);
  bad = HandKinematicsConfig::allegro_right();
  bad.tcp_to_palm(0, 0) = 2.0;
  EXPECT_EQ(k.configure(bad), Status::kInvalid);
  EXPECT_DOUBLE_EQ(k.config().tcp_to_palm(0, 0), 1.0);  // old config kept
}

}  // namespace
}  // namespace gk::fw
