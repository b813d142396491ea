// gripkit objects: the object set of grasp trials (docs/objects.md): list, check (each object settles on
// the table), render (a contact sheet PNG) and import (repair and decimate a mesh for contact).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/plant/mesh_file.hpp"
#include "sim/plant/plant.hpp"
#include "sim/trials/mesh_repair.hpp"
#include "sim/trials/object_spec.hpp"
#include "sim/trials/rest_pose.hpp"
#include "tools/gripkit/command.hpp"
#include "tools/gripkit/object_sheet.hpp"

namespace {

using gk::sim::ObjectSpec;

struct SetArgs {
  std::string objects;  // comma list; empty = the config directory's objects/
  gk::sim::ObjectDefaults defaults;
  std::string json;  // "" = none, "-" = stdout
};

void add_set_options(CLI::App* cmd, SetArgs& a) {
  cmd->add_option("--objects,-o", a.objects,
                  "comma list of object files (*.json, meshes) and directories (default: the config "
                  "directory's objects/)");
  cmd->add_option("--size", a.defaults.size_m, "longest side of a bare mesh, m")
      ->check(CLI::Range(0.005, 2.0));
  cmd->add_option("--density", a.defaults.density_kg_m3, "density where a file gives no mass, kg/m^3")
      ->check(CLI::Range(1.0, 20000.0));
  cmd->add_option("--friction", a.defaults.friction, "friction where a file gives none")
      ->check(CLI::Range(0.01, 10.0));
}

std::vector<ObjectSpec> load_set(const SetArgs& a) {
  try {
    return gk::sim::load_objects(a.objects, a.defaults);
  } catch (const gk::sim::ObjectError& e) {
    throw gk::tools::UsageError(e.what());
  }
}

void emit_json(const nlohmann::json& j, const std::string& path) {
  if (path.empty()) return;
  if (path == "-") {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::ofstream out(path);
  if (!out) throw gk::tools::UsageError(path + ": cannot open for writing");
  out << j.dump(2) << "\n";
  if (!out) throw gk::tools::Failure(path + ": write failed");
}

bool mesh_parts_closed(const ObjectSpec& s) {
  for (const gk::sim::ShapeConfig& p : s.config.parts)
    if (p.kind == gk::sim::ShapeKind::kMesh && !gk::sim::check_closed_mesh(p.mesh).empty()) return false;
  return true;
}

nlohmann::json figures(const ObjectSpec& s) {
  return {{"id", s.id},
          {"source", s.source},
          {"description", s.description},
          {"parts", s.config.parts.size()},
          {"size_m", s.size_m},
          {"mass_kg", s.config.mass_kg},
          {"volume_m3", gk::sim::object_volume(s.config)},
          {"density_kg_m3", s.density_kg_m3},
          {"friction", s.friction},
          {"triangles", gk::sim::object_mesh_triangles(s.config)},
          {"closed", mesh_parts_closed(s)}};
}

void run_list(const SetArgs& a) {
  const std::vector<ObjectSpec> set = load_set(a);
  const bool table = a.json != "-";
  if (table) {
    std::printf("%-16s %5s %8s %8s %10s %8s %6s %9s %6s\n", "id", "parts", "size_mm", "mass_g", "volume_cm3",
                "kg_m3", "mu", "triangles", "closed");
  }
  nlohmann::json j = nlohmann::json::array();
  for (const ObjectSpec& s : set) {
    const nlohmann::json f = figures(s);
    j.push_back(f);
    if (table) {
      std::printf("%-16s %5zu %8.1f %8.1f %10.1f %8.0f %6.2f %9zu %6s\n", s.id.c_str(), s.config.parts.size(),
                  1e3 * s.size_m, 1e3 * s.config.mass_kg, 1e6 * gk::sim::object_volume(s.config),
                  s.density_kg_m3, s.friction, gk::sim::object_mesh_triangles(s.config),
                  mesh_parts_closed(s) ? "yes" : "no");
    }
  }
  emit_json(j, a.json);
}

struct CheckArgs {
  SetArgs set;
  std::vector<double> at{0.5, -0.4};  // m, placement on the table
  double yaw = 0.0;
};

void run_check(const CheckArgs& a) {
  const std::vector<ObjectSpec> set = load_set(a.set);
  const bool table = a.set.json != "-";
  if (table)
    std::printf("%-16s %8s %9s %12s %8s %8s\n", "id", "settled", "time_s", "speed_mm_s", "tilt_deg", "rtf");
  nlohmann::json j = nlohmann::json::array();
  int failed = 0;
  for (const ObjectSpec& s : set) {
    gk::sim::SettleResult r;
    try {
      r = gk::sim::settle_on_table(s, a.at[0], a.at[1], a.yaw);
    } catch (const gk::sim::ObjectError& e) {
      throw gk::tools::UsageError(e.what());
    }
    const double tilt = std::acos(std::clamp(r.pose.linear()(2, 2), -1.0, 1.0)) * 180.0 / 3.141592653589793;
    failed += r.settled && r.fault.empty() ? 0 : 1;
    j.push_back({{"id", s.id},
                 {"settled", r.settled},
                 {"settle_time_s", r.settle_time_s},
                 {"speed_m_s", r.speed_m_s},
                 {"angular_rad_s", r.angular_rad_s},
                 {"tilt_deg", tilt},
                 {"real_time_factor", r.real_time_factor},
                 {"triangles", gk::sim::object_mesh_triangles(s.config)},
                 {"fault", r.fault}});
    if (table) {
      std::printf("%-16s %8s %9.3f %12.3f %8.1f %8.2f%s%s\n", s.id.c_str(), r.settled ? "yes" : "no",
                  r.settle_time_s, 1e3 * r.speed_m_s, tilt, r.real_time_factor,
                  r.fault.empty() ? "" : "  fault: ", r.fault.c_str());
    }
  }
  emit_json(j, a.set.json);
  if (failed > 0) throw gk::tools::Failure(std::to_string(failed) + " object(s) did not come to rest");
}

struct RenderArgs {
  SetArgs set;
  std::string png;
  int columns = 4;
  int tile_px = 260;
};

void run_render(const RenderArgs& a) {
  const std::vector<ObjectSpec> set = load_set(a.set);
  std::vector<gk::tools::SheetObject> sheet;
  for (const ObjectSpec& s : set) {
    gk::tools::SheetObject o;
    o.label = s.id;
    char caption[96];
    std::snprintf(caption, sizeof(caption), "%.0f mm, %.0f g", 1e3 * s.size_m, 1e3 * s.config.mass_kg);
    o.caption = caption;
    // The surface the plant builds (every part's closed mesh), on the table.
    const gk::sim::Plant plant(gk::sim::object_only_plant(s, gk::sim::table_placement(s, 0, 0, 0)));
    o.surface = plant.object_surface(0);
    const double lift = -gk::sim::object_bounds(s.config).min().z();
    for (Eigen::Vector3d& v : o.surface.vertices) v.z() += lift;
    sheet.push_back(std::move(o));
  }
  try {
    gk::tools::write_contact_sheet(sheet, {a.columns, a.tile_px}, a.png);
  } catch (const std::runtime_error& e) {
    throw gk::tools::UsageError(e.what());
  }
  std::printf("objects render: %zu objects -> %s\n", sheet.size(), a.png.c_str());
}

struct ImportArgs {
  std::string input, output, up = "z";
  std::size_t faces = gk::sim::kMeshTriangleBudget;
  double size_m = 0.0;
  double scale = 1.0;
  bool no_fill = false;
  std::string json;
};

void run_import(const ImportArgs& a) {
  const gk::sim::MeshLoadResult raw = gk::sim::read_mesh_file(a.input, a.scale);
  if (!raw.ok()) throw gk::tools::UsageError(raw.error);
  gk::sim::MeshRepairOptions opt;
  opt.max_faces = a.faces;
  opt.fill_holes = !a.no_fill;
  opt.up = a.up == "x" ? gk::sim::UpAxis::kX : a.up == "y" ? gk::sim::UpAxis::kY : gk::sim::UpAxis::kZ;
  opt.size_m = a.size_m;
  const gk::sim::MeshRepairResult r = gk::sim::repair_mesh(raw.mesh, opt);
  if (!r.ok()) throw gk::tools::UsageError(a.input + ": " + r.error);
  if (const std::string why = gk::sim::write_ply(r.mesh, a.output); !why.empty())
    throw gk::tools::UsageError(a.output + ": " + why);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : r.mesh.vertices) box.extend(v);
  const double volume = gk::sim::compute_mass_properties(r.mesh).volume;
  if (a.json != "-") {
    std::printf(
        "objects import: %s: %zu faces, %zu vertices (%zu duplicates merged), %zu holes filled -> %s: %zu "
        "faces, %.1f x %.1f x %.1f mm, %.1f cm^3\n",
        a.input.c_str(), r.faces_in, r.vertices_in, r.duplicate_vertices, r.holes_filled, a.output.c_str(),
        r.faces_out, 1e3 * box.sizes().x(), 1e3 * box.sizes().y(), 1e3 * box.sizes().z(), 1e6 * volume);
  }
  emit_json({{"input", a.input},
             {"output", a.output},
             {"faces_in", r.faces_in},
             {"vertices_in", r.vertices_in},
             {"duplicate_vertices", r.duplicate_vertices},
             {"holes_filled", r.holes_filled},
             {"faces_out", r.faces_out},
             {"size_m", box.sizes().maxCoeff()},
             {"volume_m3", volume}},
            a.json);
}

void add_objects(CLI::App& app) {
  auto* objects = app.add_subcommand(
      "objects", "The object set of grasp trials: list, check, render, import (docs/objects.md)");
  objects->require_subcommand(1);

  auto la = std::make_shared<SetArgs>();
  auto* list = objects->add_subcommand("list",
                                       "Each object with size, mass, volume, density, friction, "
                                       "mesh triangles and whether its meshes are closed");
  add_set_options(list, *la);
  list->add_option("--json", la->json, "write the list as JSON to FILE ('-': stdout, instead of the table)");
  list->callback([la] { run_list(*la); });

  auto ca = std::make_shared<CheckArgs>();
  auto* check = objects->add_subcommand(
      "check",
      "Settle each object alone on the table (2 s of virtual time at most); exit 1 if one keeps "
      "moving or faults the plant");
  add_set_options(check, ca->set);
  check->add_option("--at", ca->at, "placement X Y on the table, m (default 0.5 -0.4, clear of the arm)")
      ->expected(2)
      ->check(CLI::Range(-2.0, 2.0));
  check->add_option("--yaw", ca->yaw, "placement yaw, rad")->check(CLI::Range(-7.0, 7.0));
  check->add_option("--json", ca->set.json, "write the results as JSON to FILE ('-': stdout)");
  check->callback([ca] { run_check(*ca); });

  auto ra = std::make_shared<RenderArgs>();
  auto* render = objects->add_subcommand("render", "Draw the set on the table as one contact-sheet PNG");
  add_set_options(render, ra->set);
  render->add_option("--png", ra->png, "output PNG")->required();
  render->add_option("--columns", ra->columns, "tiles per row")->check(CLI::Range(1, 16));
  render->add_option("--tile", ra->tile_px, "tile width, px")->check(CLI::Range(80, 1024));
  render->callback([ra] { run_render(*ra); });

  auto ia = std::make_shared<ImportArgs>();
  auto* import = objects->add_subcommand(
      "import",
      "Make a mesh fit for contact: merge duplicate vertices, orient, fill holes, decimate to a "
      "face budget, put z up and the footprint centre at the origin; writes a binary PLY");
  import->add_option("input", ia->input, "mesh file (any format assimp reads)")->required();
  import->add_option("output", ia->output, "output .ply")->required();
  import->add_option("--faces", ia->faces, "decimate to at most this many faces (0: keep all)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1000000}));
  import->add_option("--size", ia->size_m, "scale so the longest side is this, m (0: keep --scale units)")
      ->check(CLI::Range(0.0, 2.0));
  import->add_option("--scale", ia->scale, "file units to metres before anything else")
      ->check(CLI::Range(1e-9, 1e6));
  import->add_option("--up", ia->up, "the file's up axis, turned onto +z")
      ->check(CLI::IsMember({"x", "y", "z"}));
  import->add_flag("--no-fill", ia->no_fill, "do not fill holes (an open mesh is then an error)");
  import->add_option("--json", ia->json, "write the figures as JSON to FILE ('-': stdout)");
  import->callback([ia] { run_import(*ia);
});
}  // namespace

}  // namespace
GK_REGISTER_COMMAND(objects, add_objects);
