#pragma once
// Minimum-volume oriented bounding box (MVBB) of a point set: the Barequet & Har-Peled approach
// (convex hull, a grid of candidate directions, each solved exactly in 2D by rotating calipers) plus
// hull-facet and PCA candidates and a local optimisation of the rotation. The extents are then taken
// exactly from every input point, so the box always contains the whole input.
//
// Large clouds are first reduced to a coreset (per grid column of the PCA frame, the extreme points
// along each axis); the coreset only steers the rotation search, never the final extents.
// Degenerate input (duplicates, collinear, planar, 1..3 points) gives zero extents where the set has
// no thickness, never NaN. Deterministic for a given input and options. Not real-time (allocates).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

namespace gk::host {

struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // rows: unit axes, right-handed
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();   // full side lengths along the rows (m)

  double volume() const { return extents.prod(); }
  // True when p lies inside the box grown by `tolerance` on every side.
  bool contains(const Eigen::Vector3d& p, double tolerance = 0.0) const {
    const Eigen::Vector3d q = axes * (p - center);
    return (q.cwiseAbs() - 0.5 * extents).maxCoeff() <= tolerance;
  }
};

struct MvbbOptions {
  int grid_directions = 64;   // directions of the coarse hemisphere grid (Barequet & Har-Peled)
  int facet_directions = 24;  // normals of the largest hull facets tried as face normals
  int refine_starts = 6;      // best distinct candidates (about 5 degrees apart) optimised locally
  bool polish = true;         // with a coreset: polish on a second coreset taken in the found frame
  int coreset_grid = 40;      // grid columns per side of the coreset; 0 = hull of all points
  std::size_t coreset_min_points = 3000;  // smaller inputs skip the coreset
  std::uint64_t seed = 1;                 // turns the direction grid about the PCA axis
};

struct MvbbStats {
  std::size_t input_points = 0;
  std::size_t coreset_points = 0;  // points handed to the hull (== input when no coreset)
  std::size_t hull_vertices = 0;
  std::size_t polish_points = 0;  // second coreset (0 when not used)
  int candidates = 0;             // directions evaluated
  int evaluations = 0;            // volume evaluations in the local search
  bool degenerate = false;        // handled as collinear/planar/point
  // Wall time of the phases (s): PCA + coreset, qhull, candidate search + refinement, final extents.
  double seconds_prepare = 0, seconds_hull = 0, seconds_search = 0, seconds_extents = 0;
};

// The minimum-volume box of the columns of `points` (finite, metres). Throws std::invalid_argument
// when `points` is empty or holds a non-finite value.
OrientedBox minimum_volume_box(const Eigen::Matrix3Xd& points, const MvbbOptions& options = {},
                               MvbbStats* stats = nullptr);

// The tightest box of `points` with the given axes (rows orthonormal): exact extents and centre.
OrientedBox box_with_axes(const Eigen::Matrix3Xd& points, const Eigen::Matrix3d& axes);

// Vertex indices (into the columns of `points`) of the 3D convex hull, via qhull. Returns an empty
// vector when qhull cannot build a full-dimensional hull (flat or tiny input).
std::vector<Eigen::Index> convex_hull_vertices(const Eigen::Matrix3Xd& points);

}  // namespace gk::host
