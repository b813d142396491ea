#include "host/link/wire_pose.hpp"

namespace gk::host::link {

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

hal::Vec3 to_wire_direction(const Eigen::Vector3d& direction_in_world, const CommandFrames& frames) {
  const Eigen::Vector3d d = (frames.base_in_world.linear().transpose() * direction_in_world).normalized();
  return {d.x(), d.y(), d.z()};
}

}  // namespace gk::host::link
