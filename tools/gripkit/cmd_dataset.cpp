// gripkit dataset: merge, compare and summarise grasp-trial files.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/dataset/trial_diff.hpp"
#include "host/dataset/trial_file.hpp"
#include "host/dataset/trial_merge.hpp"
#include "host/dataset/trial_stats.hpp"
#include "host/dataset/trial_stats_plot.hpp"
#include "tools/gripkit/cmd_dataset.hpp"
#include "tools/gripkit/command.hpp"

namespace {

namespace ds = gk::host::dataset;
using gk::tools::DatasetCommand;

ds::TrialFile read_input(const std::string& path) {
  try {
    return ds::read_trial_file(path);
  } catch (const ds::TrialFileError& e) {
    throw gk::tools::UsageError(e.what());
  }
}

// ---- merge ----

struct MergeArgs {
  std::vector<std::string> inputs;
  std::string out;
};

void run_merge(const MergeArgs& a) {
  std::string generator = "gripkit dataset merge";
  for (const std::string& in : a.inputs) generator += " " + in;
  generator += " --out " + a.out;
  const std::vector<std::filesystem::path> inputs(a.inputs.begin(), a.inputs.end());
  ds::MergeSummary s;
  try {
    s = ds::merge_trial_files(inputs, a.out, generator);
  } catch (const ds::TrialFileError& e) {
    throw gk::tools::UsageError(e.what());
  }
  std::printf("merge: %zu files, %zu trials read, %zu duplicates, %zu trials written to %s\n",
              a.inputs.size(), s.read, s.duplicates, s.written, a.out.c_str());
}

void setup_merge(CLI::App& cmd) {
  auto args = std::make_shared<MergeArgs>();
  cmd.add_option("inputs", args->inputs, "Trial files (.h5) to merge")->required();
  cmd.add_option("--out,-o", args->out,
                 "Merged trial file, written atomically (sorted by object, source, "
                 "seed, index)")
      ->required();
  cmd.callback([args] { run_merge(*args); });
}

// ---- diff ----

struct DiffArgs {
  std::string a;
  std::string b;
};

void run_diff(const DiffArgs& a) {
  const ds::TrialFile fa = read_input(a.a);
  const ds::TrialFile fb = read_input(a.b);
  const std::string difference = ds::diff_trials(fa.trials, fb.trials, a.a, a.b);
  if (difference.empty()) {
    std::printf("diff: %s and %s hold the same %zu trials\n", a.a.c_str(), a.b.c_str(), fa.trials.size());
    return;
  }
  throw gk::tools::Failure(a.a + " and " + a.b + " differ: " + difference);
}

void setup_diff(CLI::App& cmd) {
  auto args = std::make_shared<DiffArgs>();
  cmd.add_option("a", args->a, "First trial file")->required();
  cmd.add_option("b", args->b, "Second trial file")->required();
  cmd.callback([args] { run_diff(*args); });
}

// ---- stats ----

struct StatsArgs {
  std::string input;
  bool json = false;
  bool markdown = false;
  std::string png;
};

nlohmann::json rates_json(const ds::LabelRates& r) {
  nlohmann::json j;
  j["count"] = r.count;
  for (std::size_t l = 0; l < ds::kLabels.size(); ++l) {
    const ds::Proportion& p = r.rates[l];
    j["rates"][ds::to_string(ds::kLabels[l])] = {
        {"successes", p.successes}, {"rate", p.rate}, {"low", p.low}, {"high", p.high}};
  }
  return j;
}

std::string interval(const ds::Proportion& p) {
  char text[40];
  std::snprintf(text, sizeof text, "%.3f [%.3f, %.3f]", p.rate, p.low, p.high);
  return text;
}

// The statistics as rows of cells: a header, one row per group, the totals.
std::vector<std::vector<std::string>> stats_rows(const ds::TrialStats& s, const std::string& total_name) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"object", "source", "effector", "n"});
  for (const ds::Label l : ds::kLabels) rows.back().push_back(ds::to_string(l));
  const auto add = [&](const std::string& object, const char* source, const char* effector,
                       const ds::LabelRates& r) {
    rows.push_back({object, source, effector, std::to_string(r.count)});
    for (const ds::Proportion& p : r.rates) rows.back().push_back(interval(p));
  };
  for (const ds::GroupStats& g : s.groups)
    add(g.object_id, ds::to_string(g.source), ds::to_string(g.effector), g.labels);
  add(total_name, "", "", s.total);
  return rows;
}

void print_text(const std::string& file, const ds::TrialStats& s) {
  std::printf("stats: %s: %zu trials in %zu groups (rate [Wilson 95%% interval])\n", file.c_str(),
              s.total.count, s.groups.size());
  const auto rows = stats_rows(s, "total");
  std::vector<std::size_t> width(rows.front().size(), 0);
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      line += c == 0 ? "" : "  ";
      line += c == 3 ? pad + row[c] : row[c] + pad;  // n right-aligned
    }
    std::printf("%s\n", line.substr(0, line.find_last_not_of(' ') + 1).c_str());
  }
}

void print_markdown(const ds::TrialStats& s) {
  const auto rows = stats_rows(s, "**total**");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::string line = "|";
    for (const std::string& cell : rows[r]) line += " " + cell + " |";
    std::printf("%s\n", line.c_str());
    if (r == 0) {
      std::string rule = "|---|---|---|---:|";
      for (std::size_t l = 0; l < ds::kLabels.size(); ++l) rule += "---|";
      std::printf("%s\n", rule.c_str());
    }
  }
}

void run_stats(const StatsArgs& a) {
  const ds::TrialFile file = read_input(a.input);
  const ds::TrialStats s = ds::trial_stats(file.trials);
  if (a.json) {
    nlohmann::json j;
    j["file"] = a.input;
    j["schema_version"] = file.schema_version;
    j["generator"] = file.generator;
    j["groups"] = nlohmann::json::array();
    for (const ds::GroupStats& g : s.groups) {
      nlohmann::json gj = rates_json(g.labels);
      gj["object_id"] = g.object_id;
      gj["source"] = ds::to_string(g.source);
      gj["effector"] = ds::to_string(g.effector);
      j["groups"].push_back(gj);
    }
    j["total"] = rates_json(s.total);
    std::printf("%s\n", j.dump(2).c_str());
  } else if (a.markdown) {
    print_markdown(s);
  } else {
    print_text(a.input, s);
  }
  if (!a.png.empty()) {
    try {
      ds::write_stats_png(s, a.png);
    } catch (const std::runtime_error& e) {
      throw gk::tools::UsageError(e.what());
    }
  }
}

void setup_stats(CLI::App& cmd) {
  auto args = std::make_shared<StatsArgs>();
  cmd.add_option("file", args->input, "Trial file (.h5)")->required();
  auto* json =
      cmd.add_flag("--json", args->json,
                   "Print JSON: {file, schema_version, generator, groups: [{object_id, source, effector, "
                   "count, rates: {LABEL: {successes, rate, low, high}}}], total}");
  cmd.add_flag("--markdown", args->markdown, "Print a Markdown table")->excludes(json);
  cmd.add_option("--png", args->png, "Also write a chart of the rates with their intervals to this PNG")
      ->check(
          [](const std::string& p) {
            return std::filesystem::path(p).extension() == ".png" ? std::string()
                                                                  : p + ": not a .png file name";
          },
          "FILE.png");
  cmd.callback([args] { run_stats(*args); });
}

// The subcommands of `gripkit dataset`, one row each.
const DatasetCommand kDatasetCommands[] = {
    {"generate",
     "Run labelled grasp trials with the firmware in the loop (resumable, shardable) into a trial file",
     gk::tools::setup_dataset_generate},
    {"merge", "Union of trial files by key, sorted; the same key with different content is an error",
     setup_merge},
    {"diff",
     "Compare two trial files record by record: exit 0 when they hold the same trials, else 1 and the "
     "first difference",
     setup_diff},
    {"stats",
     "Per (object, source, effector): count and rates of force_stop, lifted, shake_held, home_held, "
     "force_closure with Wilson 95% intervals",
     setup_stats},
};

void add_dataset(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "Grasp-trial datasets (HDF5): generate, merge, diff, stats");
  dataset->require_subcommand(1);
  for (const DatasetCommand& c : kDatasetCommands) c.setup(*dataset->add_subcommand(c.name, c.description));
}

}  // namespace

GK_REGISTER_COMMAND(dataset, add_dataset);
