#pragma once
// The objects of grasp trials: one object file (JSON, format in docs/objects.md) or one bare mesh file
// becomes an ObjectSpec, a plant ObjectConfig with the figures a trial reports (size, density, friction).
// Object frames follow sim/plant/objects.hpp: origin at the centre of the footprint, z up, so an object
// posed at z = table top stands on the table.
//
// Errors: every loader throws ObjectError with one line "FILE: problem" (unknown JSON fields are errors).
// Not real-time code: loaders read files and allocate.

#include <Eigen/Geometry>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/plant/plant_config.hpp"

namespace gk::sim {

class ObjectError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Largest number of triangles of one mesh part. The plant puts one support spring per face of a mesh
// part and searches the mesh for every contact probe, so its cost grows with the faces: at 4000 faces one
// resting mesh object costs about as much as the rest of the plant (measured in docs/objects.md). Finer
// meshes are refused with a message naming `gripkit objects import`, which decimates them.
inline constexpr std::size_t kMeshTriangleBudget = 4000;

// What an object file does not say.
struct ObjectDefaults {
  double size_m = 0.12;  // longest side of a bare mesh (a hand-sized household object)
  // Light household object (packaging, plastic, a rubber toy): 400 kg/m^3, between foam-filled plastic
  // (about 100) and solid wood (about 700). Mass = density x enclosed volume.
  double density_kg_m3 = 400.0;
  double friction = 0.5;  // Coulomb coefficient (static = dynamic), plastic or cardboard on rubber pads
};

struct ObjectSpec {
  std::string id;           // unique in a set; the plant object's name
  std::string source;       // file it was loaded from ("<primitive>" for make_primitive)
  std::string description;  // one line, may be empty
  ObjectConfig config;      // parts in the object frame, pose identity, name = id
  double size_m = 0;        // longest side of the object's axis-aligned bounding box
  double density_kg_m3 = 0;
  double friction = 0;  // mu_static of config.material
};

// An object file (*.json) or a bare mesh file (any format assimp reads). A bare mesh is scaled so that its
// longest side is defaults.size_m, moved so its footprint centre is the origin and its lowest point z = 0,
// and weighs defaults.density_kg_m3 x its enclosed volume. Mesh paths in an object file are relative to it.
// A mesh that is not closed or has more than kMeshTriangleBudget triangles is an error.
ObjectSpec load_object(const std::string& path, const ObjectDefaults& defaults = {});

// A comma-separated list of object files and directories (each directory: every *.json and mesh file in
// it, sorted by name), loaded in order. An empty list is the config directory's objects/ (object_dir()).
// Two objects with the same id are an error.
std::vector<ObjectSpec> load_objects(const std::string& list, const ObjectDefaults& defaults = {});

// Parses object JSON. `source` names it in errors; mesh paths are relative to `base_dir`.
ObjectSpec parse_object(const std::string& json_text, const std::string& source, const std::string& base_dir,
                        const ObjectDefaults& defaults = {});

// True for the file name extensions load_objects takes as meshes in a directory (.obj .stl .ply .off ...).
bool is_mesh_file_name(const std::string& path);

// Axis-aligned bounds of the object's parts in its frame (exact for the analytic shapes).
Eigen::AlignedBox3d object_bounds(const ObjectConfig& object);
// Sum of the parts' enclosed volumes, m^3 (overlapping parts count twice, as in the plant's mass split).
double object_volume(const ObjectConfig& object);
// Triangles of the object's mesh parts (0 for an object of analytic shapes only).
std::size_t object_mesh_triangles(const ObjectConfig& object);

// Moves a mesh so its bounding-box footprint centre is the origin and its lowest point z = 0, then scales it
// about the origin so its longest side is size_m (size_m <= 0: no scaling). A mesh without extent is left.
void normalize_mesh(SurfaceMesh& mesh, double size_m);

// Scales every part (sizes, mesh vertices, part positions) by `factor` about the object origin.
void scale_object(ObjectConfig& object, double factor);

// Fills the figures of `spec` (size, density, friction) from spec.config.
void update_object_figures(ObjectSpec& spec);

}  // namespace gk::sim
