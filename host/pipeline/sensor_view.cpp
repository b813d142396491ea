#include "host/pipeline/sensor_view.hpp"

#include <stdexcept>
#include <string>

#include "host/perception/synthetic.hpp"

namespace gk::host::pipeline {

DepthCamera make_camera(const Eigen::Vector3d& position, const Eigen::Vector3d& target, double noise_sigma,
                        std::uint64_t seed) {
  DepthCamera c;
  c.position = position;
  c.target = target;
  c.up = Eigen::Vector3d::UnitZ();
  c.width = 640;
  c.height = 480;
  c.fov_y = 0.8;
  c.noise_sigma = noise_sigma;
  c.seed = seed;
  return c;
}

SensorView sense_object(const TriangleMesh& object_in_world, const SensorViewConfig& config) {
  // The scene: the object and a square table patch (two triangles, normal up) under the camera target.
  TriangleMesh scene = object_in_world;
  {
    const double h = config.table_half_size;
    const Eigen::Vector3d c(config.camera.target.x(), config.camera.target.y(), config.table_z);
    TriangleMesh table;
    table.vertices.resize(3, 4);
    table.vertices.col(0) = c + Eigen::Vector3d(-h, -h, 0);
    table.vertices.col(1) = c + Eigen::Vector3d(h, -h, 0);
    table.vertices.col(2) = c + Eigen::Vector3d(h, h, 0);
    table.vertices.col(3) = c + Eigen::Vector3d(-h, h, 0);
    table.triangles.resize(3, 2);
    table.triangles.col(0) = Eigen::Vector3i(0, 1, 2);
    table.triangles.col(1) = Eigen::Vector3i(0, 2, 3);
    synthetic::append(scene, table);
  }
  SensorView out;
  out.scene = sample_view(scene, config.camera);
  if (out.scene.cols() < 3) throw std::runtime_error("sensor view: the camera sees nothing");

  TableOptions to;
  to.distance_threshold = config.table_band;
  to.gravity = Eigen::Vector3d(0, 0, -1);
  const TableRemoval removal = remove_table_plane(out.scene, to);
  out.table = removal.table;
  out.table_points = removal.table_points;
  if (removal.objects.cols() == 0) throw std::runtime_error("sensor view: no points above the table");

  ClusterOptions co;
  co.tolerance = config.cluster_tolerance;
  co.min_size = config.min_cluster_points;
  const auto clusters = euclidean_clusters(removal.objects, co);
  out.clusters = clusters.size();
  if (clusters.empty()) {
    throw std::runtime_error("sensor view: no cluster of at least " +
                             std::to_string(config.min_cluster_points) + " points above the table (" +
                             std::to_string(removal.objects.cols()) + " points)");
  }
  out.object = select(removal.objects, clusters.front());
  out.seen_points = static_cast<std::size_t>(out.object.cols());
  if (config.footprint_completion) {
    // Project onto the table plane (n . p + offset = 0), thin with a voxel grid, append.
    const Eigen::Vector3d n = out.table.normal;
    PointCloud projected = out.object;
    for (Eigen::Index i = 0; i < projected.cols(); ++i) {
      projected.col(i) -= out.table.signed_distance(projected.col(i)) * n;
    }
    const PointCloud footprint = voxel_downsample(projected, config.footprint_leaf);
    out.footprint_points = static_cast<std::size_t>(footprint.cols());
    PointCloud completed(3, out.object.cols() + footprint.cols());
    completed << out.object, footprint;
    out.object = std::move(completed);
  }
  return out;
}

}  // namespace gk::host::pipeline
