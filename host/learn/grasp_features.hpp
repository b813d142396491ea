#pragma once
// The inputs of the learned grasp rankers, made the same way from a trial record (training) and from a box
// planner hypothesis (planning), so a model sees at planning time exactly what it was trained on.
//
// Layout of one feature row (kFeatureCount floats):
//   [0, 225)   the face's 15x15 projection grid, row-major (min depth / box depth, 1 = empty cell)
//   [225, 228) the face's sides along the grid's u and v axes and the box depth along its normal (m)
//   --- the source's 228 inputs end here ---
//   228        1 when the jaws close along the grid's u axis, 0 along v
//   229        the approach direction's world z component (-1 = straight down)
//   230        the jaw opening before the close (m)
//   231        the object's extent across the jaws: the face side along the closing axis (m)
// Not real-time code (allocates).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "host/dataset/trial_record.hpp"
#include "host/decomposition/box_tree.hpp"
#include "host/grasp/grasp_hypothesis.hpp"

namespace gk::host::learn {

inline constexpr int kGridSide = dataset::kProjectionSize;
inline constexpr int kGridCells = dataset::kProjectionCells;
inline constexpr int kSourceFeatureCount = kGridCells + 3;  // the source's 228 inputs
inline constexpr int kFeatureCount = kSourceFeatureCount + 4;
// Names the layout above; a model file records it and loading refuses any other.
inline constexpr const char* kFeatureLayout =
    "grid15x15_rowmajor[225],face_u_m,face_v_m,box_depth_m,closing_along_u,approach_z,opening_m,width_m";

using FeatureRow = std::array<float, kFeatureCount>;

// The features of a hypothesis on a box face: `face` as stored in a trial record, `grasp` the TCP at the
// grasp (world, z = approach), `opening_m` the jaw opening before the close.
FeatureRow grasp_features(const dataset::GraspFace& face, const Eigen::Isometry3d& grasp, double opening_m);

// The stored face of a planner hypothesis: the box's extents, the face's projection grid and frame, the
// closing axis, and the planner's rank (`ranking` = PlanResult::ranking), score and box-model quality.
dataset::GraspFace grasp_face(const Box& box, const grasp::GraspHypothesis& hypothesis,
                              const std::vector<int>& ranking);

}  // namespace gk::host::learn
