#pragma once
// Fit-and-split box decomposition (Huebner et al.; docs/references.md): the root is the MVBB of the cloud; a
// box is split by the best planar cut found on its three face projections and the split is kept when
// the decomposition's volume gain Theta* is below t. See docs/decomposition.md for the method and the
// interpretation choices (V(rest), the build order, dropped halves).
//
// The cut of a box depends only on its points, never on t; t only decides how deep the tree goes.
// The tree keeps each tried split's volumes so that leaves_at(t') / prune(t') give the decomposition
// for any t' <= t without recomputing geometry. Deterministic for a given input and options.
// Not real-time (allocates, runs MVBB fits).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "host/decomposition/box_tree.hpp"
#include "host/decomposition/face_annotation.hpp"
#include "host/decomposition/mvbb.hpp"

namespace gk::host {

struct DecomposeOptions {
  double gain = 0.9;                  // t: a split is accepted when Theta* < t (0.90 .. 0.98 typical)
  std::size_t min_points = 50;        // a half with fewer points is dropped (its points leave the tree)
  int samples_per_segment = 6;        // n: sample points on each long hull segment (ends included)
  double min_segment_fraction = 0.1;  // hull segments shorter than this fraction of the projection's
                                      // larger side are not cut from
  int projection_grid = 40;           // raster cells along the larger side of a face projection
  int max_depth = 10;                 // boxes at this level are not split further
  // A cut whose kept half would get a box thinner than this (m) along any axis is not taken. Such a box
  // is a surface, not a volume: its (near) zero volume makes any split that peels it off look like a
  // gain (an exactly planar layer, e.g. an object's footprint on the table, would always be split off).
  double min_thickness_m = 0.002;
  // 1 (the published method): the cut with the lowest area ratio over the three projections is fitted. 2 or
  // 3: the best cut of each of that many projections (by area ratio) is fitted and the one with the smallest
  // V(C1) + V(C2) is kept (still independent of t).
  int projections_fitted = 3;
  MvbbOptions mvbb = fast_mvbb();  // fits of the root and of every half

  // MVBB settings for the many fits of a decomposition: fewer starts, no polish.
  static MvbbOptions fast_mvbb() {
    MvbbOptions o;
    o.grid_directions = 32;
    o.facet_directions = 12;
    o.refine_starts = 2;
    o.coreset_grid = 24;
    o.coreset_min_points = 1500;
    o.polish = false;
    return o;
  }
  FaceAnnotationOptions faces;  // occlusion, blocked edges and projection images of the leaves
};

// The best cut of one box (steps 1-5 in docs/decomposition.md), in the box frame.
struct BoxCut {
  bool valid = false;
  int projection_axis = -1;  // k: points projected along box axis k (onto face 2k)
  Eigen::Vector2d a = Eigen::Vector2d::Zero(),
                  b = Eigen::Vector2d::Zero();  // cut line ends, in the
                                                // (axis k+1, axis k+2) coordinates of the face plane
  double area_ratio = 1.0;                      // (area(CH(p1)) + area(CH(p2))) / area(CH(p))
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitX();  // the extruded cut plane, cloud frame:
  double plane_offset = 0.0;                                // side 1 is normal . p + offset >= 0
  int cuts_tried = 0;
  double cell = 0.0;  // raster cell of the projection (m): the cut's resolution
};

// Slides the cut plane along its normal by at most `cut.cell` to the position that minimises the sum
// of the two halves' box volumes in the parent frame (`axes`). A cut found on the raster can leave a
// sliver of one part on the wrong side of a flush boundary, which would inflate that half's box.
void snap_cut(const Eigen::Matrix3Xd& cloud, const std::vector<std::uint32_t>& indices,
              const Eigen::Matrix3d& axes, BoxCut& cut);

// Searches the cut of the points `indices` of `cloud` inside the box (center, axes rows, extents).
// `per_projection` (optional) receives the best cut of each projection (invalid where none).
BoxCut best_cut(const Eigen::Matrix3Xd& cloud, const std::vector<std::uint32_t>& indices,
                const Eigen::Vector3d& center, const Eigen::Matrix3d& axes, const Eigen::Vector3d& extents,
                const DecomposeOptions& options = {}, std::array<BoxCut, 3>* per_projection = nullptr);

// Builds the tree. Throws std::invalid_argument for an empty or non-finite cloud, a gain outside
// (0, 1] or a negative or non-finite min_thickness_m. Leaves are annotated (occlusion, blocked edges,
// projections) per options.faces.
BoxTree decompose(const Eigen::Matrix3Xd& cloud, const DecomposeOptions& options = {});

// The tree as it would have been built with gain t <= tree.build_gain: boxes below the new leaves are
// removed, ids renumbered in breadth-first order, leaves re-annotated.
BoxTree prune(const BoxTree& tree, double t, const FaceAnnotationOptions& faces = {});

}  // namespace gk::host
