#pragma once
// Point-cloud readers: PCD (ascii, binary), PLY (ascii, binary little/big endian) and XYZ text, plus
// one loader that also turns OBJ/STL/PLY meshes into clouds by surface sampling.
//
// Errors throw InputError with one line "<file>: <reason>": missing or unreadable file, unknown
// extension, empty file, malformed header or data, truncated binary data, PCD binary_compressed,
// no points, fewer than 2 finite points, a coordinate beyond +-1e6 m. Every count in a header (points,
// vertices, faces, list lengths, in every element) is checked against the bytes present before
// anything is allocated. The parsers drop non-finite points (NaN/Inf) and count them in
// CloudReadResult::dropped_non_finite; load_cloud() refuses them unless LoadOptions::drop_non_finite.
// Not real-time: allocates, reads whole files.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "host/perception/point_cloud.hpp"

namespace gk::host {

enum class CloudFormat { Pcd, Ply, Xyz };

struct CloudReadResult {
  PointCloud points;                   // finite points only
  std::size_t dropped_non_finite = 0;  // points dropped because a coordinate was NaN or Inf
  std::string first_non_finite;        // where the first of them is, e.g. "XYZ line 4", "PLY vertex 7"
  std::string format;                  // e.g. "ply binary_little_endian", "pcd ascii", "xyz"
  std::size_t ply_faces = 0;           // PLY only: number of faces declared in the header
};

// Format from the file extension (case-insensitive): .pcd, .ply, .xyz/.txt/.pts/.asc.
std::optional<CloudFormat> cloud_format_from_path(const std::string& path);

// Parses a whole file image already in memory. `name` is used in error messages.
CloudReadResult parse_point_cloud(std::string_view bytes, CloudFormat format,
                                  const std::string& name = "<memory>");

// Reads a point-cloud file chosen by extension.
CloudReadResult read_point_cloud(const std::string& path);

// Most surface samples load_cloud() takes from a mesh.
inline constexpr std::size_t kMaxMeshSamples = 10'000'000;

struct LoadOptions {
  std::size_t mesh_samples = 100000;  // surface samples when the file is a mesh, 1..kMaxMeshSamples
  std::uint64_t seed = 1;             // sampling seed
  bool sample_ply_meshes = true;      // a PLY with faces is sampled as a mesh, else its vertices used
  bool drop_non_finite = false;       // drop NaN/Inf points (organised sensor clouds) instead of refusing
};

struct LoadedCloud {
  PointCloud points;
  std::size_t dropped_non_finite = 0;
  std::string source;  // "ply binary_little_endian", "mesh obj (1200 triangles)", ...
};

// Loads a cloud from a cloud file (.pcd .ply .xyz ...) or a mesh (.obj .stl, .ply with faces).
// Throws InputError for a bad file, a non-finite point (naming it, unless drop_non_finite), a mesh
// without surface area, or mesh_samples outside 1..kMaxMeshSamples.
LoadedCloud load_cloud(const std::string& path, const LoadOptions& options = {});

}  // namespace gk::host
