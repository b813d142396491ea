#pragma once
// Point-cloud processing for object extraction: voxel-grid downsampling, table-plane removal and
// Euclidean clustering. All deterministic for a given input (and seed). Units: metres. Not real-time.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "host/perception/point_cloud.hpp"

namespace gk::host {

// One point per occupied voxel of side `leaf` (> 0): the centroid of the voxel's points. Output order
// is the order in which voxels are first met in the input.
PointCloud voxel_downsample(const PointCloud& cloud, double leaf);

// A plane n . p + offset = 0 with unit normal n.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

struct RansacOptions {
  double distance_threshold = 0.01;  // inlier band half-width (m)
  int iterations = 500;
  std::uint64_t seed = 1;
  // When set, only planes whose normal is within max_angle of this axis are accepted.
  std::optional<Eigen::Vector3d> axis;
  double max_angle = 0.2;  // rad
};

struct PlaneFit {
  Plane plane;
  std::vector<std::uint32_t> inliers;  // ascending indices
};

// The plane with the most inliers (then refined by least squares on them). Throws
// std::invalid_argument for fewer than 3 points; returns no inliers when nothing fits.
PlaneFit fit_plane_ransac(const PointCloud& cloud, const RansacOptions& options = {});

struct TableOptions {
  double distance_threshold = 0.01;  // points closer than this to the table belong to it (m)
  int ransac_iterations = 500;
  std::uint64_t seed = 1;
  // Gravity direction (pointing down) if known: the table is then the most populated horizontal slab
  // (no RANSAC), and RANSAC is not needed.
  std::optional<Eigen::Vector3d> gravity;
};

struct TableRemoval {
  Plane table;                                // normal points up, away from the table (towards the objects)
  PointCloud objects;                         // points above the table band
  std::vector<std::uint32_t> object_indices;  // their indices in the input
  std::size_t table_points = 0;               // points in the band
};

// Finds the supporting plane and keeps the points above it (points below it are dropped too).
TableRemoval remove_table_plane(const PointCloud& cloud, const TableOptions& options = {});

struct ClusterOptions {
  double tolerance = 0.01;  // two points closer than this are in the same cluster (m)
  std::size_t min_size = 30;
  std::size_t max_size = SIZE_MAX;
};

// Connected components under the distance `tolerance`. Clusters outside [min_size, max_size] are
// dropped. Sorted by size (descending), ties by smallest index; indices ascending within a cluster.
std::vector<std::vector<std::uint32_t>> euclidean_clusters(const PointCloud& cloud,
                                                           const ClusterOptions& options = {});

// The columns of `cloud` listed in `indices`.
PointCloud select(const PointCloud& cloud, const std::vector<std::uint32_t>& indices);

}  // namespace gk::host
