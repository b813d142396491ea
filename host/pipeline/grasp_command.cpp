#include "host/pipeline/grasp_command.hpp"

#include <algorithm>

namespace gk::host::pipeline {

Eigen::Isometry3d flange_to_tcp_offset(double tcp_offset_m) {
  return Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, tcp_offset_m));
}

hal::Pose to_wire_pose(const Eigen::Isometry3d& tcp_in_world, const CommandFrames& frames) {
  const Eigen::Isometry3d base_flange =
      frames.base_in_world.inverse() * tcp_in_world * frames.flange_to_tcp.inverse();
  Eigen::Quaterniond q(base_flange.rotation());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d t = base_flange.translation();
  hal::Pose p;
  p.position_m = {t.x(), t.y(), t.z()};
  p.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

Eigen::Isometry3d tcp_from_wire_pose(const hal::Pose& wire, const CommandFrames& frames) {
  const auto& o = wire.orientation_wxyz;
  Eigen::Isometry3d base_flange = Eigen::Isometry3d::Identity();
  base_flange.linear() = Eigen::Quaterniond(o[0], o[1], o[2], o[3]).normalized().toRotationMatrix();
  base_flange.translation() = Eigen::Vector3d(wire.position_m[0], wire.position_m[1], wire.position_m[2]);
  return frames.base_in_world * base_flange * frames.flange_to_tcp;
}

hal::GraspCommand to_grasp_command(const grasp::GraspHypothesis& h, const CommandFrames& frames,
                                   const CommandOptions& options) {
  hal::GraspCommand c;
  c.id = options.id;
  c.pre_grasp = to_wire_pose(h.pregrasp, frames);
  c.grasp = to_wire_pose(h.grasp, frames);
  const Eigen::Vector3d approach = (frames.base_in_world.linear().transpose() * h.approach).normalized();
  c.approach = {approach.x(), approach.y(), approach.z()};
  const double wanted = std::max(h.opening_width, h.object_width + options.min_opening_margin_m);
  c.opening_m = std::min(options.stroke_m, wanted);
  c.force_limit_n = options.force_limit_n;
  c.lift_height_m = 0.0;
  c.type = hal::GraspType::kParallelJaw;
  return c;
}

}  // namespace gk::host::pipeline
