// Pins the one conversion host/grasp hypothesis -> hal::GraspCommand (host/pipeline/grasp_command.hpp):
// the wire poses are FLANGE poses in the ARM BASE frame, and the firmware's own kinematics (UR5, no tool
// offset) driven to them put the gripper's TCP on the planned grasp with the jaw axis (flange y) along the
// closing direction and the tool axis (flange z) along the approach.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/control/ik_dls.hpp"
#include "host/decomposition/box_tree.hpp"
#include "host/grasp/hypothesis_generation.hpp"
#include "host/pipeline/grasp_command.hpp"

namespace {

using gk::host::link::CommandFrames;
using gk::host::pipeline::CommandOptions;
namespace pl = gk::host::pipeline;
namespace grasp = gk::host::grasp;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTcpOffset =
    0.1833;  // the cell's PG70: F/T 33.3 mm + housing 95 mm + finger 70 mm - pad 15 mm

// A box on the table (z up), axis-aligned but turned by `yaw` about z, centred at `c`.
gk::host::Box table_box(const Eigen::Vector3d& c, const Eigen::Vector3d& extents, double yaw) {
  gk::host::Box b;
  b.id = 0;
  b.center = c;
  b.axes = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();  // rows = axes
  b.extents = extents;
  gk::host::finish_box_geometry(b);
  return b;
}

Eigen::Isometry3d base_pose(double x, double y, double yaw) {
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.translation() = Eigen::Vector3d(x, y, 0.0);
  return b;
}

gk::fw::Pose fw_pose(const gk::hal::Pose& p) {
  gk::fw::Pose out;
  out.position = gk::fw::Vec3(p.position_m[0], p.position_m[1], p.position_m[2]);
  out.orientation = gk::fw::Quat(p.orientation_wxyz[0], p.orientation_wxyz[1], p.orientation_wxyz[2],
                                 p.orientation_wxyz[3]);
  return out;
}

Eigen::Isometry3d isometry(const gk::fw::Mat4& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = m.topLeftCorner<3, 3>();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

// The top-face hypothesis of a box, closing along face.u (orientation 0).
grasp::GraspHypothesis top_hypothesis(const gk::host::Box& b, int orientation) {
  grasp::GripperModel g;
  g.tcp_offset = kTcpOffset;
  g.finger_length = 0.07;
  g.pad_length = 0.03;
  const int face = grasp::face_along(b, Eigen::Vector3d::UnitZ());
  return grasp::make_hypothesis(b, face, orientation, grasp::GraspType::kPower, g);
}

// The convention end to end against the firmware's arm model: IK of the wire grasp pose (what the
// sequencer solves), FK back, the plant's TCP offset applied -> the planned TCP, jaws along the closing.
TEST(GraspCommand, FirmwareKinematicsReachTheHypothesisWithJawsAlongTheClosingDirection) {
  for (const double base_yaw : {0.0, 0.4}) {
    for (const int orientation : {0, 1, 2, 3}) {
      CommandFrames f;
      f.base_in_world = base_pose(-0.02, 0.03, base_yaw);
      f.flange_to_tcp = gk::host::link::flange_to_tcp_offset(kTcpOffset);
      const gk::host::Box box = table_box(f.base_in_world * Eigen::Vector3d(0.49, 0.11, 0.0525),
                                          Eigen::Vector3d(0.175, 0.055, 0.105), 1.2);
      const grasp::GraspHypothesis h = top_hypothesis(box, orientation);
      CommandOptions o;
      o.force_limit_n = 35.0;
      const gk::hal::GraspCommand c = pl::to_grasp_command(h, f, o);
      EXPECT_EQ(c.type, gk::hal::GraspType::kParallelJaw);
      EXPECT_DOUBLE_EQ(c.force_limit_n, 35.0);

      gk::fw::IkConfig ik_config;
      ik_config.restarts = 4;
      const gk::fw::IkDls ik(ik_config);
      const gk::fw::JointVec home =
          (gk::fw::JointVec() << kPi, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0.0).finished();
      const gk::fw::IkResult r = ik.solve(fw_pose(c.grasp), home);
      ASSERT_EQ(r.status, gk::Status::kOk) << "orientation " << orientation;
      const gk::fw::ArmKinematics fk;
      const Eigen::Isometry3d flange_world = f.base_in_world * isometry(fk.forward(r.q));
      const Eigen::Isometry3d tcp_world = flange_world * f.flange_to_tcp;
      EXPECT_LT((tcp_world.translation() - h.grasp.translation()).norm(), 1e-4);
      EXPECT_GT(std::abs(tcp_world.linear().col(1).dot(h.closing)), 1.0 - 1e-6) << "jaw axis = closing";
      EXPECT_GT(tcp_world.linear().col(1).dot(h.closing), 1.0 - 1e-6) << "the +y jaw on the +closing side";
      EXPECT_GT(tcp_world.linear().col(2).dot(h.approach), 1.0 - 1e-6) << "tool axis = approach";
      // Orientations 0/2 close along the top face's u (the box's 175 mm axis a0), 1/3 along v (55 mm).
      EXPECT_NEAR(h.object_width, orientation % 2 == 0 ? 0.175 : 0.055, 1e-9);

      // Approach in the base frame, and pre-grasp -> grasp along it (the sequencer's alignment check).
      const Eigen::Vector3d a(c.approach[0], c.approach[1], c.approach[2]);
      EXPECT_NEAR(a.norm(), 1.0, 1e-12);
      EXPECT_TRUE((f.base_in_world.linear() * a).isApprox(h.approach, 1e-12));
      const Eigen::Vector3d line(c.grasp.position_m[0] - c.pre_grasp.position_m[0],
                                 c.grasp.position_m[1] - c.pre_grasp.position_m[1],
                                 c.grasp.position_m[2] - c.pre_grasp.position_m[2]);
      EXPECT_GT(line.normalized().dot(a), 1.0 - 1e-12);
      EXPECT_NEAR(line.norm(), (h.grasp.translation() - h.pregrasp.translation()).norm(), 1e-12);
    }
  }
}

TEST(GraspCommand, OpeningClearsTheObjectAndStaysWithinTheStroke) {
  CommandFrames f;
  grasp::GraspHypothesis h;
  h.object_width = 0.055;
  h.opening_width = 0.058;  // planner's clearance smaller than the command's margin
  CommandOptions o;
  o.stroke_m = 0.069;
  o.min_opening_margin_m = 0.01;
  EXPECT_NEAR(pl::to_grasp_command(h, f, o).opening_m, 0.065, 1e-12);
  h.object_width = 0.066;
  h.opening_width = 0.069;
  EXPECT_NEAR(pl::to_grasp_command(h, f, o).opening_m, 0.069, 1e-12);
  h.object_width = 0.02;
  h.opening_width = 0.04;
  EXPECT_NEAR(pl::to_grasp_command(h, f, o).opening_m, 0.04, 1e-12);
}

}  // namespace
