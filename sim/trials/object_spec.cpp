#include "sim/trials/object_spec.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hal/base/units.hpp"
#include "hal/platform/data_dir.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/plant/mesh_file.hpp"
#include "sim/trials/primitive_objects.hpp"

namespace gk::sim {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr double kMaxObjectSizeM = 2.0;

// Messages are one line even when a file's keys or strings hold control characters.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

[[noreturn]] void fail(const std::string& source, const std::string& why) {
  throw ObjectError(one_line(source + ": " + why));
}

// j[key], a number in [lo, hi]; `where` prefixes the key in messages ("primitive.").
double number_in(const json& j, const std::string& source, const char* key, double lo, double hi,
                 const char* where = "") {
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    fail(source, std::string(where) + key + ": expected a number");
  const double x = v.get<double>();
  if (x < lo || x > hi) {
    std::ostringstream o;
    o << where << key << ": must be in [" << lo << ", " << hi << "]";
    fail(source, o.str());
  }
  return x;
}

std::string string_in(const json& j, const std::string& source, const char* key) {
  const json& v = j.at(key);
  if (!v.is_string()) fail(source, std::string(key) + ": expected a string");
  return v.get<std::string>();
}

void check_id(const std::string& id, const std::string& source) {
  const bool ok = !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
  });
  if (!ok) fail(source, "id '" + id + "': expected 1 to 64 letters, digits, '_', '-' or '.'");
}

// A mesh part of an object as the plant takes it: the surface in memory (no file read at build time).
void check_mesh_part(const ShapeConfig& part, const std::string& source, const std::string& what) {
  if (part.mesh.faces.size() > kMeshTriangleBudget) {
    fail(source, what + " has " + std::to_string(part.mesh.faces.size()) +
                     " triangles, more than the contact budget of " + std::to_string(kMeshTriangleBudget) +
                     " (decimate it: gripkit objects import)");
  }
}

// Mass from the object file's mass_kg or density_kg_m3 (`object` may be null: a bare mesh), else from the
// default density.
void apply_mass(ObjectSpec& spec, const json* object, const std::string& source, const ObjectDefaults& d) {
  const double volume = object_volume(spec.config);
  if (!(volume > 0)) fail(source, "the object encloses no volume");
  if (object != nullptr && object->contains("mass_kg")) {
    spec.config.mass_kg = number_in(*object, source, "mass_kg", 1e-4, 1000.0);
    spec.density_kg_m3 = spec.config.mass_kg / volume;
    return;
  }
  spec.density_kg_m3 = object != nullptr && object->contains("density_kg_m3")
                           ? number_in(*object, source, "density_kg_m3", 1.0, 20000.0)
                           : d.density_kg_m3;
  spec.config.mass_kg = spec.density_kg_m3 * volume;
  if (spec.config.mass_kg < 1e-4 || spec.config.mass_kg > 1000.0) {
    std::ostringstream o;
    o << "mass " << spec.config.mass_kg << " kg (density x volume) outside [0.0001, 1000] kg";
    fail(source, o.str());
  }
}

ObjectSpec load_bare_mesh(const std::string& path, const ObjectDefaults& d) {
  MeshLoadResult read = read_mesh_file(path);
  if (!read.ok()) fail(path, "not a mesh: " + read.error);
  SurfaceMesh& mesh = read.mesh;
  if (compute_mass_properties(mesh).volume < 0) flip_faces(mesh);
  if (const std::string problem = check_closed_mesh(mesh); !problem.empty())
    fail(path, "not a closed surface (" + problem + "; repair it: gripkit objects import)");
  ObjectSpec spec;
  spec.id = fs::path(path).stem().string();
  check_id(spec.id, path);
  spec.source = path;
  ShapeConfig part;
  part.kind = ShapeKind::kMesh;
  part.mesh = std::move(mesh);
  check_mesh_part(part, path, "the mesh");
  normalize_mesh(part.mesh, d.size_m);
  spec.config.parts = {std::move(part)};
  spec.config.name = spec.id;
  spec.config.material.mu_static = spec.config.material.mu_dynamic = d.friction;
  apply_mass(spec, nullptr, path, d);
  update_object_figures(spec);
  return spec;
}

PrimitiveKind primitive_kind_from(const std::string& name, const std::string& source) {
  for (const PrimitiveKind k : kPrimitiveKinds)
    if (name == to_string(k)) return k;
  fail(source, "primitive.kind: unknown kind '" + name + "' (box, cylinder, l, u, cup)");
}

ObjectConfig read_primitive(const json& p, const std::string& source, double size_m,
                            const ObjectDefaults& d) {
  if (!p.is_object()) fail(source, "primitive: expected an object");
  for (auto it = p.begin(); it != p.end(); ++it) {
    if (it.key() != "kind" && it.key() != "aspect" && it.key() != "concavity" && it.key() != "seed")
      fail(source, "primitive." + it.key() + ": unknown field");
  }
  if (!p.contains("kind")) fail(source, "primitive: needs kind (box, cylinder, l, u, cup)");
  if (!p.at("kind").is_string()) fail(source, "primitive.kind: expected a string");
  const PrimitiveKind kind = primitive_kind_from(p.at("kind").get<std::string>(), source);
  const double aspect = p.contains("aspect") ? number_in(p, source, "aspect", 0.1, 10.0, "primitive.") : 1.0;
  const double concavity =
      p.contains("concavity") ? number_in(p, source, "concavity", 0.0, 0.9, "primitive.") : 0.5;
  std::uint64_t seed = 1;
  if (p.contains("seed")) {
    if (!p.at("seed").is_number_unsigned()) fail(source, "primitive.seed: expected a non-negative integer");
    seed = p.at("seed").get<std::uint64_t>();
  }
  ObjectDefaults sized = d;
  sized.size_m = size_m;
  return make_primitive(kind, aspect, size_m, concavity, seed, sized).config;
}

}  // namespace

bool is_mesh_file_name(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb", ".3ds", ".fbx"})
    if (ext == e) return true;
  return false;
}

ObjectSpec parse_object(const std::string& json_text, const std::string& source, const std::string& base_dir,
                        const ObjectDefaults& d) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number beyond double
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    fail(source, "not valid JSON: " + what);
  }
  if (!j.is_object()) fail(source, "expected a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    static const char* const kKeys[] = {"id",      "description",   "parts",    "primitive", "size_m",
                                        "mass_kg", "density_kg_m3", "friction", "material"};
    if (std::find(std::begin(kKeys), std::end(kKeys), it.key()) == std::end(kKeys))
      fail(source, it.key() + ": unknown field");
  }
  ObjectSpec spec;
  spec.source = source;
  spec.id = j.contains("id") ? string_in(j, source, "id") : fs::path(source).stem().string();
  check_id(spec.id, source);
  if (j.contains("description")) spec.description = string_in(j, source, "description");
  if (j.contains("parts") == j.contains("primitive")) fail(source, "give exactly one of parts, primitive");
  if (j.contains("mass_kg") && j.contains("density_kg_m3"))
    fail(source, "give at most one of mass_kg, density_kg_m3");
  const bool sized = j.contains("size_m");
  const double size_m = sized ? number_in(j, source, "size_m", 0.005, kMaxObjectSizeM) : d.size_m;
  ObjectConfig& o = spec.config;
  try {
    if (j.contains("parts")) {
      const json& parts = j.at("parts");
      if (!parts.is_array() || parts.empty()) fail(source, "parts: expected a non-empty array of parts");
      if (parts.size() > 64) fail(source, "parts: more than 64 parts");
      for (std::size_t i = 0; i < parts.size(); ++i) {
        const std::string where = "parts[" + std::to_string(i) + "]";
        ObjectShape part = parse_object_part(parts.at(i), source, where, base_dir);
        if (part.shape.kind == ShapeKind::kMesh) {
          part.shape.mesh = std::move(part.mesh);
          part.shape.mesh_file.clear();
          part.shape.mesh_scale = 1.0;
          check_mesh_part(part.shape, source, where + ".mesh");
        }
        o.parts.push_back(std::move(part.shape));
      }
      if (sized) {
        const double longest = object_bounds(o).sizes().maxCoeff();
        if (!(longest > 0)) fail(source, "parts: no extent");
        scale_object(o, size_m / longest);
      }
    } else {
      o = read_primitive(j.at("primitive"), source, size_m, d);
    }
    o.material.mu_static = o.material.mu_dynamic = d.friction;
    parse_object_material(j, source, "", o.material);
  } catch (const ScenarioError& e) {
    throw ObjectError(one_line(e.what()));
  }
  const double extent = object_bounds(o).sizes().maxCoeff();
  if (!(extent <= kMaxObjectSizeM)) fail(source, "the object is larger than 2 m");
  o.name = spec.id;
  o.pose = Eigen::Isometry3d::Identity();
  apply_mass(spec, &j, source, d);
  update_object_figures(spec);
  return spec;
}

ObjectSpec load_object(const std::string& path, const ObjectDefaults& d) {
  if (const std::string why = hal::unreadable_reason(path); !why.empty()) fail(path, "cannot open: " + why);
  if (fs::path(path).extension() != ".json") return load_bare_mesh(path, d);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const fs::path p(path);
  return parse_object(text.str(), path, p.has_parent_path() ? p.parent_path().string() : std::string("."), d);
}

std::vector<ObjectSpec> load_objects(const std::string& list, const ObjectDefaults& d) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(list.empty() ? hal::object_dir() : list);
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    items.push_back(b == std::string::npos ? std::string() : item.substr(b, e - b + 1));
  }
  if (items.empty()) items.emplace_back();
  for (const std::string& it : items)
    if (it.empty()) throw ObjectError("'" + list + "': empty item in the object list");
  std::vector<ObjectSpec> out;
  for (const std::string& it : items) {
    std::error_code ec;
    if (!fs::is_directory(it, ec)) {
      out.push_back(load_object(it, d));
      continue;
    }
    std::vector<std::string> files;
    for (const fs::directory_entry& entry : fs::directory_iterator(it, ec)) {
      const std::string f = entry.path().string();
      if (entry.is_regular_file() && (entry.path().extension() == ".json" || is_mesh_file_name(f)))
        files.push_back(f);
    }
    if (ec) fail(it, "cannot list: " + ec.message());
    if (files.empty()) fail(it, "no object files (*.json or meshes)");
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) out.push_back(load_object(f, d));
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (out[k].id == out[i].id)
        fail(out[i].source, "duplicate object id '" + out[i].id + "' (also in " + out[k].source + ")");
    }
  }
  return out;
}

Eigen::AlignedBox3d object_bounds(const ObjectConfig& object) {
  Eigen::AlignedBox3d box;
  for (const ShapeConfig& part : object.parts) {
    const Eigen::Matrix3d& R = part.pose.linear();
    const Eigen::Vector3d c = part.pose.translation();
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
    switch (part.kind) {
      case ShapeKind::kBox:
        half = R.cwiseAbs() * (0.5 * part.size);
        break;
      case ShapeKind::kSphere:
        half = Eigen::Vector3d::Constant(part.size.x());
        break;
      case ShapeKind::kEllipsoid:
        for (int i = 0; i < 3; ++i) half[i] = (R.row(i).transpose().cwiseProduct(part.size)).norm();
        break;
      case ShapeKind::kCylinder:
        for (int i = 0; i < 3; ++i) {
          const double axis = R(i, 2);
          half[i] = 0.5 * part.size.z() * std::fabs(axis) +
                    part.size.x() * std::sqrt(std::max(0.0, 1 - axis * axis));
        }
        break;
      case ShapeKind::kMesh:
        for (const Eigen::Vector3d& v : part.mesh.vertices) box.extend(part.pose * v);
        continue;
    }
    box.extend(c - half);
    box.extend(c + half);
  }
  return box;
}

double object_volume(const ObjectConfig& object) {
  double v = 0;
  for (const ShapeConfig& part : object.parts) {
    const Eigen::Vector3d& s = part.size;
    switch (part.kind) {
      case ShapeKind::kBox:
        v += s.prod();
        break;
      case ShapeKind::kSphere:
        v += 4.0 / 3.0 * units::kPi * std::pow(s.x(), 3);
        break;
      case ShapeKind::kEllipsoid:
        v += 4.0 / 3.0 * units::kPi * s.prod();
        break;
      case ShapeKind::kCylinder:
        v += units::kPi * s.x() * s.x() * s.z();
        break;
      case ShapeKind::kMesh:
        v += std::fabs(compute_mass_properties(part.mesh).volume);
        break;
    }
  }
  return v;
}

std::size_t object_mesh_triangles(const ObjectConfig& object) {
  std::size_t n = 0;
  for (const ShapeConfig& part : object.parts)
    n += part.kind == ShapeKind::kMesh ? part.mesh.faces.size() : 0;
  return n;
}

void normalize_mesh(SurfaceMesh& mesh, double size_m) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  const double longest = box.sizes().maxCoeff();
  if (mesh.vertices.empty() || !(longest > 0)) return;
  const Eigen::Vector3d shift(-box.center().x(), -box.center().y(), -box.min().z());
  const double factor = size_m > 0 ? size_m / longest : 1.0;
  for (Eigen::Vector3d& v : mesh.vertices) v = factor * (v + shift);
}

void scale_object(ObjectConfig& object, double factor) {
  for (ShapeConfig& part : object.parts) {
    part.pose.translation() *= factor;
    part.size *= factor;
    for (Eigen::Vector3d& v : part.mesh.vertices) v *= factor;
  }
}

void update_object_figures(ObjectSpec& spec) {
  spec.size_m = object_bounds(spec.config).sizes().maxCoeff();
  const double volume = object_volume(spec.config);
  spec.density_kg_m3 = volume > 0 ? spec.config.mass_kg / volume : 0;
  spec.friction = spec.config.material.mu_static;
}

}  // namespace gk::sim
