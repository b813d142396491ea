#include "sim/plant/surface_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "hal/base/units.hpp"

namespace gk::sim {
namespace {

// Merges vertices closer than `tol` (on a grid of that size), so separately generated patches share
// their seams and the mesh becomes closed by index.
void weld_vertices(SurfaceMesh& mesh, double tol = 1e-9) {
  std::map<std::tuple<long long, long long, long long>, int> index_of;
  std::vector<int> remap(mesh.vertices.size());
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    const auto key =
        std::make_tuple(std::llround(v.x() / tol), std::llround(v.y() / tol), std::llround(v.z() / tol));
    auto [it, inserted] = index_of.emplace(key, static_cast<int>(kept.size()));
    if (inserted) kept.push_back(v);
    remap[i] = it->second;
  }
  std::vector<std::array<int, 3>> faces;
  faces.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) {
    const std::array<int, 3> g = {remap[f[0]], remap[f[1]], remap[f[2]]};
    if (g[0] != g[1] && g[1] != g[2] && g[0] != g[2]) faces.push_back(g);
  }
  mesh.vertices = std::move(kept);
  mesh.faces = std::move(faces);
}

// Makes the faces point outwards (positive enclosed volume).
void orient_outward(SurfaceMesh& mesh) {
  if (compute_mass_properties(mesh).volume < 0) flip_faces(mesh);
}

int add_vertex(SurfaceMesh& m, const Eigen::Vector3d& v) {
  m.vertices.push_back(v);
  return static_cast<int>(m.vertices.size()) - 1;
}

// A quad grid patch: corner + u * s + v * t for s, t in [0, 1], nu x nv cells, faces CCW about u x v.
void add_grid(SurfaceMesh& m, const Eigen::Vector3d& corner, const Eigen::Vector3d& u,
              const Eigen::Vector3d& v, int nu, int nv) {
  const int base = static_cast<int>(m.vertices.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) add_vertex(m, corner + u * (double(i) / nu) + v * (double(j) / nv));
  auto id = [&](int i, int j) { return base + j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

int cells(double length, double max_edge) {
  return std::max(1, static_cast<int>(std::ceil(length / std::max(max_edge, 1e-6) - 1e-9)));
}

}  // namespace

void SurfaceMesh::append(const SurfaceMesh& other, const Eigen::Isometry3d& pose) {
  const int base = static_cast<int>(vertices.size());
  for (const auto& v : other.vertices) vertices.push_back(pose * v);
  for (const auto& f : other.faces) faces.push_back({f[0] + base, f[1] + base, f[2] + base});
}

MeshMassProperties compute_mass_properties(const SurfaceMesh& mesh) {
  MeshMassProperties p;
  double volume = 0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // integral of x x^T over the volume
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    const double v = a.dot(b.cross(c)) / 6.0;  // signed tetrahedron with the origin
    const Eigen::Vector3d s = a + b + c;
    volume += v;
    first_moment += v * s / 4.0;
    covariance += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  p.volume = volume;
  if (std::abs(volume) < 1e-30) return p;
  p.centroid = first_moment / volume;
  const Eigen::Matrix3d cov_c = covariance - volume * p.centroid * p.centroid.transpose();
  p.unit_inertia = (cov_c.trace() * Eigen::Matrix3d::Identity() - cov_c) / volume;
  return p;
}

std::string check_closed_mesh(const SurfaceMesh& mesh) {
  if (mesh.faces.empty()) return "no faces";
  const int n = static_cast<int>(mesh.vertices.size());
  std::map<std::pair<int, int>, int> directed;
  for (std::size_t k = 0; k < mesh.faces.size(); ++k) {
    const auto& f = mesh.faces[k];
    for (int i : f)
      if (i < 0 || i >= n)
        return "face " + std::to_string(k) + " has vertex index " + std::to_string(i) + " out of range";
    const Eigen::Vector3d e1 = mesh.vertices[f[1]] - mesh.vertices[f[0]];
    const Eigen::Vector3d e2 = mesh.vertices[f[2]] - mesh.vertices[f[0]];
    if (e1.cross(e2).norm() < 1e-14) return "face " + std::to_string(k) + " is degenerate (zero area)";
    for (int e = 0; e < 3; ++e) ++directed[{f[e], f[(e + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    const int back = reverse == directed.end() ? 0 : reverse->second;
    if (count != 1 || back != 1) {
      std::ostringstream os;
      os << "not a closed, consistently oriented surface (edge " << edge.first << "-" << edge.second
         << " used " << count << "x forward, " << back << "x backward)";
      return os.str();
    }
  }
  return {};
}

void flip_faces(SurfaceMesh& mesh) {
  for (auto& f : mesh.faces) std::swap(f[1], f[2]);
}

SurfaceMesh refine_mesh(const SurfaceMesh& mesh, double max_edge, std::size_t max_faces) {
  SurfaceMesh m = mesh;
  auto longest_edge = [](const SurfaceMesh& x) {
    double longest = 0;
    for (const auto& f : x.faces)
      for (int e = 0; e < 3; ++e)
        longest = std::max(longest, (x.vertices[f[(e + 1) % 3]] - x.vertices[f[e]]).norm());
    return longest;
  };
  while (longest_edge(m) > max_edge && 4 * m.faces.size() <= max_faces) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      const int i = add_vertex(m, (m.vertices[a] + m.vertices[b]) / 2);
      midpoint.emplace(key, i);
      return i;
    };
    std::vector<std::array<int, 3>> faces;
    faces.reserve(4 * m.faces.size());
    for (const auto& f : m.faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      faces.push_back({f[0], ab, ca});
      faces.push_back({ab, f[1], bc});
      faces.push_back({ca, bc, f[2]});
      faces.push_back({ab, bc, ca});
    }
    m.faces = std::move(faces);
  }
  return m;
}

SurfaceMesh make_box_mesh(const Eigen::Vector3d& size, double max_edge) {
  SurfaceMesh m;
  const Eigen::Vector3d h = size / 2;
  const int nx = cells(size.x(), max_edge), ny = cells(size.y(), max_edge), nz = cells(size.z(), max_edge);
  const Eigen::Vector3d ex(size.x(), 0, 0), ey(0, size.y(), 0), ez(0, 0, size.z());
  // Each face as a grid whose u x v points outwards.
  add_grid(m, Eigen::Vector3d(-h.x(), -h.y(), -h.z()), ey, ex, ny, nx);  // z-
  add_grid(m, Eigen::Vector3d(-h.x(), -h.y(), h.z()), ex, ey, nx, ny);   // z+
  add_grid(m, Eigen::Vector3d(-h.x(), -h.y(), -h.z()), ex, ez, nx, nz);  // y-
  add_grid(m, Eigen::Vector3d(-h.x(), h.y(), -h.z()), ez, ex, nz, nx);   // y+
  add_grid(m, Eigen::Vector3d(-h.x(), -h.y(), -h.z()), ez, ey, nz, ny);  // x-
  add_grid(m, Eigen::Vector3d(h.x(), -h.y(), -h.z()), ey, ez, ny, nz);   // x+
  weld_vertices(m);
  orient_outward(m);
  return m;
}

SurfaceMesh make_cylinder_mesh(double radius, double length, double max_edge) {
  SurfaceMesh m;
  const int seg = std::max(12, cells(2 * units::kPi * radius, max_edge));
  const int rows = cells(length, max_edge);
  const int rings = cells(radius, max_edge);
  auto ring_point = [&](double r, int k, double z) {
    const double a = 2 * units::kPi * k / seg;
    return Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
  };
  // Side.
  for (int j = 0; j < rows; ++j) {
    const double z0 = -length / 2 + length * j / rows, z1 = -length / 2 + length * (j + 1) / rows;
    for (int k = 0; k < seg; ++k) {
      const int a = add_vertex(m, ring_point(radius, k, z0)),
                b = add_vertex(m, ring_point(radius, k + 1, z0));
      const int c = add_vertex(m, ring_point(radius, k + 1, z1)),
                d = add_vertex(m, ring_point(radius, k, z1));
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  }
  // Caps: concentric rings around a centre vertex.
  for (double z : {-length / 2, length / 2}) {
    const bool top = z > 0;
    const int centre = add_vertex(m, Eigen::Vector3d(0, 0, z));
    for (int i = 0; i < rings; ++i) {
      const double r0 = radius * i / rings, r1 = radius * (i + 1) / rings;
      for (int k = 0; k < seg; ++k) {
        const int b = add_vertex(m, ring_point(r1, k, z)), c = add_vertex(m, ring_point(r1, k + 1, z));
        if (i == 0) {
          if (top)
            m.faces.push_back({centre, b, c});
          else
            m.faces.push_back({centre, c, b});
          continue;
        }
        const int a = add_vertex(m, ring_point(r0, k, z)), d = add_vertex(m, ring_point(r0, k + 1, z));
        if (top) {
          m.faces.push_back({a, b, c});
          m.faces.push_back({a, c, d});
        } else {
          m.faces.push_back({a, c, b});
          m.faces.push_back({a, d, c});
        }
      }
    }
  }
  weld_vertices(m);
  orient_outward(m);
  return m;
}

SurfaceMesh make_ellipsoid_mesh(const Eigen::Vector3d& semi_axes, int segments) {
  SurfaceMesh m;
  const int lon = std::max(8, segments), lat = std::max(4, segments / 2);
  auto point = [&](int i, int k) {  // i in [0, lat] from the south pole, k around
    const double theta = units::kPi * i / lat - units::kPi / 2, phi = 2 * units::kPi * k / lon;
    return Eigen::Vector3d(semi_axes.x() * std::cos(theta) * std::cos(phi),
                           semi_axes.y() * std::cos(theta) * std::sin(phi), semi_axes.z() * std::sin(theta));
  };
  for (int i = 0; i < lat; ++i)
    for (int k = 0; k < lon; ++k) {
      const int a = add_vertex(m, point(i, k)), b = add_vertex(m, point(i, k + 1));
      const int c = add_vertex(m, point(i + 1, k + 1)), d = add_vertex(m, point(i + 1, k));
      if (i != 0) m.faces.push_back({a, b, c});
      if (i != lat - 1) m.faces.push_back({a, c, d});
    }
  weld_vertices(m);
  orient_outward(m);
  return m;
}

SurfaceMesh make_torus_arc_mesh(double major, double minor, double arc, int segments, int sides) {
  SurfaceMesh m;
  auto point = [&](int i, int j) {
    const double theta = -arc / 2 + arc * i / segments, phi = 2 * units::kPi * j / sides;
    const Eigen::Vector3d radial(std::cos(theta), 0, std::sin(theta));
    return Eigen::Vector3d(major * radial +
                           minor * (std::cos(phi) * radial + std::sin(phi) * Eigen::Vector3d::UnitY()));
  };
  for (int i = 0; i < segments; ++i)
    for (int j = 0; j < sides; ++j) {
      const int a = add_vertex(m, point(i, j)), b = add_vertex(m, point(i + 1, j));
      const int c = add_vertex(m, point(i + 1, j + 1)), d = add_vertex(m, point(i, j + 1));
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  for (int end = 0; end < 2; ++end) {
    const int i = end == 0 ? 0 : segments;
    const double theta = -arc / 2 + arc * i / segments;
    const int centre = add_vertex(m, major * Eigen::Vector3d(std::cos(theta), 0, std::sin(theta)));
    for (int j = 0; j < sides; ++j) {
      const int a = add_vertex(m, point(i, j)), b = add_vertex(m, point(i, j + 1));
      if (end == 0)
        m.faces.push_back({centre, a, b});
      else
        m.faces.push_back({centre, b, a});
    }
  }
  weld_vertices(m);
  orient_outward(m);
  return m;
}

}  // namespace gk::sim
