#pragma once
// Occlusion and blocking between the leaf boxes of a decomposition (the third planner filter).
//
// A face is occluded when another box (or the optional support plane) occupies the region in front of
// it: the face rectangle, shrunk in-plane by `edge_margin` (so that side-by-side boxes that only share
// an edge do not count), extruded outwards by `touch_tolerance`. Boxes touching or overlapping the
// face region therefore occlude it. A hypothesis is blocked when one of its finger-side faces (the two
// faces perpendicular to its closing direction) is occluded: a finger would collide.
// Pure functions; O(leaves) per face.

#include <optional>
#include <vector>

#include "host/decomposition/box_tree.hpp"
#include "host/decomposition/mvbb.hpp"

namespace gk::host::grasp {

using gk::host::OrientedBox;  // centre, rows = unit axes, full extents (host/decomposition/mvbb.hpp)

OrientedBox oriented_box(const Box& box);

// Separating-axis test: true when the two boxes overlap by more than `slack` (m) along every axis.
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b, double slack = 1e-9);

struct OcclusionConfig {
  double touch_tolerance = 0.01;  // m, depth of the region in front of a face
  double edge_margin = 0.002;     // m, in-plane shrink of that region
  bool use_tree_flags = true;     // also honour Face::occluded set by the decomposition
  std::optional<double> table_z;  // support plane z = table_z (world up = +z): it occludes faces below it
};

// The region in front of face `face` of `box`.
OrientedBox face_region(const Box& box, int face, const OcclusionConfig& config);

struct FaceOcclusion {
  bool occluded = false;
  std::vector<BoxId> by_boxes;  // occluding boxes (ascending ids)
  bool by_table = false;
  bool by_tree_flag = false;  // Face::occluded was set
};

// Occlusion of `face` of box `id` by the other boxes in `boxes` (typically the leaves).
FaceOcclusion face_occlusion(const BoxTree& tree, const std::vector<BoxId>& boxes, BoxId id, int face,
                             const OcclusionConfig& config);

}  // namespace gk::host::grasp
