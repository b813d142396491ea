// gripkit demo: the main demo (docs/demo.md). For each object (zwieback box, salt cylinder, sprayer
// bottle) the whole path in lockstep HIL: one noisy sensor view -> box decomposition -> grasp plan (pick,
// PG70 69 mm, UR5 reachability) -> GraspCommand over the host link -> real firmware + emulated devices +
// Simbody plant -> lift height and the verify / re-verify outcome.
//
//   gripkit demo [--objects zwieback,salt,sprayer] [--out DIR] [--seed N] [--json OUT] [--config F]
//                [--force N] [--no-footprint] [--progress S] [-q]
// Exit: 0 when every object was picked (firmware `stable` and held in the plant), 1 otherwise (the failures
// are named), 2 for bad input.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "firmware/runtime/config/config_loader.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/command.hpp"
#include "tools/gripkit/demo_session.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;
using json = nlohmann::json;

struct DemoArgs {
  std::string objects = "zwieback,salt,sprayer";
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::string json_out;
  std::string config;
  double progress_s = 2.0;
  bool quiet = false;
  bool no_footprint = false;
  double force_n = 40.0;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

void run_demo(const DemoArgs& a) {
  std::vector<const gk::demo::DemoObject*> objects;
  for (const std::string& name : split_list(a.objects)) {
    const gk::demo::DemoObject* o = gk::demo::find_demo_object(name);
    if (!o) throw UsageError("demo: --objects: unknown object '" + name + "' (zwieback, salt, sprayer)");
    objects.push_back(o);
  }
  if (objects.empty()) throw UsageError("demo: --objects: no object given (zwieback, salt, sprayer)");
  if (!(a.progress_s >= 0.0 && a.progress_s <= 1e6))
    throw UsageError("demo: --progress must be in [0, 1e6] s");

  // Output paths are checked before any run: the directory must be creatable and writable.
  auto check_dir = [](const std::string& option, const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0) {
      throw UsageError("demo: " + option + " " + dir.string() + ": not a writable directory" +
                       (ec ? " (" + ec.message() + ")" : std::string()));
    }
  };
  if (!a.out_dir.empty()) check_dir("--out", a.out_dir);
  if (!a.json_out.empty()) {
    const std::filesystem::path parent = std::filesystem::path(a.json_out).parent_path();
    if (!parent.empty()) check_dir("--json", parent);
  }

  gk::demo::DemoOptions opt;
  std::string config;
  opt.params = gk::tools::load_cell_params(a.config, "demo", &config);
  opt.seed = a.seed;
  opt.footprint_completion = !a.no_footprint;
  if (!(a.force_n > 0.0 && a.force_n <= 200.0)) throw UsageError("demo: --force must be in (0, 200] N");
  opt.force_n = a.force_n;
  opt.out_dir = a.out_dir;
  opt.progress_s = a.quiet ? 0.0 : a.progress_s;

  std::printf(
      "gripkit demo: %zu object(s); lockstep HIL: real firmware (%s) + emulated CAN devices + Simbody "
      "plant;\n"
      "gripkit demo: the host plans from one noisy depth view and sends the grasp over the host link "
      "(ISO-TP)\n",
      objects.size(), config.c_str());
  std::fflush(stdout);

  json report;
  report["objects"] = json::array();
  std::vector<gk::demo::DemoResult> results;
  const auto t0 = std::chrono::steady_clock::now();
  for (const gk::demo::DemoObject* o : objects) {
    if (!a.quiet) {
      opt.progress = [key = o->key](const std::string& line) {
        std::printf("  %s: %s\n", key.c_str(), line.c_str());
        std::fflush(stdout);
      };
    }
    gk::demo::DemoResult r;
    try {
      r = gk::demo::run_demo_object(*o, opt);
    } catch (const gk::sim::ScenarioError& e) {
      throw Failure(std::string("demo: ") + o->key + ": " + e.what());
    } catch (const gk::sim::SimError& e) {
      throw Failure(std::string("demo: ") + o->key + ": " + e.what());
    }
    std::printf("%s\n", gk::demo::summary_line(r).c_str());
    if (!r.png.empty()) std::printf("  %s: picture %s\n", r.object.c_str(), r.png.c_str());
    std::fflush(stdout);
    report["objects"].push_back(r.report);
    results.push_back(std::move(r));
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<std::string> failures;
  for (const auto& r : results) {
    if (!r.picked) failures.push_back(r.object + " (" + (r.failure.empty() ? r.outcome : r.failure) + ")");
  }
  report["all_picked"] = failures.empty();
  report["wall_s"] = total_s;
  report["firmware_config"] = config;
  std::string json_path = a.json_out;
  if (json_path.empty() && !a.out_dir.empty()) json_path = a.out_dir + "/demo.json";
  if (!json_path.empty()) {
    const std::filesystem::path parent = std::filesystem::path(json_path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    std::ofstream out(json_path);
    if (!out) throw Failure("demo: cannot write '" + json_path + "'");
    out << report.dump(2) << "\n";
    if (!out) throw Failure("demo: cannot write '" + json_path + "'");
    std::printf("gripkit demo: report %s\n", json_path.c_str());
  }
  if (failures.empty()) {
    std::printf("gripkit demo: all %zu object(s) lifted and stable (%.1f s)\n", results.size(), total_s);
  } else {
    std::string line = "gripkit demo: FAILED: ";
    for (std::size_t i = 0; i < failures.size(); ++i) line += (i ? "; " : "") + failures[i];
    std::fprintf(stderr, "%s\n", line.c_str());
    gk::tools::exit_code() = 1;
  }
  std::fflush(stdout);
}

void add_demo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "the main demo: sensor view -> boxes -> grasp plan -> GraspCommand over the host link -> firmware + "
      "plant in lockstep HIL, for the zwieback box, the salt cylinder and the sprayer");
  cmd->add_option("--objects", a->objects,
                  "comma-separated objects: zwieback, salt, sprayer (default: all three)")
      ->type_name("LIST");
  cmd->add_option("--out", a->out_dir,
                  "write DIR/<object>.png (cloud, boxes, chosen grasp), DIR/<object>-boxes.json, "
                  "DIR/<object>-cloud.xyz and DIR/demo.json")
      ->type_name("DIR");
  cmd->add_option("--seed", a->seed, "seed of the simulator and the sensor noise (default: each scenario's)");
  cmd->add_option("--json", a->json_out,
                  "write the report as JSON to OUT (default: DIR/demo.json with --out)")
      ->type_name("OUT");
  cmd->add_option("--config", a->config,
                  "firmware parameters (JSON; default: $GRIPKIT_FIRMWARE_CONFIG or "
                  "config/firmware/sim-cell.json)");
  cmd->add_option("--force", a->force_n, "grip force limit sent in the GraspCommand (N, default 40)");
  cmd->add_option("--progress", a->progress_s, "progress line every S virtual seconds (0: none)");
  cmd->add_flag("--no-footprint", a->no_footprint,
                "decompose the raw view (no footprint completion of the object's "
                "points on the table; docs/demo.md)");
  cmd->add_flag("-q,--quiet", a->quiet, "only the one-line outcome per object");
  cmd->footer(
      "Exit status: 0 every object lifted and stable (firmware verdict and plant ground truth), 1 a failure "
      "(named), 2 bad input.");
  cmd->callback([a] { run_demo(*a); });
}

}  // namespace

GK_REGISTER_COMMAND(demo, add_demo);
