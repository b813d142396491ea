// gripkit dataset generate: labelled grasp trials from the plant, with the firmware in the loop.
//
//   gripkit dataset generate --objects LIST|DIR --source box|random|perturb --trials N --seed S
//                            --effector gripper|hand [--shard I/N] --out FILE.h5
// Resumes: trials whose key is already in FILE are skipped. Checkpoints FILE atomically every
// --checkpoint-s and at the end; SIGINT/SIGTERM finish the current trial, write FILE and exit 130.
// Exit status: 0 done, 1 run-time failure, 2 bad input.
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "firmware/runtime/config/config_loader.hpp"
#include "host/dataset/trial_file.hpp"
#include "sim/trials/object_points.hpp"
#include "sim/trials/object_spec.hpp"
#include "sim/trials/trial_set.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/cmd_dataset.hpp"
#include "tools/gripkit/command.hpp"

namespace {

namespace ds = gk::host::dataset;
namespace tr = gk::sim::trials;
using gk::tools::UsageError;

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) {
  g_stop.store(true);
}

struct GenerateArgs {
  std::string objects;
  std::string source;
  std::size_t trials = 0;
  std::uint64_t seed = 1;
  std::string effector = "gripper";
  std::string shard = "0/1";
  std::string out;
  double object_size_m = 0.12;
  double checkpoint_s = 10.0;
  std::string config;
  bool json = false;
  bool quiet = false;
};

ds::HypothesisSource parse_source(const std::string& s) {
  if (s == "box") return ds::HypothesisSource::kBox;
  if (s == "random") return ds::HypothesisSource::kRandom;
  if (s == "perturb") return ds::HypothesisSource::kPerturb;
  throw UsageError("dataset generate: --source " + s + ": expected box, random or perturb");
}

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

// One line on stderr: a bar on a terminal (redrawn), else a line every few seconds.
class Progress {
 public:
  Progress(std::size_t total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  void update(std::size_t done, std::size_t skipped) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (!tty_ && done < total_ && elapsed - last_line_s_ < 5.0) return;
    last_line_s_ = elapsed;
    const std::size_t run = done - skipped;
    const double rate = elapsed > 0 ? static_cast<double>(run) / elapsed : 0.0;
    char eta[32] = "?";  // no trial run yet: no rate to estimate from
    if (rate > 0) std::snprintf(eta, sizeof eta, "%.0f s", static_cast<double>(total_ - done) / rate);
    const int width = 30;
    const int filled = total_ > 0
                           ? static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total_))
                           : width;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, ' ');
    std::fprintf(stderr, "%s[%s] %zu/%zu trials  %.2f trials/s  ETA %s%s", tty_ ? "\r" : "", bar.c_str(),
                 done, total_, rate, eta, tty_ ? "" : "\n");
    if (tty_ && done >= total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::size_t total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_line_s_ = -1e9;
};

std::string generator_line(const GenerateArgs& a) {
  return "gripkit dataset generate --objects " + a.objects + " --source " + a.source + " --trials " +
         std::to_string(a.trials) + " --seed " + std::to_string(a.seed) + " --effector " + a.effector +
         " --shard " + a.shard + " --object-size " + std::to_string(a.object_size_m);
}

void run_generate(const GenerateArgs& a) {
  if (a.trials == 0) throw UsageError("dataset generate: --trials must be at least 1");
  if (a.effector != "gripper" && a.effector != "hand")
    throw UsageError("dataset generate: --effector " + a.effector + ": expected gripper or hand");
  if (!(a.object_size_m > 0.005 && a.object_size_m < 1.0))
    throw UsageError("dataset generate: --object-size must be in (0.005, 1) m");
  if (!(a.checkpoint_s > 0.0)) throw UsageError("dataset generate: --checkpoint-s must be > 0");
  tr::TrialSetSpec spec;
  spec.source = parse_source(a.source);
  spec.effector = a.effector == "hand" ? ds::Effector::kHand : ds::Effector::kGripper;
  spec.trials_per_object = a.trials;
  spec.seed = a.seed;
  if (!tr::parse_shard(a.shard, spec.shard_index, spec.shard_count))
    throw UsageError("dataset generate: --shard " + a.shard + ": expected I/N with 0 <= I < N");

  gk::sim::ObjectDefaults defaults;
  defaults.size_m = a.object_size_m;
  std::vector<gk::sim::ObjectSpec> specs;
  try {
    specs = gk::sim::load_objects(a.objects, defaults);
  } catch (const gk::sim::ObjectError& e) {
    throw UsageError(std::string("dataset generate: ") + e.what());
  }
  try {
    for (const gk::sim::ObjectSpec& s : specs) spec.objects.push_back(tr::trial_object(s));
  } catch (const gk::sim::ObjectError& e) {
    throw gk::tools::Failure(std::string("dataset generate: ") + e.what());
  }

  tr::TrialOptions options;
  options.params = gk::tools::load_cell_params(a.config, "dataset generate");

  // Resume: keep what the file holds.
  std::vector<ds::TrialRecord> records;
  std::set<std::uint64_t> have;
  if (std::filesystem::exists(a.out)) {
    try {
      records = ds::read_trial_file(a.out).trials;
    } catch (const ds::TrialFileError& e) {
      throw UsageError(std::string("dataset generate: --out: ") + e.what());
    }
    for (const ds::TrialRecord& r : records) have.insert(r.key);
  }

  tr::TrialSet set(spec, options);
  if (!a.quiet)
    for (const std::string& n : set.notes()) std::fprintf(stderr, "dataset generate: %s\n", n.c_str());
  const std::vector<tr::PlannedTrial>& planned = set.planned();
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);

  const std::string generator = generator_line(a);
  Progress progress(planned.size(), a.quiet);
  std::size_t done = 0, skipped = 0, ran = 0;
  double cpu_trials = 0.0, virtual_s = 0.0;
  auto last_write = std::chrono::steady_clock::now();
  bool dirty = false;
  auto checkpoint = [&] {
    try {
      ds::write_trial_file(a.out, records, generator);
    } catch (const ds::TrialFileError& e) {
      throw gk::tools::Failure(std::string("dataset generate: ") + e.what());
    }
    dirty = false;
    last_write = std::chrono::steady_clock::now();
  };
  for (const tr::PlannedTrial& t : planned) {
    if (g_stop.load()) break;
    if (have.count(t.key) != 0) {
      ++done;
      ++skipped;
      progress.update(done, skipped);
      continue;
    }
    const double c0 = cpu_seconds();
    ds::TrialRecord r = set.run(t);
    cpu_trials += cpu_seconds() - c0;
    virtual_s += r.virtual_s;
    records.push_back(std::move(r));
    dirty = true;
    ++done;
    ++ran;
    progress.update(done, skipped);
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_write).count() >=
        a.checkpoint_s)
      checkpoint();
  }
  if (dirty || !std::filesystem::exists(a.out)) checkpoint();
  const bool interrupted = g_stop.load();

  std::map<std::string, std::size_t> per_object;
  for (const tr::PlannedTrial& t : planned) ++per_object[spec.objects[t.object].id];
  if (a.json) {
    nlohmann::json j = {{"out", a.out},
                        {"planned", planned.size()},
                        {"set_total", set.total()},
                        {"ran", ran},
                        {"skipped", skipped},
                        {"records_in_file", records.size()},
                        {"interrupted", interrupted},
                        {"cpu_s", cpu_trials},
                        {"virtual_s", virtual_s},
                        {"trials_per_cpu_s", cpu_trials > 0 ? static_cast<double>(ran) / cpu_trials : 0.0},
                        {"notes", set.notes()}};
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!a.quiet) {
    std::printf(
        "dataset generate: %zu trials run, %zu already in %s, %zu in the file; %.1f s CPU (%.2f trials per "
        "CPU-second), %.1f s virtual%s\n",
        ran, skipped, a.out.c_str(), records.size(), cpu_trials,
        cpu_trials > 0 ? static_cast<double>(ran) / cpu_trials : 0.0, virtual_s,
        interrupted ? "; interrupted, resume with the same command" : "");
  }
  if (interrupted) gk::tools::exit_code() = 130;
}

}  // namespace

namespace gk::tools {

void setup_dataset_generate(CLI::App& cmd) {
  auto a = std::make_shared<GenerateArgs>();
  cmd.add_option("--objects", a->objects,
                 "Objects: a comma list of object JSON files and mesh files, or a directory of them")
      ->required();
  cmd.add_option("--source", a->source, "Grasp source: box (box planner on a depth view), random, perturb")
      ->required();
  cmd.add_option("--trials", a->trials, "Trials per object (the box source may have fewer hypotheses)")
      ->required();
  cmd.add_option("--seed", a->seed, "Seed of the set (grasps, sensor noise, plant)");
  cmd.add_option("--effector", a->effector, "gripper or hand");
  cmd.add_option("--shard", a->shard, "Run shard I of N (I/N): trials whose number mod N is I");
  cmd.add_option("--out", a->out, "Trial file (.h5): resumed if it exists, written atomically")->required();
  cmd.add_option("--object-size", a->object_size_m, "Longest side of a bare mesh, m (default 0.12)");
  cmd.add_option("--checkpoint-s", a->checkpoint_s, "Write the file at least this often, s (default 10)");
  cmd.add_option("--config", a->config,
                 "Firmware parameters of the cell (default: the cell's sim-cell.json)");
  cmd.add_flag("--json", a->json, "Print a JSON summary");
  cmd.add_flag("-q,--quiet", a->quiet, "No progress or summary");
  cmd.callback([a] { run_generate(*a); });
}

}  // namespace gk::tools
