#pragma once
// One depth-sensor view of an object standing on a table, and the object's points extracted from it as a
// perception front end would: the scene (the object's surface in the world plus a table patch) is seen
// from a pinhole camera with Gaussian range noise (host/perception/view_sampler.hpp), the table plane is
// found (gravity known: the most populated horizontal slab) and removed, and the largest Euclidean
// cluster above it is the object. Units: metres; every point in the world frame (z up).
//
// Footprint completion (optional, on by default): one view shows only the faces turned to the camera, and
// box decomposition of such a shell splits a box into thin slabs of its visible faces (an L-shaped cloud
// has a much smaller two-box cover than one box). Objects that stand on the table occupy the table under
// them, so the object's points are completed with their projections onto the table plane (voxel-thinned):
// the footprint closes the shell from below (what PCL's polygonal-prism extraction assumes too). It adds no
// point above the table and none outside the object's footprint as seen from above. The footprint is an
// exactly planar layer; the decomposition does not split it off as a box of zero thickness
// (DecomposeOptions::min_thickness_m). Deterministic for a given seed. Not real-time (allocates).

#include <cstddef>
#include <cstdint>

#include "host/perception/processing.hpp"
#include "host/perception/view_sampler.hpp"

namespace gk::host::pipeline {

struct SensorViewConfig {
  DepthCamera camera;               // position, target, resolution, field of view, noise_sigma, seed
  double table_z = 0.0;             // table top (m)
  double table_half_size = 0.35;    // the table patch rendered around the camera target (m)
  double table_band = 0.006;        // points within this of the table plane belong to it (m)
  double cluster_tolerance = 0.02;  // Euclidean clustering distance (m): parts seen apart (a sprayer head
                                    // over its neck) are one object
  std::size_t min_cluster_points = 100;
  bool footprint_completion = true;  // add the object's projection onto the table (see above)
  double footprint_leaf = 0.003;     // voxel size of the added footprint points (m)
};

struct SensorView {
  PointCloud scene;                  // every hit of the view (object and table)
  PointCloud object;                 // the largest cluster above the table (+ its footprint, if completed)
  std::size_t seen_points = 0;       // object points the camera saw
  std::size_t footprint_points = 0;  // points added by footprint completion
  Plane table;                       // the fitted table plane (normal up)
  std::size_t table_points = 0;
  std::size_t clusters = 0;  // clusters found above the table
};

// Renders `object_in_world` (its surface, posed in the world) on a table patch and extracts the object.
// Throws std::runtime_error "sensor view: <reason>" when the camera sees no object points.
SensorView sense_object(const TriangleMesh& object_in_world, const SensorViewConfig& config);

// A camera looking at `target` from `position` with `noise_sigma` (m) range noise; 640 x 480 pixels,
// 0.8 rad vertical field of view, up = +z.
DepthCamera make_camera(const Eigen::Vector3d& position, const Eigen::Vector3d& target, double noise_sigma,
                        std::uint64_t seed);

}  // namespace gk::host::pipeline
