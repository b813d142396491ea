#pragma once
// `gripkit run --scenario explore-sphere|explore-receiver|explore-duck --json OUT`: a scenario with an
// `explore` section runs the tactile exploration (explore_session.hpp) instead of the grasp script, and
// OUT gets the exploration report (explore_report.hpp) plus the firmware's heap allocations.
// Options it adds to `gripkit run`:
//   --explore-mode firmware|kinematic   firmware in the loop (default) or the kinematic explorer
//   --explore-steps N                   exploration budget in control steps (default: the scenario's)
//   --explore-step-s S                  firmware mode: virtual seconds per control step (default: scenario)
//   --explore-png FILE                  also draw the cloud, faces and chosen affordance
//   --explore-prior kinematic           firmware mode: start the host's contact set with a kinematic run's
// Errors: sim::ScenarioError/SimError become tools::UsageError (bad input) or tools::Failure.
// Not real-time code.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "firmware/runtime/params.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/lockstep/scenario.hpp"

namespace gk::explore {

// Registers the options above on the `run` subcommand (call once from cmd_run.cpp's add_run).
void add_run_explore_options(CLI::App* run);

struct RunExploreArgs {
  std::string json_out;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  double progress_s = 1.0;
  bool quiet = false;
  std::string
      log_dir;  // --log-dir: the buses as candump -L logs (firmware mode; kinematic mode has no buses)
};

// True when `gripkit run` should run this scenario as an exploration.
bool runs_exploration(const sim::Scenario& scenario);
// Runs it (firmware mode: with the allocation guard around every firmware tick) and writes the JSON.
// Returns the outcome (the JSON's outcome.result).
std::string run_explore(const sim::Scenario& scenario, const fw::Params& params, const RunExploreArgs& args);

}  // namespace gk::explore
