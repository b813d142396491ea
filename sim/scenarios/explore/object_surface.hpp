#pragma once
// Signed distance to a plant object (sim/plant ObjectConfig: boxes, spheres, ellipsoids, cylinders; a mesh
// part as the box of its vertices) as the union of its parts, in any frame: `frame_T_world` maps the
// plant's world into the caller's frame (the firmware's arm base frame here). Used as the kinematic
// explorer's surface and as ground truth for contacts ("how far from the real surface").
// Ellipsoid distances are the usual first-order estimate (exact on the surface, close near it).
// Units: m. Host/tool code; not real-time.

#include <Eigen/Geometry>
#include <vector>

#include "sim/plant/plant_config.hpp"

namespace gk::explore {

class ObjectSurface {
 public:
  ObjectSurface(const sim::ObjectConfig& object, const Eigen::Isometry3d& object_pose_world,
                const Eigen::Isometry3d& frame_T_world);
  // Signed distance (negative inside), the nearest surface point and its outward normal, caller's frame.
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest, Eigen::Vector3d* normal) const;
  // Axis-aligned bounds of the object in the caller's frame (from the parts' bounding boxes).
  Eigen::AlignedBox3d bounds() const { return bounds_; }

 private:
  struct Part {
    sim::ShapeKind kind;
    Eigen::Vector3d
        size;  // box: half extents; sphere: radius in x; ellipsoid: semi-axes; cylinder: r, -, half length
    Eigen::Isometry3d frame_T_part;
  };
  std::vector<Part> parts_;
  Eigen::AlignedBox3d bounds_;
};

}  // namespace gk::explore
