#include "sim/trials/mesh_repair.hpp"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

namespace gk::sim {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;

Eigen::Vector3d up_to_z(const Eigen::Vector3d& p, UpAxis up) {
  switch (up) {
    case UpAxis::kX:
      return {-p.z(), p.y(), p.x()};  // +x onto +z (a turn about y)
    case UpAxis::kY:
      return {p.x(), -p.z(), p.y()};  // +y onto +z (a turn about x)
    case UpAxis::kZ:
      break;
  }
  return p;
}

}  // namespace

MeshRepairResult repair_mesh(const SurfaceMesh& raw, const MeshRepairOptions& options) {
  MeshRepairResult r;
  r.faces_in = raw.faces.size();
  r.vertices_in = raw.vertices.size();
  std::vector<Point> points;
  points.reserve(raw.vertices.size());
  for (const Eigen::Vector3d& v : raw.vertices) {
    const Eigen::Vector3d p = up_to_z(v, options.up);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(raw.faces.size());
  for (const auto& f : raw.faces) {
    for (const int i : f) {
      if (i < 0 || static_cast<std::size_t>(i) >= raw.vertices.size()) {
        r.error = "face vertex index out of range";
        return r;
      }
    }
    polygons.push_back(
        {static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]), static_cast<std::size_t>(f[2])});
  }
  // Duplicate points and degenerate or repeated faces go; the soup is then oriented consistently
  // (non-manifold vertices are split) and becomes a halfedge mesh.
  PMP::repair_polygon_soup(points, polygons);
  r.duplicate_vertices = raw.vertices.size() - points.size();
  PMP::orient_polygon_soup(points, polygons);
  CgalMesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  if (options.fill_holes) {
    std::vector<CgalMesh::Halfedge_index> borders;
    PMP::extract_boundary_cycles(mesh, std::back_inserter(borders));
    for (const CgalMesh::Halfedge_index h : borders) {
      std::vector<CgalMesh::Face_index> faces;
      std::vector<CgalMesh::Vertex_index> vertices;
      PMP::triangulate_and_refine_hole(mesh, h, std::back_inserter(faces), std::back_inserter(vertices));
      r.holes_filled += faces.empty() ? 0 : 1;
    }
  }
  if (!CGAL::is_closed(mesh)) {
    r.error = options.fill_holes ? "holes remain after filling" : "the mesh has holes (fill them)";
    return r;
  }
  if (options.max_faces > 0 && mesh.number_of_faces() > options.max_faces) {
    // Edge collapse to twice the budget, then isotropic remeshing to even triangles of the edge length
    // that tiles the area with 90 % of the budget (the plant puts one support point per face and splits
    // every face of a mesh with any edge longer than 20 mm), then edge collapse to the budget if needed.
    // A closed triangle mesh has 3/2 edges per face.
    const auto collapse_to = [&mesh](std::size_t faces) {
      if (mesh.number_of_faces() <= faces) return;
      SMS::Count_stop_predicate<CgalMesh> stop(faces * 3 / 2);
      SMS::edge_collapse(mesh, stop);
      mesh.collect_garbage();
    };
    collapse_to(2 * options.max_faces);
    const double area = PMP::area(mesh);
    const double equilateral = std::sqrt(3.0) / 4.0;  // area of a triangle of unit edges
    const double edge = std::sqrt(area / (0.9 * static_cast<double>(options.max_faces) * equilateral));
    PMP::isotropic_remeshing(faces(mesh), edge, mesh, CGAL::parameters::number_of_iterations(3));
    mesh.collect_garbage();
    collapse_to(options.max_faces);
  }
  std::vector<int> index(mesh.number_of_vertices(), -1);
  for (const CgalMesh::Vertex_index v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    index[static_cast<std::size_t>(v)] = static_cast<int>(r.mesh.vertices.size());
    r.mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (const CgalMesh::Face_index f : mesh.faces()) {
    std::array<int, 3> tri{};
    int n = 0;
    for (const CgalMesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (n < 3) tri[static_cast<std::size_t>(n)] = index[static_cast<std::size_t>(v)];
      ++n;
    }
    if (n != 3) {
      r.error = "a face with " + std::to_string(n) + " vertices after repair";
      return r;
    }
    r.mesh.faces.push_back(tri);
  }
  if (compute_mass_properties(r.mesh).volume < 0) flip_faces(r.mesh);
  normalize_mesh(r.mesh, options.size_m);
  if (const std::string problem = check_closed_mesh(r.mesh); !problem.empty()) {
    r.error = "not closed after repair: " + problem;
    return r;
  }
  r.faces_out = r.mesh.faces.size();
  return r;
}

std::string write_ply(const SurfaceMesh& input, const std::string& path) {
  // assimp 5.2 skips whitespace and NUL bytes after end_header, eating the first data byte when it is one
  // of them (the low mantissa byte of the first x): a vertex whose first byte is safe goes first, and if
  // there is none (a cube of 80 mm: every x is +-0.04, bytes 0a d7 23 3d), the first x moves by float ulps.
  SurfaceMesh mesh = input;
  const auto unsafe = [](float x) {
    unsigned char b[sizeof(x)];
    std::memcpy(b, &x, sizeof(x));
    return b[0] == 0 || b[0] == ' ' || (b[0] >= '\t' && b[0] <= '\r');
  };
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (unsafe(static_cast<float>(mesh.vertices[i].x()))) continue;
    if (i != 0) {
      std::swap(mesh.vertices[0], mesh.vertices[i]);
      const int k = static_cast<int>(i);
      for (auto& f : mesh.faces)
        for (int& v : f) v = v == 0 ? k : v == k ? 0 : v;
    }
    break;
  }
  if (!mesh.vertices.empty()) {
    float x = static_cast<float>(mesh.vertices[0].x());
    for (int n = 0; n < 16 && unsafe(x); ++n) x = std::nextafter(x, 2 * x + 1);
    mesh.vertices[0].x() = x;
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) return "cannot open for writing";
  out << "ply\nformat binary_little_endian 1.0\ncomment gripkit objects import\n"
      << "element vertex " << mesh.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  const auto put = [&out](const auto& value) {
    char bytes[sizeof(value)];
    std::memcpy(bytes, &value, sizeof(value));  // x86 and ARM gripkit hosts are little-endian
    out.write(bytes, sizeof(value));
  };
  for (const Eigen::Vector3d& v : mesh.vertices) {
    put(static_cast<float>(v.x()));
    put(static_cast<float>(v.y()));
    put(static_cast<float>(v.z()));
  }
  for (const auto& f : mesh.faces) {
    put(std::uint8_t{3});
    put(static_cast<std::int32_t>(f[0]));
    put(static_cast<std::int32_t>(f[1]));
    put(static_cast<std::int32_t>(f[2]));
  }
  out.flush();
  return out ? std::string() : std::string("write failed");
}

}  // namespace gk::sim
