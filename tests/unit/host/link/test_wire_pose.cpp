// Pins the one world TCP <-> wire flange pose conversion (host/link/wire_pose.hpp): round trips through any
// base and tool transform, known values for the cell's frames, the quaternion convention (unit, w >= 0)
// and directions in the base frame.
#include <gtest/gtest.h>

#include <cmath>

#include "host/link/wire_pose.hpp"

namespace {

using gk::host::link::CommandFrames;
namespace link = gk::host::link;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTcpOffset = 0.1833;  // the cell's PG70 + F/T: flange -> TCP along the tool axis

Eigen::Isometry3d base_pose(double x, double y, double yaw) {
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.translation() = Eigen::Vector3d(x, y, 0.0);
  return b;
}

Eigen::Isometry3d random_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(Eigen::Vector4d::Random()).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d::Random() * 0.5;
  return t;
}

Eigen::Matrix3d rotation(const gk::hal::Pose& p) {
  const auto& q = p.orientation_wxyz;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();  // (w, x, y, z) order
}

TEST(WirePose, RoundTripsWithATurnedAndShiftedBase) {
  CommandFrames f;
  f.base_in_world = base_pose(0.3, -0.2, 0.7);
  f.flange_to_tcp = link::flange_to_tcp_offset(kTcpOffset);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Isometry3d tcp = random_pose();
    const gk::hal::Pose wire = link::to_wire_pose(tcp, f);
    const auto& q = wire.orientation_wxyz;
    EXPECT_GE(q[0], 0.0) << k;
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12) << k;
    EXPECT_TRUE(link::tcp_from_wire_pose(wire, f).isApprox(tcp, 1e-9)) << k;
  }
}

// A tool transform with a rotation and a lateral offset (what a plant's flange -> TCP may be) round trips
// too.
TEST(WirePose, RoundTripsWithAGeneralToolTransform) {
  CommandFrames f;
  f.base_in_world = base_pose(-0.1, 0.4, -2.0);
  f.flange_to_tcp = random_pose();
  for (int k = 0; k < 20; ++k) {
    const Eigen::Isometry3d tcp = random_pose();
    EXPECT_TRUE(link::tcp_from_wire_pose(link::to_wire_pose(tcp, f), f).isApprox(tcp, 1e-9)) << k;
  }
}

TEST(WirePose, IsTheFlangeInTheBaseFrameWithTheTcpOrientation) {
  CommandFrames f;
  f.base_in_world = base_pose(0.1, 0.05, kPi / 2);
  f.flange_to_tcp = link::flange_to_tcp_offset(kTcpOffset);
  // TCP pointing down (z = -Z_world), closing along world x (y = +X_world): the pick-box scenario's grasp.
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.linear().col(0) = Eigen::Vector3d(0, 1, 0);
  tcp.linear().col(1) = Eigen::Vector3d(1, 0, 0);
  tcp.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  tcp.translation() = Eigen::Vector3d(0.5, 0.1, 0.07);
  const gk::hal::Pose wire = link::to_wire_pose(tcp, f);
  // Flange = TCP moved back along the tool axis (up), then in the base frame (base turned +90 deg about z):
  // world (0.5, 0.1, 0.2533) - base (0.1, 0.05, 0) = (0.4, 0.05, 0.2533), rotated by -90 deg.
  EXPECT_NEAR(wire.position_m[0], 0.05, 1e-12);
  EXPECT_NEAR(wire.position_m[1], -0.4, 1e-12);
  EXPECT_NEAR(wire.position_m[2], 0.07 + kTcpOffset, 1e-12);
  const Eigen::Matrix3d R = rotation(wire);
  EXPECT_TRUE((f.base_in_world.linear() * R.col(1)).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12))
      << "y = closing";
  EXPECT_TRUE((f.base_in_world.linear() * R.col(2)).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12))
      << "z = approach";
}

// gripkit grasp: the pose is given in the base frame (identity base), the TCP --tcp-offset along the tool
// axis.
TEST(WirePose, WithTheBaseAsWorldIsTheTcpMovedBackAlongTheToolAxis) {
  CommandFrames f;
  f.flange_to_tcp = link::flange_to_tcp_offset(kTcpOffset);
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.linear() = (Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();  // tool axis straight down
  tcp.translation() = Eigen::Vector3d(0.487, 0.109, 0.075);
  const gk::hal::Pose wire = link::to_wire_pose(tcp, f);
  EXPECT_NEAR(wire.position_m[0], 0.487, 1e-12);
  EXPECT_NEAR(wire.position_m[1], 0.109, 1e-12);
  EXPECT_NEAR(wire.position_m[2], 0.075 + kTcpOffset, 1e-12);
  EXPECT_TRUE(rotation(wire).isApprox(tcp.linear(), 1e-12));
  // Rz(-90) Rx(180) = (w, x, y, z) = (0, 1/sqrt2, -1/sqrt2, 0) up to sign; w >= 0 fixes the sign of x.
  const auto& q = wire.orientation_wxyz;
  EXPECT_NEAR(q[0], 0.0, 1e-12);
  EXPECT_NEAR(std::abs(q[1]), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(q[1], -q[2], 1e-12);
  EXPECT_NEAR(q[3], 0.0, 1e-12);
}

TEST(WirePose, NegativeScalarPartIsFlipped) {
  // A rotation of 270 deg about z is -90 deg: the wire carries (cos 45, 0, 0, -sin 45), never its negative.
  CommandFrames f;
  f.flange_to_tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.linear() = Eigen::AngleAxisd(1.5 * kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto q = link::to_wire_pose(tcp, f).orientation_wxyz;
  EXPECT_NEAR(q[0], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(q[3], -std::sqrt(0.5), 1e-12);
}

TEST(WireDirection, IsAUnitVectorInTheBaseFrame) {
  CommandFrames f;
  f.base_in_world = base_pose(0.3, 0.3, kPi / 2);  // translation must not matter for a direction
  const gk::hal::Vec3 d = link::to_wire_direction(Eigen::Vector3d(2.0, 0.0, 0.0), f);  // world +x, length 2
  EXPECT_NEAR(d[0], 0.0, 1e-12);
  EXPECT_NEAR(d[1], -1.0, 1e-12);  // world +x is base -y when the base is turned +90 deg
  EXPECT_NEAR(d[2], 0.0, 1e-12);
  const gk::hal::Vec3 down = link::to_wire_direction(Eigen::Vector3d(0.0, 0.0, -0.125), f);
  EXPECT_NEAR(down[2], -1.0, 1e-12);
}

}  // namespace
