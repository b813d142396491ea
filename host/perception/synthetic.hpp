#pragma once
// Synthetic meshes and clouds for tests, demos and benchmarks: primitives (box, cylinder, torus
// arc), composition, and a few test objects (L, T, mug, spray bottle). Units: metres. Objects stand on
// z = 0 unless said otherwise.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>

#include "host/perception/point_cloud.hpp"

namespace gk::host::synthetic {

// Axis-aligned box of full side lengths `extents`, centred at the origin, then moved by `pose`.
TriangleMesh box(const Eigen::Vector3d& extents,
                 const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
// Closed cylinder along z, centred at the origin.
TriangleMesh cylinder(double radius, double height, int segments = 48,
                      const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
// Torus tube of major radius R and minor radius r in the x-z plane around the origin, over the
// major angle [from, to] (rad, measured from +x towards +z). Open ends.
TriangleMesh torus_arc(double R, double r, double from, double to, int segments = 32, int tube_segments = 16,
                       const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
// Appends `part` to `mesh`.
void append(TriangleMesh& mesh, const TriangleMesh& part);

// Test objects (overlapping primitives; their inner faces are part of the mesh).
TriangleMesh l_shape();  // two 0.20 x 0.05 x 0.05 bars meeting at a corner, in the x-y plane
TriangleMesh t_shape();  // a 0.20 bar on top of a 0.16 stem, in the x-z plane
TriangleMesh mug();      // cylinder r 0.04, h 0.10, with a torus handle on +x
TriangleMesh sprayer();  // bottle body + neck + trigger head (0.25 m tall)

// `count` points uniformly inside an axis-aligned box (full sides `extents`) moved by `pose`.
PointCloud box_volume_points(const Eigen::Vector3d& extents, std::size_t count, std::uint64_t seed,
                             const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
// A uniformly random rotation (deterministic for the generator state).
Eigen::Matrix3d random_rotation(std::uint64_t seed);

}  // namespace gk::host::synthetic
