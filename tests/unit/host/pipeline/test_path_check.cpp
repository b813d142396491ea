// The host-side replay of the firmware's pre-grasp joint move and approach (host/pipeline/path_check.hpp).
#include <gtest/gtest.h>

#include "host/decomposition/box_tree.hpp"
#include "host/grasp/hypothesis_generation.hpp"
#include "host/pipeline/grasp_command.hpp"
#include "host/pipeline/path_check.hpp"

namespace {

namespace pl = gk::host::pipeline;
namespace grasp = gk::host::grasp;
constexpr double kPi = 3.14159265358979323846;

gk::host::BoxTree one_box(const Eigen::Vector3d& c, const Eigen::Vector3d& extents, double yaw) {
  gk::host::BoxTree t;
  gk::host::Box b;
  b.id = 0;
  b.center = c;
  b.axes = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
  b.extents = extents;
  gk::host::finish_box_geometry(b);
  t.boxes.push_back(b);
  t.root_id = 0;
  return t;
}

grasp::GripperModel pg70() {
  grasp::GripperModel g;
  g.tcp_offset = 0.1833;
  g.finger_length = 0.07;
  g.pad_length = 0.03;
  g.pad_width = 0.025;
  return g;
}

pl::PathCheckConfig cell() {
  pl::PathCheckConfig c;
  c.ik.restarts = 2;  // the sequencer's validation IK
  c.ik.max_iterations = 60;
  c.ik.q_min = gk::fw::JointVec::Constant(-6.2);
  c.ik.q_max = gk::fw::JointVec::Constant(6.2);
  c.start << kPi, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0.0;  // home: tool down above (0.49, 0.11)
  c.frames.flange_to_tcp = gk::host::link::flange_to_tcp_offset(0.1833);
  return c;
}

TEST(PathCheck, TopGraspOfABoxUnderHomeIsClear) {
  const gk::host::BoxTree t = one_box({0.49, 0.11, 0.0525}, {0.175, 0.055, 0.105}, 1.2);
  const auto& box = t.box(0);
  const grasp::GraspHypothesis h = grasp::make_hypothesis(
      box, grasp::face_along(box, Eigen::Vector3d::UnitZ()), 1, grasp::GraspType::kPower, pg70());
  const pl::PathCheckConfig c = cell();
  const pl::PathCheck r = pl::check_grasp_motion(h, pl::to_grasp_command(h, c.frames), t, {0}, c);
  EXPECT_TRUE(r.clear) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_LT(r.joint_travel_rad, 1.5);
  EXPECT_GT(r.min_table_clearance_m, 0.03);  // the finger tips stop 50 mm below a 105 mm top
}

TEST(PathCheck, ATallObjectBetweenTheFingersAtHomeIsNotClear) {
  // 240 mm tall and 35 mm thick right under the home TCP: the open fingers straddle it at the start.
  const gk::host::BoxTree t = one_box({0.49, 0.11, 0.12}, {0.07, 0.035, 0.24}, 0.0);
  const auto& box = t.box(0);
  const grasp::GraspHypothesis h = grasp::make_hypothesis(
      box, grasp::face_along(box, -Eigen::Vector3d::UnitY()), 0, grasp::GraspType::kPower, pg70());
  const pl::PathCheckConfig c = cell();
  const pl::PathCheck r = pl::check_grasp_motion(h, pl::to_grasp_command(h, c.frames), t, {0}, c);
  EXPECT_FALSE(r.clear);
  EXPECT_NE(r.reason.find("inside box 0"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("at the start"), std::string::npos) << r.reason;
}

TEST(PathCheck, APreGraspBelowTheTableIsNotClear) {
  const gk::host::BoxTree t = one_box({0.49, 0.11, 0.0525}, {0.175, 0.055, 0.105}, 1.2);
  const auto& box = t.box(0);
  grasp::GraspHypothesis h = grasp::make_hypothesis(box, grasp::face_along(box, Eigen::Vector3d::UnitZ()), 1,
                                                    grasp::GraspType::kPower, pg70());
  pl::PathCheckConfig c = cell();
  c.table_z = 0.30;  // the table above the whole motion
  const pl::PathCheck r = pl::check_grasp_motion(h, pl::to_grasp_command(h, c.frames), t, {0}, c);
  EXPECT_FALSE(r.clear);
  EXPECT_NE(r.reason.find("above the table"), std::string::npos) << r.reason;
}

TEST(PathCheck, AnUnreachablePreGraspIsReportedAsTheFirmwareWouldRejectIt) {
  const gk::host::BoxTree t = one_box({1.6, 0.0, 0.05}, {0.05, 0.05, 0.1}, 0.0);
  const auto& box = t.box(0);
  const grasp::GraspHypothesis h = grasp::make_hypothesis(
      box, grasp::face_along(box, Eigen::Vector3d::UnitZ()), 0, grasp::GraspType::kPower, pg70());
  const pl::PathCheckConfig c = cell();
  const pl::PathCheck r = pl::check_grasp_motion(h, pl::to_grasp_command(h, c.frames), t, {0}, c);
  EXPECT_FALSE(r.clear);
  EXPECT_NE(r.reason.find("does not converge"), std::string::npos) << r.reason;
}

}  // namespace
