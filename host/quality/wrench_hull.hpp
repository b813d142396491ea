#pragma once
// Convex hull of a set of 6D points (wrenches), computed with qhull (reentrant libqhull_r).
//
// Contract: pure function, not real-time (allocates; qhull keeps no global state, so calls from
// different threads are safe). Degenerate inputs never throw and never produce NaN: fewer than 7
// points, points spanning less than 6 dimensions (flat sets), or a qhull failure give
// full_dimensional = false, volume = 0 and no facets; the reason is in `diagnosis`.

#include <string>
#include <vector>

#include "host/quality/contact.hpp"

namespace gk::host::quality {

// How qhull treats precision problems of near-coplanar input (6D wrench sets of symmetric grasps are
// full of coplanar points).
enum class HullMethod {
  kUnmerged,      // "Q0": no facet merging, simplicial facets; fastest. qhull reports (does not hide)
                  //       the precision errors this can meet on near-coplanar input.
  kTriangulated,  // "Qt": merged facets (qhull's default C-0 Qx in 6D), triangulated output.
  kJoggled,       // "QJ": input joggled by ~1e-11 (relative); simplicial facets, no merging.
  kAuto,          // "Q0", then "Qt" if qhull reports an error, then "QJ".
};

struct HullOptions {
  HullMethod method = HullMethod::kAuto;
  // Relative singular-value threshold below which the point set counts as flat (affine rank < 6).
  double flatness_tolerance = 1e-9;
};

// One facet: normal . x + offset = 0 on the facet, < 0 inside. The normal is unit length and outward.
struct HullFacet {
  Wrench normal = Wrench::Zero();
  double offset = 0.0;
};

struct WrenchHull {
  bool full_dimensional = false;  // the hull has non-zero 6D volume
  int affine_rank = 0;            // rank of the centred point matrix (0..6)
  double volume = 0.0;            // 6D volume, 0 when not full-dimensional
  std::vector<HullFacet> facets;  // empty when not full-dimensional
  std::string method_used;        // qhull options that produced the hull ("Qt", "QJ" or "")
  std::string diagnosis;          // empty on success, else why the hull is degenerate
};

WrenchHull compute_wrench_hull(const std::vector<Wrench>& points, const HullOptions& options = {});

// Radius of the largest origin-centred ball inside the hull of `points`, without building the whole
// hull (cheaper than compute_wrench_hull() when the volume is not needed). Nearest-facet refinement,
// the expanding-polytope idea of GJK/EPA on qhull's incremental qh_addpoint: start from the hull of
// the points extreme along +-each axis; repeatedly take the facet nearest to the origin (or, while the
// origin is outside, the facet it is farthest beyond), find the point of the whole set farthest along
// that facet's normal, and stop when no point lies beyond the facet -- the facet then supports the full
// hull, so its distance is exact. Otherwise add that point and repeat (at most every point once).
// Falls back to compute_wrench_hull() when the small hull is degenerate or qhull reports an error.
struct InnerRadius {
  double radius = 0.0;  // 0 when the origin is not strictly inside or the set is flat
  bool origin_inside = false;
  int affine_rank = 0;
  int points_in_hull = 0;       // points the final (partial) hull was built from
  bool used_full_hull = false;  // the fallback ran
  std::string method_used;
  std::string diagnosis;
};
InnerRadius origin_inner_radius(const std::vector<Wrench>& points, const HullOptions& options = {});

// Radius of the largest ball centred at `point` inside the hull: min over facets of -(n.point + d).
// 0 when the point is outside or on the boundary, or the hull is not full-dimensional.
double inner_ball_radius(const WrenchHull& hull, const Wrench& point = Wrench::Zero());

}  // namespace gk::host::quality
