// Synthetic primitives and test objects.
#include "host/perception/synthetic.hpp"

#include <cmath>

#include "host/perception/random.hpp"

namespace gk::host::synthetic {
namespace {
constexpr double kPi = 3.14159265358979323846;

TriangleMesh make(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3i>& t,
                  const Eigen::Isometry3d& pose) {
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = pose * v[i];
  m.triangles.resize(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) m.triangles.col(static_cast<Eigen::Index>(i)) = t[i];
  return m;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}
}  // namespace

TriangleMesh box(const Eigen::Vector3d& e, const Eigen::Isometry3d& pose) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) {
    v.emplace_back((i & 1 ? 0.5 : -0.5) * e.x(), (i & 2 ? 0.5 : -0.5) * e.y(), (i & 4 ? 0.5 : -0.5) * e.z());
  }
  // Outward counter-clockwise quads split in two.
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Eigen::Vector3i> t;
  for (const auto& f : q) {
    t.emplace_back(f[0], f[1], f[2]);
    t.emplace_back(f[0], f[2], f[3]);
  }
  return make(v, t, pose);
}

TriangleMesh cylinder(double radius, double height, int segments, const Eigen::Isometry3d& pose) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  const int n = std::max(segments, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    v.emplace_back(radius * std::cos(a), radius * std::sin(a), -0.5 * height);
    v.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.5 * height);
  }
  const int bottom = static_cast<int>(v.size());
  v.emplace_back(0, 0, -0.5 * height);
  const int top = static_cast<int>(v.size());
  v.emplace_back(0, 0, 0.5 * height);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * j, t1 = 2 * j + 1;
    t.emplace_back(b0, b1, t1);
    t.emplace_back(b0, t1, t0);
    t.emplace_back(bottom, b1, b0);
    t.emplace_back(top, t0, t1);
  }
  return make(v, t, pose);
}

TriangleMesh torus_arc(double R, double r, double from, double to, int segments, int tube_segments,
                       const Eigen::Isometry3d& pose) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  const int n = std::max(segments, 1), m = std::max(tube_segments, 3);
  for (int i = 0; i <= n; ++i) {
    const double th = from + (to - from) * i / n;
    const Eigen::Vector3d radial(std::cos(th), 0, std::sin(th));
    for (int j = 0; j < m; ++j) {
      const double ph = 2 * kPi * j / m;
      v.push_back((R + r * std::cos(ph)) * radial + r * std::sin(ph) * Eigen::Vector3d::UnitY());
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j, b = i * m + (j + 1) % m, c = (i + 1) * m + (j + 1) % m, d = (i + 1) * m + j;
      t.emplace_back(a, b, c);
      t.emplace_back(a, c, d);
    }
  }
  return make(v, t, pose);
}

void append(TriangleMesh& mesh, const TriangleMesh& part) {
  const Eigen::Index nv = mesh.vertices.cols(), nt = mesh.triangles.cols();
  mesh.vertices.conservativeResize(3, nv + part.vertices.cols());
  mesh.vertices.rightCols(part.vertices.cols()) = part.vertices;
  mesh.triangles.conservativeResize(3, nt + part.triangles.cols());
  mesh.triangles.rightCols(part.triangles.cols()) = part.triangles.array() + static_cast<int>(nv);
}

TriangleMesh l_shape() {
  TriangleMesh m = box({0.20, 0.05, 0.05}, at(0.10, 0.025, 0.025));
  append(m, box({0.05, 0.15, 0.05}, at(0.025, 0.125, 0.025)));
  return m;
}

TriangleMesh t_shape() {
  TriangleMesh m = box({0.20, 0.04, 0.04}, at(0.0, 0.0, 0.18));
  append(m, box({0.04, 0.04, 0.16}, at(0.0, 0.0, 0.08)));
  return m;
}

TriangleMesh mug() {
  TriangleMesh m = cylinder(0.04, 0.10, 64, at(0, 0, 0.05));
  append(m, torus_arc(0.028, 0.007, -0.5 * kPi, 0.5 * kPi, 24, 12, at(0.04, 0, 0.05)));
  return m;
}

TriangleMesh sprayer() {
  TriangleMesh m = cylinder(0.04, 0.16, 64, at(0, 0, 0.08));  // bottle body
  append(m, cylinder(0.014, 0.03, 32, at(0, 0, 0.175)));      // neck
  append(m, box({0.10, 0.036, 0.045}, at(0.02, 0, 0.2125)));  // trigger head
  append(m, box({0.012, 0.022, 0.055}, at(0.05, 0, 0.165)));  // trigger
  return m;
}

PointCloud box_volume_points(const Eigen::Vector3d& extents, std::size_t count, std::uint64_t seed,
                             const Eigen::Isometry3d& pose) {
  Rng rng(seed);
  PointCloud out(3, static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d p(rng.uniform(-0.5, 0.5) * extents.x(), rng.uniform(-0.5, 0.5) * extents.y(),
                            rng.uniform(-0.5, 0.5) * extents.z());
    out.col(static_cast<Eigen::Index>(i)) = pose * p;
  }
  return out;
}

Eigen::Matrix3d random_rotation(std::uint64_t seed) {
  Rng rng(seed);
  Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace gk::host::synthetic
