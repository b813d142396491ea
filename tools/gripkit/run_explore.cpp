#include "tools/gripkit/run_explore.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "sim/scenarios/explore/explore_plot.hpp"
#include "sim/scenarios/explore/explore_report.hpp"
#include "sim/scenarios/explore/explore_session.hpp"
#include "sim/session/tick_alloc_counter.hpp"
#include "tools/gripkit/command.hpp"
#include "tools/gripkit/json_output.hpp"

namespace gk::explore {
namespace {

struct ExploreCli {
  std::string mode = "firmware";
  std::optional<std::uint32_t> steps;
  std::optional<double> step_s;
  std::string png;
  std::string prior;
};
ExploreCli& cli() {
  static ExploreCli c;
  return c;
}

}  // namespace

void add_run_explore_options(CLI::App* run) {
  run->add_option("--explore-mode", cli().mode,
                  "explore scenarios: firmware (in the loop, default) or kinematic")
      ->check(CLI::IsMember({"firmware", "kinematic"}));
  run->add_option("--explore-steps", cli().steps, "explore scenarios: exploration budget in control steps")
      ->check(CLI::Range(1u, 10'000'000u));
  run->add_option("--explore-step-s", cli().step_s,
                  "explore scenarios, firmware mode: virtual seconds per control "
                  "step (default: the scenario's explore.step_s, 0.04 in the shipped scenarios)")
      ->check(CLI::Range(0.001, 1.0));
  run->add_option("--explore-png", cli().png,
                  "explore scenarios: draw cloud, faces and chosen affordance to FILE")
      ->type_name("FILE");
  run->add_option("--explore-prior", cli().prior,
                  "explore scenarios, firmware mode: 'kinematic' starts the host's "
                  "contact set with a kinematic exploration of the same object")
      ->check(CLI::IsMember({"kinematic"}));
}

bool runs_exploration(const sim::Scenario& scenario) {
  return scenario.explore.present;
}

std::string run_explore(const sim::Scenario& scenario, const fw::Params& params, const RunExploreArgs& args) {
  sim::TickAllocationCounter allocations;  // heap allocations inside each firmware tick
  ExploreRunOptions o;
  o.mode = cli().mode == "kinematic" ? ExploreMode::kKinematic : ExploreMode::kFirmware;
  o.params = params;
  o.seed = args.seed;
  o.steps = cli().steps;
  o.step_s = cli().step_s;
  o.kinematic_prior = cli().prior == "kinematic";
  o.duration_s = args.duration_s;
  o.hooks = &allocations;
  if (!args.log_dir.empty() && o.mode == ExploreMode::kKinematic) {
    throw tools::UsageError(
        "run: --log-dir needs --explore-mode firmware (the kinematic explorer has no buses)");
  }
  o.log_dir = args.log_dir;
  o.progress_s = args.progress_s;
  if (!args.quiet && args.progress_s > 0.0) {
    o.progress = [](const std::string& line) {
      std::printf("gripkit run: %s\n", line.c_str());
      std::fflush(stdout);
    };
  }
  if (!args.quiet) {
    std::printf("gripkit run: exploration of '%s' (%s, %u control steps)\n", scenario.name.c_str(),
                to_string(o.mode), o.steps.value_or(scenario.explore.steps));
    std::fflush(stdout);
  }
  ExploreRunResult r;
  try {
    r = run_exploration(scenario, o);
  } catch (const sim::ScenarioError& e) {
    throw tools::UsageError(std::string("run: ") + e.what());
  } catch (const sim::SimError& e) {
    const std::string what = e.what();
    if (what.find("parameters refused") != std::string::npos) throw tools::UsageError("run: " + what);
    throw tools::Failure("run: " + what);
  }
  ExploreRunFields run;
  run.scenario_file = scenario.source;
  if (o.mode == ExploreMode::kFirmware) run.heap_allocations = allocations.allocations();
  const nlohmann::json j = explore_json(r, {}, run);
  tools::write_json_file(args.json_out, j, "run");
  if (!cli().png.empty()) {
    std::string error;
    const std::string caption = scenario.name + " (" + to_string(o.mode) +
                                "): " + std::to_string(r.flow->contacts().size()) + " contacts, " +
                                std::to_string(j["faces"].size()) + " faces, outcome " + r.outcome.result;
    if (!write_explore_png(r, cli().png, caption, &error)) throw tools::Failure("run: " + error);
  }
  if (!args.quiet) {
    std::printf(
        "gripkit run: %s: %zu contacts, %zu faces, %zu affordances (%s), reconfigurations %u small / %u "
        "large, "
        "outcome %s%s\n",
        to_string(o.mode), r.flow->contacts().size(), j["faces"].size(), j["affordances"].size(),
        r.flow->executed() ? "one executed" : "none executable", r.small_reconfigurations,
        r.large_reconfigurations, r.outcome.result.c_str(), r.outcome.success ? " (success)" : "");
    if (!r.outcome.detail.empty()) std::printf("gripkit run:   %s\n", r.outcome.detail.c_str());
  }
  return r.outcome.result;
}

}  // namespace gk::explore
