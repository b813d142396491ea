// bench_object_cost: what one object costs in the plant. The plant (default arm, no tool) runs 2 s of
// virtual time alone and with one object resting on the table: analytic objects, and a mesh decimated to a
// range of face budgets. Prints wall time per virtual second and the object's share of it, the figures
// behind kMeshTriangleBudget (docs/objects.md).
// Usage: bench_object_cost [MESH [UP]]: MESH (default data/meshes/stanford-bunny.ply, 2998 faces) is
// decimated to each budget below its face count; UP (x, y or z, default z) is its up axis.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/plant/mesh_file.hpp"
#include "sim/plant/objects.hpp"
#include "sim/plant/plant.hpp"
#include "sim/trials/mesh_repair.hpp"
#include "sim/trials/rest_pose.hpp"

namespace {

constexpr double kVirtualS = 2.0;

// Wall seconds per virtual second of the plant.
double wall_per_virtual(const gk::sim::PlantConfig& c) {
  gk::sim::Plant plant(c);
  const int steps = static_cast<int>(kVirtualS / 1e-3);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    if (plant.step(1e-3) != gk::Status::kOk) {
      std::printf("  plant fault: %s\n", plant.fault_reason().c_str());
      break;
    }
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / plant.time();
}

gk::sim::ObjectSpec spec_of(gk::sim::ObjectConfig config) {
  gk::sim::ObjectSpec s;
  s.id = config.name;
  s.config = std::move(config);
  gk::sim::update_object_figures(s);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mesh_path =
      argc > 1 ? argv[1] : std::string(GK_SOURCE_DIR) + "/data/meshes/stanford-bunny.ply";
  const std::string up = argc > 2 ? argv[2] : "z";
  gk::sim::PlantConfig empty;
  empty.tool = gk::sim::ToolKind::kNone;
  const double base = wall_per_virtual(empty);
  std::printf("plant alone (arm, no tool): %.3f s wall per virtual s (real-time factor %.2f)\n", base,
              1 / base);
  std::printf("%-28s %9s %11s %13s %10s\n", "object", "faces", "support_pts", "wall_s_per_s", "object_x");
  const auto row = [&](const gk::sim::ObjectSpec& s, std::size_t faces) {
    const gk::sim::PlantConfig c = gk::sim::object_only_plant(s, gk::sim::table_placement(s, 0.5, -0.4, 0.0));
    const double w = wall_per_virtual(c);
    std::size_t support = 0;
    for (const auto& p : s.config.parts)
      if (p.kind == gk::sim::ShapeKind::kMesh) support += gk::sim::refine_mesh(p.mesh, 0.02).faces.size();
    std::printf("%-28s %9zu %11zu %13.3f %10.2f\n", s.id.c_str(), faces, support, w, (w - base) / base);
  };
  for (const auto kind : {gk::sim::BuiltinObject::kZwiebackBox, gk::sim::BuiltinObject::kSaltCylinder,
                          gk::sim::BuiltinObject::kSprayer, gk::sim::BuiltinObject::kMug}) {
    row(spec_of(gk::sim::make_builtin_object(kind)), 0);
  }
  const gk::sim::MeshLoadResult raw = gk::sim::read_mesh_file(mesh_path);
  if (!raw.ok()) {
    std::fprintf(stderr, "%s\n", raw.error.c_str());
    return 2;
  }
  std::printf("mesh %s (%zu faces)\n", mesh_path.c_str(), raw.mesh.faces.size());
  for (const std::size_t faces : {250, 500, 1000, 2000, 4000, 8000, 16000, 32000}) {
    if (faces > raw.mesh.faces.size()) break;
    gk::sim::MeshRepairOptions opt;
    opt.max_faces = faces;
    opt.up = up == "x" ? gk::sim::UpAxis::kX : up == "y" ? gk::sim::UpAxis::kY : gk::sim::UpAxis::kZ;
    opt.size_m = 0.12;
    const gk::sim::MeshRepairResult r = gk::sim::repair_mesh(raw.mesh, opt);
    if (!r.ok()) {
      std::fprintf(stderr, "repair: %s\n", r.error.c_str());
      return 1;
    }
    gk::sim::ObjectConfig o;
    o.name = "mesh-" + std::to_string(r.faces_out);
    gk::sim::ShapeConfig part;
    part.kind = gk::sim::ShapeKind::kMesh;
    part.mesh = r.mesh;
    o.parts = {part};
    o.mass_kg = 0.1;
    row(spec_of(o), r.faces_out);
  }
  return 0;
}
