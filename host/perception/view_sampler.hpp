#pragma once
// Simulated single-view depth sensor: renders a triangle mesh from a pinhole camera with a z-buffer
// and returns the visible surface points, one per hit pixel, with Gaussian range noise.
// Deterministic for a given seed. Units: metres. Not real-time (allocates a width*height buffer).

#include <cstdint>

#include "host/perception/point_cloud.hpp"

namespace gk::host {

struct DepthCamera {
  Eigen::Vector3d position = Eigen::Vector3d(0.6, 0.0, 0.4);
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // looked-at point
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();     // image "up" hint (not parallel to the view axis)
  int width = 320;
  int height = 240;
  double fov_y = 0.7854;     // vertical field of view (rad)
  double near_clip = 0.05;   // triangles with a vertex closer than this are skipped (m)
  double max_range = 10.0;   // farther hits are dropped (m)
  double noise_sigma = 0.0;  // standard deviation of the range noise along the ray (m)
  std::uint64_t seed = 1;
};

// Points (cloud frame = mesh frame) of the surface seen by `camera`, in row-major pixel order.
// Throws std::invalid_argument for a degenerate camera (zero view direction, up parallel to it,
// non-positive size or field of view).
PointCloud sample_view(const TriangleMesh& mesh, const DepthCamera& camera);

}  // namespace gk::host
