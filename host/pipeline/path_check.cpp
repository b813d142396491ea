#include "host/pipeline/path_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "firmware/control/arm_kinematics.hpp"

namespace gk::host::pipeline {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

fw::Pose fw_pose(const hal::Pose& p) {
  fw::Pose out;
  out.position = fw::Vec3(p.position_m[0], p.position_m[1], p.position_m[2]);
  out.orientation =
      fw::Quat(p.orientation_wxyz[0], p.orientation_wxyz[1], p.orientation_wxyz[2], p.orientation_wxyz[3]);
  out.orientation.normalize();
  return out;
}

Eigen::Isometry3d isometry(const fw::Mat4& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = m.topLeftCorner<3, 3>();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

struct Sample {
  Eigen::Vector3d p;
  const char* part;
};

// Gripper sample points in the TCP frame.
std::vector<Sample> gripper_points(const GripperSolids& g) {
  std::vector<Sample> s;
  const double root = -(g.finger_length_m - g.pad_height_m / 2), tip = g.pad_height_m / 2;
  for (const double y : {-g.opening_m / 2, g.opening_m / 2}) {
    for (const double x : {-g.pad_width_m / 2, g.pad_width_m / 2}) {
      s.push_back({{x, y, tip}, "finger tip"});
      s.push_back({{x, y, (tip + root) / 2}, "finger"});
      s.push_back({{x, y, root}, "finger root"});
    }
  }
  const Eigen::Vector3d h = g.housing_size / 2;
  for (int i = 0; i < 8; ++i) {
    const double x = (i & 1) ? h.x() : -h.x(), y = (i & 2) ? h.y() : -h.y();
    const double z = (i & 4) ? root : root - g.housing_size.z();
    s.push_back({{x, y, z}, "housing corner"});
  }
  return s;
}

// Distance by which `p` is inside `b` grown by `margin` (> 0: inside), per the box's own axes.
double inside_by(const Box& b, const Eigen::Vector3d& p, double margin) {
  const Eigen::Vector3d q = b.axes * (p - b.center);
  return (0.5 * b.extents + Eigen::Vector3d::Constant(margin) - q.cwiseAbs()).minCoeff();
}

std::string pct(double s) {
  if (s <= 0.0) return "the start";
  char b[16];
  std::snprintf(b, sizeof b, "%.0f%%", 100.0 * s);
  return b;
}
std::string mm(double m) {
  char b[24];
  std::snprintf(b, sizeof b, "%.0f mm", 1e3 * m);
  return b;
}

}  // namespace

PathCheck check_grasp_motion(const grasp::GraspHypothesis& h, const hal::GraspCommand& command,
                             const BoxTree& tree, const std::vector<BoxId>& leaves,
                             const PathCheckConfig& config) {
  PathCheck out;
  const fw::IkDls ik(config.ik);
  const fw::ArmKinematics& fk = ik.kinematics();
  const fw::IkResult pre = ik.solve(fw_pose(command.pre_grasp), config.start);
  if (pre.status != Status::kOk) {
    out.reason =
        "the firmware's IK of the pre-grasp from the start joints does not converge (it would reject the "
        "command: joint-limits)";
    return out;
  }
  out.pre_grasp_joints = pre.q;
  out.joint_travel_rad = (pre.q - config.start).cwiseAbs().maxCoeff();
  const std::vector<Sample> points = gripper_points(config.gripper);
  double lowest = std::numeric_limits<double>::infinity();

  // Checks one arm configuration; `motion` and `s` name it in the reason. `skip` is a box the gripper may
  // enter (the grasped box on the approach).
  auto check = [&](const fw::JointVec& q, const char* motion, double s, BoxId skip) -> bool {
    std::array<fw::Mat4, fw::kNumJoints + 1> frames;
    fw::Mat4 flange_m;
    fk.frames(q, &frames, &flange_m);
    for (int j = 1; j <= fw::kNumJoints; ++j) {
      const double z =
          (config.frames.base_in_world * isometry(frames[static_cast<std::size_t>(j)])).translation().z();
      lowest = std::min(lowest, z - config.table_z);
      if (z < config.table_z + config.clearance_m) {
        out.reason = std::string(motion) + " at " + pct(s) + ": arm joint " + std::to_string(j) + " origin " +
                     mm(z - config.table_z) + " above the table";
        return false;
      }
    }
    const Eigen::Isometry3d tcp =
        config.frames.base_in_world * isometry(flange_m) * config.frames.flange_to_tcp;
    for (const Sample& sp : points) {
      const Eigen::Vector3d p = tcp * sp.p;
      lowest = std::min(lowest, p.z() - config.table_z);
      if (p.z() < config.table_z + config.clearance_m) {
        out.reason = std::string(motion) + " at " + pct(s) + ": gripper " + sp.part + " " +
                     mm(p.z() - config.table_z) + " above the table";
        return false;
      }
      for (const BoxId id : leaves) {
        if (id == skip) continue;
        const double d = inside_by(tree.box(id), p, config.clearance_m);
        if (d > 0.0) {
          out.reason = std::string(motion) + " at " + pct(s) + ": gripper " + sp.part + " inside box " +
                       std::to_string(id) + " grown by " + mm(config.clearance_m);
          return false;
        }
      }
    }
    return true;
  };

  const int n = std::max(2, config.samples);
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const fw::JointVec q = config.start + s * (pre.q - config.start);
    char motion[96];
    std::snprintf(motion, sizeof motion, "pre-grasp joint move (largest joint turn %.0f deg)",
                  out.joint_travel_rad * kRadToDeg);
    if (!check(q, motion, s, kNoBox)) return out;
  }
  // The approach: a straight line of the flange at a fixed orientation, tracked by IK from the pre-grasp.
  const fw::Pose a = fw_pose(command.pre_grasp), b = fw_pose(command.grasp);
  fw::JointVec q = pre.q;
  const int m = std::max(2, n / 3);
  for (int i = 1; i <= m; ++i) {
    const double s = static_cast<double>(i) / m;
    fw::Pose p = a;
    p.position = a.position + s * (b.position - a.position);
    const fw::IkResult r = ik.solve_bounded(p, q, config.ik.max_iterations);
    if (r.status != Status::kOk) {
      out.reason = "approach at " + pct(s) + ": the straight line leaves the arm's reach";
      return out;
    }
    q = r.q;
    if (!check(q, "approach", s, h.box)) return out;
  }
  out.min_table_clearance_m = lowest;
  out.clear = true;
  return out;
}

}  // namespace gk::host::pipeline
