// bench_explore_experiments: the tactile exploration experiments (docs/tactile-exploration.md), as a program
// that reports figures (not a test).
//
//   bench_explore_experiments [--mode firmware|kinematic|both] [--steps 2000] [--step-s S] [--jobs N]
//                             [--json OUT] [--figures DIR] [--all-figures] [--markdown OUT]
//                             [--only sphere|receiver|duck] [--config FW.json] [--prior kinematic] [-q]
//
// The report's table (docs/tactile-exploration.md "Experiments"), from the tree's root:
//   build/h-plant/tools/bench/bench_explore_experiments --jobs 2 --json docs/figures/explore-experiments.json
//   --figures docs/figures
//
// Runs (14), each with a budget of `steps` control steps of exploration (firmware: one step = the scenario's
// explore.step_s of virtual time, 0.04 s, so 2000 steps = 80 s; --step-s overrides):
//   sphere    explore-sphere with the sphere at 5 distances from the arm base (0.35 .. 0.65 m along the
//             scenario's direction), the exploration box moved with it;
//   receiver  explore-receiver with the handset at 8 orientations about the vertical (0, 45, .. 315 deg);
//   duck      explore-duck as it is.
// Mode firmware: lockstep HIL with the real firmware's hand explorer, the host side of tools/explore, the
// object released after exploration and the best affordance executed; success = lifted and held for the
// scenario's hold_s (plant ground truth). Mode kinematic: host/tactile's kinematic explorer on the same
// object surface and start positions (no physics: affordances are not executed). Per run: contacts, faces,
// pairs, valid and executable affordances, best score, outcome, success, lift (ground truth), the
// firmware's last phase / outcome / reason, reconfigurations, wall time.
// --jobs N runs N experiments at a time in forked worker processes (each run is independent and
// deterministic; the rows come out in run order whatever N). A line per finished run goes to stdout, then
// the markdown table (also to --markdown OUT).
// --prior kinematic (firmware mode): the host's contact set starts with a kinematic exploration of the same
// object, so that the execute path (approach, close, lift, hold) is exercised where the firmware explorer
// alone finds no valid pair.
// --figures DIR writes a handful of PNGs (cloud by face, exploration box, last attractors, chosen affordance
// with finger targets): sphere d500 and d575, receiver yaw000 and yaw180, duck; --all-figures one per run.
// Names: explore-<experiment>-<run>-<fw|fwprior|kin>.png.
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/runtime/config/config_loader.hpp"
#include "hal/platform/data_dir.hpp"
#include "sim/lockstep/scenario.hpp"
#include "tools/explore/explore_plot.hpp"
#include "tools/explore/explore_report.hpp"
#include "tools/explore/explore_session.hpp"

namespace {

using json = nlohmann::json;
using gk::explore::ExploreMode;

struct Run {
  std::string experiment, label;
  gk::sim::Scenario scenario;
  double value = 0.0;  // distance (m) or yaw (deg)
};

std::vector<Run> runs(const std::string& only) {
  std::vector<Run> out;
  if (only.empty() || only == "sphere") {
    const gk::sim::Scenario base = gk::sim::load_scenario("explore-sphere");
    const Eigen::Vector3d p0 = base.plant.objects[0].pose.translation();
    const Eigen::Vector2d dir = Eigen::Vector2d(p0.x(), p0.y()).normalized();
    for (double d : {0.35, 0.425, 0.50, 0.575, 0.65}) {
      Run r{"sphere", "", base, d};
      char b[32];
      std::snprintf(b, sizeof b, "d%03.0f", d * 1000.0);
      r.label = b;
      Eigen::Isometry3d pose = base.plant.objects[0].pose;
      pose.translation() = Eigen::Vector3d(d * dir.x(), d * dir.y(), p0.z());
      gk::explore::place_explored_object(r.scenario, pose);
      out.push_back(std::move(r));
    }
  }
  if (only.empty() || only == "receiver") {
    const gk::sim::Scenario base = gk::sim::load_scenario("explore-receiver");
    for (int k = 0; k < 8; ++k) {
      const double yaw = 45.0 * k;
      Run r{"receiver", "", base, yaw};
      char b[32];
      std::snprintf(b, sizeof b, "yaw%03.0f", yaw);
      r.label = b;
      Eigen::Isometry3d pose = base.plant.objects[0].pose;
      pose.linear() =
          Eigen::AngleAxisd(yaw * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
      gk::explore::place_explored_object(r.scenario, pose);
      out.push_back(std::move(r));
    }
  }
  if (only.empty() || only == "duck")
    out.push_back({"duck", "as-is", gk::sim::load_scenario("explore-duck"), 0.0});
  return out;
}

bool figure_wanted(const Run& run, bool all) {
  if (all) return true;
  const std::string id = run.experiment + "-" + run.label;
  return id == "sphere-d500" || id == "sphere-d575" || id == "receiver-yaw000" || id == "receiver-yaw180" ||
         run.experiment == "duck";
}

struct Settings {
  gk::fw::Params params;
  std::uint32_t steps = 2000;
  std::optional<double> step_s;
  std::string figures, prior;
  bool all_figures = false, quiet = false;
};

// One experiment in one mode: its JSON row (and PNG). Throws on a scenario that cannot run.
json run_one(const Run& run, ExploreMode m, const Settings& st) {
  gk::explore::ExploreRunOptions o;
  o.mode = m;
  o.params = st.params;
  o.steps = st.steps;
  if (m == ExploreMode::kFirmware) o.step_s = st.step_s;
  o.kinematic_prior = m == ExploreMode::kFirmware && st.prior == "kinematic";
  const gk::explore::ExploreRunResult r = gk::explore::run_exploration(run.scenario, o);
  const json rep = gk::explore::explore_json(r, gk::explore::ReportOptions{false, 1000});
  std::size_t valid = 0, executable = 0;
  double best = 0.0;
  for (const auto& a : rep["affordances"]) {
    valid += a["valid"].get<bool>();
    executable += a["executable"].get<bool>();
    best = std::max(best, a["score"].get<double>());
  }
  const std::string tag = m == ExploreMode::kFirmware ? (o.kinematic_prior ? "fwprior" : "fw") : "kin";
  json row = {{"experiment", run.experiment},
              {"run", run.label},
              {"value", run.value},
              {"mode", gk::explore::to_string(m)},
              {"tag", tag},
              {"prior_contacts", rep["contacts"]["prior"]},
              {"steps", st.steps},
              {"steps_run", r.steps_run},
              {"step_s", r.step_s},
              {"contacts", rep["contacts"]["count"]},
              {"contacts_streamed", rep["contacts"]["streamed"]},
              {"contact_surface_error_mean_m", rep["contacts"]["ground_truth"]["mean_abs_m"]},
              {"faces", rep["faces"].size()},
              {"pairs", rep["affordances"].size()},
              {"valid", valid},
              {"executable", executable},
              {"best_score", best},
              {"analysis_pass", rep["analysis"]["pass"]},
              {"attractor_updates", rep["attractor_updates"].size()},
              {"outcome", rep["outcome"]},
              {"result", r.outcome.result},
              {"success", r.outcome.success},
              {"lift_m", r.outcome.lift_m},
              {"held_s", r.outcome.held_s},
              {"firmware_phase", r.outcome.firmware_phase},
              {"firmware_outcome", r.outcome.firmware_outcome},
              {"firmware_reason", r.outcome.firmware_reason},
              {"detail", r.outcome.detail},
              {"reconfigurations", rep["reconfigurations"]},
              {"object_pose_base", rep["object_pose_base"]},
              {"faults", rep["faults"]},
              {"timing", rep["timing"]}};
  if (!st.figures.empty() && figure_wanted(run, st.all_figures)) {
    const std::string png = st.figures + "/explore-" + run.experiment + "-" + run.label + "-" + tag + ".png";
    char cap[256];
    std::snprintf(cap, sizeof cap,
                  "%s %s (%s, %u steps): %zu contacts, %zu faces, %zu valid pairs, outcome %s",
                  run.experiment.c_str(), run.label.c_str(), gk::explore::to_string(m), st.steps,
                  r.flow->contacts().size(), rep["faces"].size(), valid, r.outcome.result.c_str());
    std::string error;
    if (!gk::explore::write_explore_png(r, png, cap, &error)) throw std::runtime_error(error);
    row["figure"] = png;
  }
  return row;
}

std::string fw_status(const json& row) {
  const std::string phase = row["firmware_phase"], outcome = row["firmware_outcome"],
                    reason = row["firmware_reason"];
  if (phase.empty() && outcome.empty()) return "-";
  return phase + " / " + outcome + " / " + reason;
}

void print_progress(std::size_t k, std::size_t n, const json& row) {
  std::printf(
      "[%zu/%zu] %-8s %-7s %-7s %4d contacts, %3d faces, %3d valid, outcome %-14s fw %-34s lift %5.1f mm, "
      "success %-3s reconf %d/%d, %.1f s wall\n",
      k, n, row["experiment"].get<std::string>().c_str(), row["run"].get<std::string>().c_str(),
      row["tag"].get<std::string>().c_str(), row["contacts"].get<int>(), row["faces"].get<int>(),
      row["valid"].get<int>(), row["result"].get<std::string>().c_str(), fw_status(row).c_str(),
      1000.0 * row["lift_m"].get<double>(), row["success"].get<bool>() ? "yes" : "no",
      row["reconfigurations"]["small"].get<int>(), row["reconfigurations"]["large"].get<int>(),
      row["timing"]["wall_s"].get<double>());
  std::fflush(stdout);
}

std::string run_name(const json& row) {
  char b[32];
  if (row["experiment"] == "sphere")
    std::snprintf(b, sizeof b, "%.3f m", row["value"].get<double>());
  else if (row["experiment"] == "receiver")
    std::snprintf(b, sizeof b, "%.0f°", row["value"].get<double>());
  else
    std::snprintf(b, sizeof b, "-");
  return b;
}

// The report's table: one row per run and mode.
std::string markdown(const json& rows) {
  std::string out =
      "| experiment | run | mode | contacts | faces / pairs / valid | best score | reconf. small / large | "
      "outcome | "
      "firmware phase / outcome / reason | lift (mm) | success "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  int success = 0, n = 0;
  for (const json& r : rows) {
    char b[512];
    std::snprintf(b, sizeof b,
                  "| %s | %s | %s | %d | %d / %d / %d | %.2f | %d / %d | %s | %s | %.1f | %s |\n",
                  r["experiment"].get<std::string>().c_str(), run_name(r).c_str(),
                  r["tag"].get<std::string>().c_str(), r["contacts"].get<int>(), r["faces"].get<int>(),
                  r["pairs"].get<int>(), r["valid"].get<int>(), r["best_score"].get<double>(),
                  r["reconfigurations"]["small"].get<int>(), r["reconfigurations"]["large"].get<int>(),
                  r["result"].get<std::string>().c_str(), fw_status(r).c_str(),
                  1000.0 * r["lift_m"].get<double>(), r["success"].get<bool>() ? "**yes**" : "no");
    out += b;
    success += r["success"].get<bool>();
    ++n;
  }
  out += "\nGrasp success: **" + std::to_string(success) + " of " + std::to_string(n) + "**.\n";
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench_explore_experiments: tactile exploration experiments (sphere at 5 distances, receiver at 8 "
      "orientations, duck), contacts / faces / affordances / outcome / lift / grasp success per run"};
  std::string mode = "firmware", json_out, markdown_out, only, config;
  Settings st;
  double step_s = 0.0;
  unsigned jobs = 1;
  app.add_option("--mode", mode, "firmware (in the loop), kinematic, or both")
      ->check(CLI::IsMember({"firmware", "kinematic", "both"}));
  app.add_option("--steps", st.steps, "exploration budget in control steps (default 2000)")
      ->check(CLI::Range(1u, 1'000'000u));
  app.add_option("--step-s", step_s,
                 "firmware mode: virtual seconds per control step (default: the scenario's, 0.04)")
      ->check(CLI::Range(0.001, 1.0));
  app.add_option("--jobs", jobs, "experiments run at a time, in forked processes (default 1)")
      ->check(CLI::Range(1u, 16u));
  app.add_option("--json", json_out, "write every run's summary as JSON to OUT")->type_name("OUT");
  app.add_option("--markdown", markdown_out, "also write the markdown table to OUT")->type_name("OUT");
  app.add_option("--figures", st.figures, "write a handful of PNGs into DIR (see --all-figures)")
      ->type_name("DIR");
  app.add_flag("--all-figures", st.all_figures, "with --figures: one PNG per run");
  app.add_option("--only", only, "one experiment")->check(CLI::IsMember({"sphere", "receiver", "duck"}));
  app.add_option("--config", config,
                 "firmware parameters (default: firmware/sim-cell.json of the config directory)");
  app.add_option("--prior", st.prior,
                 "firmware mode: 'kinematic' starts the host's contact set with a kinematic run")
      ->check(CLI::IsMember({"kinematic"}));
  app.add_flag("-q,--quiet", st.quiet, "no per-run lines");
  CLI11_PARSE(app, argc, argv);
  if (step_s > 0) st.step_s = step_s;

  if (config.empty()) config = gk::hal::config_path("firmware/sim-cell.json");
  if (const gk::fw::LoadResult lr = gk::fw::load_params_file(config.c_str(), st.params); !lr.ok) {
    std::fprintf(stderr, "bench_explore_experiments: --config %s: %s\n", config.c_str(), lr.message.data());
    return 2;
  }
  if (!st.figures.empty()) std::filesystem::create_directories(st.figures);
  std::vector<ExploreMode> modes;
  if (mode != "kinematic") modes.push_back(ExploreMode::kFirmware);
  if (mode != "firmware") modes.push_back(ExploreMode::kKinematic);

  std::vector<Run> rs;
  try {
    rs = runs(only);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_explore_experiments: %s\n", e.what());
    return 2;
  }
  struct Job {
    const Run* run;
    ExploreMode mode;
  };
  std::vector<Job> work;
  for (const Run& run : rs)
    for (ExploreMode m : modes) work.push_back({&run, m});
  const std::size_t n = work.size();
  std::vector<json> rows(n);
  const auto wall0 = std::chrono::steady_clock::now();
  if (!st.quiet)
    std::printf("bench_explore_experiments: %zu runs, %u steps each, %u at a time\n", n, st.steps, jobs),
        std::fflush(stdout);

  if (jobs <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      try {
        rows[i] = run_one(*work[i].run, work[i].mode, st);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_explore_experiments: %s %s: %s\n", work[i].run->experiment.c_str(),
                     work[i].run->label.c_str(), e.what());
        return 1;
      }
      if (!st.quiet) print_progress(i + 1, n, rows[i]);
    }
  } else {
    // Workers take runs i = w, w + jobs, ... and each writes its rows to a file the parent reads back.
    const std::string dir =
        std::filesystem::temp_directory_path() / ("bench_explore_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::vector<pid_t> pids;
    for (unsigned w = 0; w < jobs && w < n; ++w) {
      const pid_t pid = ::fork();
      if (pid < 0) {
        std::perror("bench_explore_experiments: fork");
        return 1;
      }
      if (pid == 0) {
        for (std::size_t i = w; i < n; i += jobs) {
          json row;
          try {
            row = run_one(*work[i].run, work[i].mode, st);
          } catch (const std::exception& e) {
            std::fprintf(stderr, "bench_explore_experiments: %s %s: %s\n", work[i].run->experiment.c_str(),
                         work[i].run->label.c_str(), e.what());
            std::_Exit(1);
          }
          std::ofstream(dir + "/" + std::to_string(i) + ".json") << row.dump();
          if (!st.quiet) print_progress(i + 1, n, row);
        }
        std::fflush(stdout);
        std::_Exit(0);
      }
      pids.push_back(pid);
    }
    bool ok = true;
    for (pid_t pid : pids) {
      int status = 0;
      ::waitpid(pid, &status, 0);
      ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    }
    for (std::size_t i = 0; ok && i < n; ++i) {
      std::ifstream in(dir + "/" + std::to_string(i) + ".json");
      if (!in)
        ok = false;
      else
        rows[i] = json::parse(in);
    }
    std::filesystem::remove_all(dir);
    if (!ok) {
      std::fprintf(stderr, "bench_explore_experiments: a worker failed\n");
      return 1;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const json all(rows);
  const std::string table = markdown(all);
  std::printf("\n%s\nwall %.1f s for %zu runs (%u at a time)\n", table.c_str(), wall, n, jobs);
  if (!markdown_out.empty()) {
    std::ofstream md(markdown_out);
    md << table;
    if (!md) {
      std::fprintf(stderr, "bench_explore_experiments: cannot write '%s'\n", markdown_out.c_str());
      return 1;
    }
  }
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    out << json{{"bench", "explore_experiments"},
                {"steps", st.steps},
                {"step_s", st.step_s ? json(*st.step_s) : json("scenario")},
                {"mode", mode},
                {"prior", st.prior},
                {"jobs", jobs},
                {"wall_s", wall},
                {"runs", all}}
               .dump(2)
        << "\n";
    if (!out) {
      std::fprintf(stderr, "bench_explore_experiments: cannot write '%s'\n", json_out.c_str());
      return 1;
    }
  }
  return 0;
}
