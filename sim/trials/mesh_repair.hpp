#pragma once
// Making a mesh file fit for contact: merge duplicate vertices, orient the faces consistently, fill the
// holes (each boundary loop triangulated and refined to the surrounding edge length), decimate to a face
// budget in even triangles (edge collapse with Lindstrom-Turk cost and placement, isotropic remeshing)
// and normalise (up axis to +z, footprint centre at the origin, lowest point at z = 0, longest side =
// size). Uses CGAL's Polygon_mesh_processing and Surface_mesh_simplification (kept out of every header).
// Not real-time code.

#include <cstddef>
#include <string>

#include "sim/plant/surface_mesh.hpp"
#include "sim/trials/object_spec.hpp"

namespace gk::sim {

enum class UpAxis : std::uint8_t { kX, kY, kZ };  // the file's up direction, rotated onto +z

struct MeshRepairOptions {
  std::size_t max_faces = kMeshTriangleBudget;  // decimate above this; 0 = keep every face
  bool fill_holes = true;
  UpAxis up = UpAxis::kZ;
  double size_m = 0;  // longest side after repair; 0 = keep the file's scale
};

struct MeshRepairResult {
  SurfaceMesh mesh;   // closed and outward oriented when error is empty
  std::string error;  // one line, empty on success
  std::size_t faces_in = 0;
  std::size_t vertices_in = 0;
  std::size_t duplicate_vertices = 0;  // merged
  std::size_t holes_filled = 0;
  std::size_t faces_out = 0;
  bool ok() const { return error.empty(); }
};

MeshRepairResult repair_mesh(const SurfaceMesh& raw, const MeshRepairOptions& options = {});

// Writes a binary little-endian PLY (float vertices, uchar/int faces). Returns "" or one line saying why not.
std::string write_ply(const SurfaceMesh& mesh, const std::string& path);

}  // namespace gk::sim
