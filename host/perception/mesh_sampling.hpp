#pragma once
// Mesh import (assimp: OBJ, STL, PLY and whatever else assimp reads) and area-weighted uniform
// surface sampling. Mesh coordinates are taken as metres. Not real-time.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "host/perception/point_cloud.hpp"

namespace gk::host {

// Reads every mesh of the file, node transforms applied, polygons triangulated.
// Throws InputError("<path>: <reason>") when the file cannot be read or holds no triangles.
TriangleMesh read_mesh(const std::string& path);

// The same from a file image in memory; `extension` ("obj", "stl", "ply", ...) picks the format.
// Before assimp sees the bytes, the counts of a PLY (every element and list) and of a binary STL are
// checked against the bytes present, so a short file cannot make the import allocate without bound.
// Vertices must be finite and within +-1e6 (file units).
TriangleMesh parse_mesh(std::string_view bytes, const std::string& extension, const std::string& name);

// `count` points uniformly distributed over the surface area (triangles chosen with probability
// proportional to area, uniform barycentric inside). Deterministic for a given seed.
// Throws std::invalid_argument when the mesh has no area.
PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

// Total surface area (m^2).
double surface_area(const TriangleMesh& mesh);

}  // namespace gk::host
