#include "host/learn/grasp_features.hpp"

#include <algorithm>

namespace gk::host::learn {

FeatureRow grasp_features(const dataset::GraspFace& face, const Eigen::Isometry3d& grasp, double opening_m) {
  FeatureRow row{};
  std::copy(face.projection.begin(), face.projection.end(), row.begin());
  for (int k = 0; k < 3; ++k)
    row[static_cast<std::size_t>(kGridCells + k)] = static_cast<float>(face.face_size_m[k]);
  const bool along_u = face.closing_axis % 2 == 0;
  row[kSourceFeatureCount] = along_u ? 1.0f : 0.0f;
  row[kSourceFeatureCount + 1] = static_cast<float>(grasp.linear().col(2).z());
  row[kSourceFeatureCount + 2] = static_cast<float>(opening_m);
  row[kSourceFeatureCount + 3] = static_cast<float>(face.face_size_m[along_u ? 0 : 1]);
  return row;
}

dataset::GraspFace grasp_face(const Box& box, const grasp::GraspHypothesis& h,
                              const std::vector<int>& ranking) {
  const Face& face = box.faces[static_cast<std::size_t>(h.face)];
  dataset::GraspFace f;
  f.has_face = true;
  f.box_size_m = {box.extents.x(), box.extents.y(), box.extents.z()};
  if (!face.projection.empty())
    std::copy(face.projection.grid.begin(), face.projection.grid.end(), f.projection.begin());
  f.face_size_m = {face.dimensions.x(), face.dimensions.y(), face.projection.max_depth};
  f.closing_axis = static_cast<std::uint8_t>(h.orientation);
  const auto ranked = std::find(ranking.begin(), ranking.end(), h.id);
  if (ranked != ranking.end()) f.planner_rank = static_cast<std::int32_t>(ranked - ranking.begin());
  if (h.score.evaluated) {
    f.planner_score = h.score.total;
    f.planner_eps_l1 = h.score.epsilon;
    f.planner_vol_l1 = h.score.volume;
    f.planner_force_closure = h.score.force_closure;
  }
  return f;
}

}  // namespace gk::host::learn
