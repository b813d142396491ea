// Voxel grid, RANSAC plane, table removal and Euclidean clustering.
#include "host/perception/processing.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "host/perception/random.hpp"

namespace gk::host {
namespace {

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

CellKey cell_of(const Eigen::Vector3d& p, double inv) {
  return {static_cast<std::int64_t>(std::floor(p.x() * inv)),
          static_cast<std::int64_t>(std::floor(p.y() * inv)),
          static_cast<std::int64_t>(std::floor(p.z() * inv))};
}

// Least-squares plane through the listed points (normal = smallest principal axis).
Plane fit_plane_lsq(const PointCloud& cloud, const std::vector<std::uint32_t>& idx) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (auto i : idx) mean += cloud.col(i);
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (auto i : idx) {
    const Eigen::Vector3d d = cloud.col(i) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Plane p;
  p.normal = es.eigenvectors().col(0).normalized();
  p.offset = -p.normal.dot(mean);
  return p;
}

std::vector<std::uint32_t> band(const PointCloud& cloud, const Plane& plane, double threshold) {
  std::vector<std::uint32_t> out;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    if (std::abs(plane.signed_distance(cloud.col(i))) <= threshold)
      out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, double leaf) {
  if (!(leaf > 0.0)) throw std::invalid_argument("voxel_downsample: leaf size must be > 0");
  const double inv = 1.0 / leaf;
  std::unordered_map<CellKey, std::uint32_t, CellHash> slot;
  slot.reserve(static_cast<std::size_t>(cloud.cols()));
  std::vector<Eigen::Vector3d> sum;
  std::vector<std::uint32_t> count;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    const Eigen::Vector3d p = cloud.col(i);
    const auto [it, inserted] = slot.try_emplace(cell_of(p, inv), static_cast<std::uint32_t>(sum.size()));
    if (inserted) {
      sum.push_back(p);
      count.push_back(1);
    } else {
      sum[it->second] += p;
      ++count[it->second];
    }
  }
  PointCloud out(3, static_cast<Eigen::Index>(sum.size()));
  for (std::size_t k = 0; k < sum.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = sum[k] / count[k];
  return out;
}

PlaneFit fit_plane_ransac(const PointCloud& cloud, const RansacOptions& options) {
  const Eigen::Index n = cloud.cols();
  if (n < 3) throw std::invalid_argument("fit_plane_ransac: need at least 3 points");
  Rng rng(options.seed);
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  if (options.axis) axis = options.axis->normalized();
  const double min_cos = std::cos(options.max_angle);
  Plane best;
  std::size_t best_count = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const auto a = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(n)));
    const auto b = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(n)));
    const auto c = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(n)));
    const Eigen::Vector3d nrm = (cloud.col(b) - cloud.col(a)).cross(cloud.col(c) - cloud.col(a));
    const double len = nrm.norm();
    if (!(len > 1e-12)) continue;
    Plane p;
    p.normal = nrm / len;
    if (options.axis && std::abs(p.normal.dot(axis)) < min_cos) continue;
    p.offset = -p.normal.dot(cloud.col(a));
    std::size_t count = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (std::abs(p.signed_distance(cloud.col(i))) <= options.distance_threshold) ++count;
    }
    if (count > best_count) {
      best_count = count;
      best = p;
    }
  }
  PlaneFit fit;
  if (best_count < 3) return fit;
  fit.inliers = band(cloud, best, options.distance_threshold);
  Plane refined = fit_plane_lsq(cloud, fit.inliers);
  if (refined.normal.dot(best.normal) < 0) {
    refined.normal = -refined.normal;
    refined.offset = -refined.offset;
  }
  const auto refined_inliers = band(cloud, refined, options.distance_threshold);
  if (refined_inliers.size() >= fit.inliers.size()) {
    fit.plane = refined;
    fit.inliers = refined_inliers;
  } else {
    fit.plane = best;
  }
  return fit;
}

TableRemoval remove_table_plane(const PointCloud& cloud, const TableOptions& options) {
  if (cloud.cols() < 3) throw std::invalid_argument("remove_table_plane: need at least 3 points");
  TableRemoval out;
  Plane table;
  if (options.gravity) {
    const Eigen::Vector3d up = -options.gravity->normalized();
    // Heights along `up`; the table is the most populated slab of width 2*threshold.
    Eigen::VectorXd h = up.transpose() * cloud;
    const double lo = h.minCoeff();
    const double bin = options.distance_threshold;
    const auto bins = static_cast<std::size_t>(std::min((h.maxCoeff() - lo) / bin, 1e7)) + 1;
    std::vector<std::size_t> hist(bins, 0);
    for (Eigen::Index i = 0; i < h.size(); ++i) ++hist[static_cast<std::size_t>((h(i) - lo) / bin)];
    std::size_t best_bin = 0, best = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      const std::size_t c = hist[b] + (b + 1 < bins ? hist[b + 1] : 0);
      if (c > best) {
        best = c;
        best_bin = b;
      }
    }
    // Refine the height as the mean of the points in the winning slab.
    const double h0 = lo + bin * static_cast<double>(best_bin), h1 = h0 + 2 * bin;
    double sum = 0;
    std::size_t cnt = 0;
    for (Eigen::Index i = 0; i < h.size(); ++i) {
      if (h(i) >= h0 && h(i) < h1) {
        sum += h(i);
        ++cnt;
      }
    }
    table.normal = up;
    table.offset = -sum / static_cast<double>(std::max<std::size_t>(cnt, 1));
  } else {
    RansacOptions ro;
    ro.distance_threshold = options.distance_threshold;
    ro.iterations = options.ransac_iterations;
    ro.seed = options.seed;
    const PlaneFit fit = fit_plane_ransac(cloud, ro);
    if (fit.inliers.empty()) throw std::runtime_error("remove_table_plane: no plane found");
    table = fit.plane;
    // Orient the normal towards the side with more off-plane points (the objects).
    std::size_t above = 0, below = 0;
    for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
      const double d = table.signed_distance(cloud.col(i));
      if (d > options.distance_threshold) ++above;
      if (d < -options.distance_threshold) ++below;
    }
    if (below > above) {
      table.normal = -table.normal;
      table.offset = -table.offset;
    }
  }
  out.table = table;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    const double d = table.signed_distance(cloud.col(i));
    if (d > options.distance_threshold) {
      out.object_indices.push_back(static_cast<std::uint32_t>(i));
    } else if (d >= -options.distance_threshold) {
      ++out.table_points;
    }
  }
  out.objects = select(cloud, out.object_indices);
  return out;
}

std::vector<std::vector<std::uint32_t>> euclidean_clusters(const PointCloud& cloud,
                                                           const ClusterOptions& options) {
  if (!(options.tolerance > 0.0)) throw std::invalid_argument("euclidean_clusters: tolerance must be > 0");
  const double inv = 1.0 / options.tolerance;
  const double tol2 = options.tolerance * options.tolerance;
  const auto n = static_cast<std::size_t>(cloud.cols());
  // Bucket points by cell: cell -> list of point indices (via sorted order).
  std::unordered_map<CellKey, std::vector<std::uint32_t>, CellHash> grid;
  grid.reserve(n / 4 + 1);
  for (std::size_t i = 0; i < n; ++i)
    grid[cell_of(cloud.col(static_cast<Eigen::Index>(i)), inv)].push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::vector<std::uint32_t>> clusters;
  std::vector<std::uint32_t> stack;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (seen[seed]) continue;
    std::vector<std::uint32_t> cluster;
    stack.assign(1, static_cast<std::uint32_t>(seed));
    seen[seed] = 1;
    while (!stack.empty()) {
      const std::uint32_t i = stack.back();
      stack.pop_back();
      cluster.push_back(i);
      const Eigen::Vector3d p = cloud.col(i);
      const CellKey c = cell_of(p, inv);
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find({c.x + dx, c.y + dy, c.z + dz});
            if (it == grid.end()) continue;
            for (std::uint32_t j : it->second) {
              if (!seen[j] && (cloud.col(j) - p).squaredNorm() <= tol2) {
                seen[j] = 1;
                stack.push_back(j);
              }
            }
          }
        }
      }
    }
    if (cluster.size() >= options.min_size && cluster.size() <= options.max_size) {
      std::sort(cluster.begin(), cluster.end());
      clusters.push_back(std::move(cluster));
    }
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

PointCloud select(const PointCloud& cloud, const std::vector<std::uint32_t>& indices) {
  PointCloud out(3, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k)
    out.col(static_cast<Eigen::Index>(k)) = cloud.col(indices[k]);
  return out;
}

}  // namespace gk::host
