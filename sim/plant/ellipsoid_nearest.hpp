#pragma once
// Nearest point on an ellipsoid surface (x/a)^2 + (y/b)^2 + (z/c)^2 = 1, for points inside or outside.
//
// Why not Simbody's ContactGeometry::Ellipsoid::findNearestPoint: in Simbody 3.7 it solves a 6th-order
// polynomial and throws ("PolynomialRootFinder::findRoots(): Failure to find any roots") for about 0.5 %
// of points within 2.5 semi-axes of the centre, some only 1.7 mm outside a small ellipsoid (the duck's
// beak). Thrown from a force evaluation, the integrator retries with smaller steps until "Unable to
// advance time" (a plant fault). This solves the same stationarity condition by a bracketed Newton
// iteration on the Lagrange parameter, which always converges.
//
// Pure function, no allocation, no exceptions; cost: at most kEllipsoidNearestMaxIterations iterations.

#include <Eigen/Core>

namespace gk::sim {

inline constexpr int kEllipsoidNearestMaxIterations = 200;

struct EllipsoidNearest {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // on the surface, ellipsoid frame (m)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // outward unit normal of the surface at `point`
  bool inside = false;                                // the query point is strictly inside
};

// semi_axes > 0 (m), p in the ellipsoid frame (m, finite). For a point on the medial set of the inside
// (several nearest points) one of them is returned.
EllipsoidNearest nearest_point_on_ellipsoid(const Eigen::Vector3d& semi_axes, const Eigen::Vector3d& p);

}  // namespace gk::sim
