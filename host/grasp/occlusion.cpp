// Occlusion between leaf boxes. See occlusion.hpp.
#include "host/grasp/occlusion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace gk::host::grasp {

OrientedBox oriented_box(const Box& box) {
  return {box.center, box.axes, box.extents.cwiseMax(0.0)};
}

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b, double slack) {
  // Candidate axes: 3 + 3 face normals and 9 edge cross products (Gottschalk's OBB test).
  Eigen::Vector3d axes[15];
  int n = 0;
  for (int i = 0; i < 3; ++i) axes[n++] = a.axes.row(i).transpose();
  for (int i = 0; i < 3; ++i) axes[n++] = b.axes.row(i).transpose();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = a.axes.row(i).transpose().cross(b.axes.row(j).transpose());
      if (c.norm() > 1e-9) axes[n++] = c.normalized();
    }
  }
  const Eigen::Vector3d d = b.center - a.center;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& l = axes[k];
    double ra = 0.0;
    double rb = 0.0;
    for (int i = 0; i < 3; ++i) {
      ra += 0.5 * a.extents(i) * std::abs(a.axes.row(i).dot(l));
      rb += 0.5 * b.extents(i) * std::abs(b.axes.row(i).dot(l));
    }
    if (std::abs(d.dot(l)) >= ra + rb - slack) return false;
  }
  return true;
}

OrientedBox face_region(const Box& box, int face_index, const OcclusionConfig& config) {
  const Face& face = box.faces[static_cast<size_t>(face_index)];
  OrientedBox r;
  r.center = face.center + 0.5 * config.touch_tolerance * face.normal;
  r.axes.row(0) = face.u.transpose();
  r.axes.row(1) = face.v.transpose();
  r.axes.row(2) = face.normal.transpose();
  r.extents =
      Eigen::Vector3d(std::max(0.0, face.dimensions(0) - 2.0 * config.edge_margin),
                      std::max(0.0, face.dimensions(1) - 2.0 * config.edge_margin), config.touch_tolerance);
  return r;
}

FaceOcclusion face_occlusion(const BoxTree& tree, const std::vector<BoxId>& boxes, BoxId id, int face_index,
                             const OcclusionConfig& config) {
  FaceOcclusion out;
  const Box& box = tree.box(id);
  const OrientedBox region = face_region(box, face_index, config);
  for (BoxId other : boxes) {
    if (other == id) continue;
    const Box& b = tree.box(other);
    if (b.extents.minCoeff() < 0.0) continue;
    if (boxes_overlap(region, oriented_box(b))) out.by_boxes.push_back(other);
  }
  std::sort(out.by_boxes.begin(), out.by_boxes.end());
  if (config.table_z) {
    // Penetration of the region below the plane: more than half its depth counts (a side face of a box
    // standing on the table reaches the plane but does not go through it).
    double lowest = region.center.z();
    for (int i = 0; i < 3; ++i) lowest -= 0.5 * region.extents(i) * std::abs(region.axes(i, 2));
    out.by_table = (*config.table_z - lowest) > 0.5 * config.touch_tolerance + 1e-9;
  }
  out.by_tree_flag = config.use_tree_flags && box.faces[static_cast<size_t>(face_index)].occluded;
  out.occluded = !out.by_boxes.empty() || out.by_table || out.by_tree_flag;
  return out;
}

}  // namespace gk::host::grasp
