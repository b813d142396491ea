#pragma once
// Loading user object meshes (OBJ, STL, PLY and the other formats assimp reads) at configure time.

#include <string>

#include "sim/plant/surface_mesh.hpp"

namespace gk::sim {

struct MeshLoadResult {
  SurfaceMesh mesh;
  std::string error;  // empty on success, else one line: "mesh '<path>': <reason>"
  bool ok() const { return error.empty(); }
};

// Reads every mesh in the file, triangulates, merges identical vertices, scales by `scale` (file units
// to metres) and checks that the result is one closed, consistently oriented surface (a mesh found to be
// inside out is flipped). Contact needs a closed surface to tell inside from outside.
MeshLoadResult load_mesh_file(const std::string& path, double scale = 1.0);

// The same reading without the surface checks: every triangle of the file, scaled, as it is (possibly
// open, with holes or inside out), for repair tools.
MeshLoadResult read_mesh_file(const std::string& path, double scale = 1.0);

}  // namespace gk::sim
