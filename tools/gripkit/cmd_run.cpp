// gripkit run: lockstep HIL. The real firmware (the code gripkit-fw runs), the emulated devices and the
// Simbody plant on in-process buses in virtual time; a host-side client sends the scenario's grasp over
// the host link (ISO-TP on the host bus) and waits for the outcome. See docs/hil.md.
// This file parses the arguments, runs sim/scenarios/grasp's GraspRun (or the exploration of an explore
// scenario, run_explore.hpp) and writes its report.
//
//   gripkit run --scenario pick-box --json out.json [--fault SPEC]... [--seed N] [--duration S]
//               [--log-dir DIR] [--config FIRMWARE.json] [--servo auto|on|off] [--progress S] [-q]
//   gripkit run --list-scenarios | --list-faults
// Exit status: 0 the run completed (whatever the grasp outcome; read the JSON), 1 run-time failure or,
// with --expect OUTCOME, an outcome other than OUTCOME, 2 bad input (unknown scenario, bad fault spec,
// refused firmware parameters...).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "host/link/vocabulary.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/scenarios/grasp/grasp_run.hpp"
#include "sim/scenarios/servo/run_servo_report.hpp"
#include "sim/session/fault_plan.hpp"
#include "sim/session/run_report.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/command.hpp"
#include "tools/gripkit/json_output.hpp"
#include "tools/gripkit/run_explore.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;

struct RunArgs {
  std::string scenario;
  std::vector<std::string> faults;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::string json_out;
  std::string log_dir;
  std::string config;
  std::string servo = "auto";
  double progress_s = 1.0;
  bool quiet = false;
  bool list_scenarios = false;
  bool list_faults = false;
  bool no_grasp = false;
  std::string expect;
};

// --expect: the outcome names of grasp runs, and the form of exploration outcomes (explore_session.cpp).
void check_expect_name(const std::string& expect, bool exploration) {
  if (expect.empty()) return;
  if (exploration) {
    const bool word = expect.find_first_not_of("abcdefghijklmnopqrstuvwxyz-") == std::string::npos;
    if (!word) throw UsageError("run: --expect " + expect + ": not an outcome name");
    return;
  }
  for (const char* n :
       {"stable", "empty", "lost", "timeout", "aborted", "collision", "rejected", "fault", "incomplete"}) {
    if (expect == n) return;
  }
  throw UsageError("run: --expect " + expect +
                   ": not a grasp outcome (stable, empty, lost, timeout, aborted, collision, rejected, "
                   "fault, incomplete)");
}

void check_expected(const std::string& expect, const std::string& outcome) {
  if (!expect.empty() && outcome != expect) throw Failure("run: outcome " + outcome + ", expected " + expect);
}

void list_faults() {
  std::printf("Fault specs: KIND[:TARGET]@START[-STOP][:PARAM], times in seconds of virtual time.\n");
  std::printf("Buses: arm (drives, nodes 3..8 or node3..node8), hand, tool (gripper, ft), host.\n\n");
  for (const auto& k : gk::sim::all_fault_kinds()) std::printf("  %-38s %s\n", k.syntax, k.help);
  std::printf(
      "\nExamples: silent:tool.gripper@6.0  busoff:arm@5.0  delay:tool@2.0:5ms  estop@7.5  "
      "corrupt:tool.ft@6.0:range\n");
}

void print_progress(const gk::sim::HilSession& s) {
  const auto& st = s.sim().stats();
  std::printf("gripkit run: t=%8.3f s  rtf %6.2f  phase %-9s", gk::to_seconds(s.sim().now()),
              st.real_time_factor(), gk::host::link::to_string(s.host_phase()));
  for (const std::string& b : s.sim().bus_names()) {
    if (const auto* bus = s.sim().inproc_bus(b)) {
      std::printf("  %s %llu", b.c_str(), static_cast<unsigned long long>(bus->stats().frames.value()));
    }
  }
  std::printf(" frames\n");
  std::fflush(stdout);
}

void print_summary(const gk::sim::HilResult& r, std::uint64_t heap_allocations) {
  std::printf(
      "gripkit run: %s (%s) after %.3f s virtual, %llu ticks, rtf %.2f, lift %.3f m, %zu fault(s), "
      "%llu heap allocations in firmware ticks\n",
      gk::sim::outcome_name(r).c_str(), r.finished ? r.reason_name.c_str() : "none", r.duration_s,
      static_cast<unsigned long long>(r.ticks), r.real_time_factor, r.lift_height_m, r.faults.size(),
      static_cast<unsigned long long>(heap_allocations));
  for (const auto& f : r.faults) {
    std::printf("gripkit run:   fault %s %s (%s) at %.3f s\n", gk::sim::hex_code(f.code).c_str(),
                f.name.c_str(), gk::host::link::to_string(f.device), f.time_s);
  }
  for (const auto& b : r.buses) {
    if (!b.log_path.empty()) std::printf("gripkit run: log %s\n", b.log_path.c_str());
  }
}

void run(const RunArgs& a) {
  if (a.list_scenarios) {
    for (const gk::sim::ScenarioInfo& s : gk::sim::list_scenarios()) {
      std::printf("%-20s %s\n", s.name.c_str(), s.description.c_str());
    }
    return;
  }
  if (a.list_faults) {
    list_faults();
    return;
  }
  if (a.scenario.empty()) throw UsageError("run: --scenario is required (see --list-scenarios)");
  if (a.json_out.empty()) throw UsageError("run: --json OUT is required");
  if (a.duration && !(*a.duration > 0.0 && *a.duration <= 1e5))
    throw UsageError("run: --duration must be in (0, 1e5] s");
  if (!(a.progress_s >= 0.0 && a.progress_s <= 1e6))
    throw UsageError("run: --progress must be in [0, 1e6] s");

  // Parse: the scenario with the fault specs, the firmware parameters with the servo mode.
  gk::sim::Scenario scenario;
  try {
    scenario = gk::sim::load_scenario(a.scenario);
  } catch (const gk::sim::ScenarioError& e) {
    throw UsageError(std::string("run: ") + e.what());
  }
  gk::sim::FaultPlan faults;
  for (const std::string& f : a.faults) {
    std::string error;
    if (!gk::sim::add_fault(scenario, faults, f, error)) throw UsageError("run: " + error);
  }
  gk::sim::GraspRunOptions opt;
  std::string config;
  opt.params = gk::tools::load_cell_params(a.config, "run", &config);
  // Camera scenarios refine with the servo, unless --config or --servo says otherwise.
  if (const std::string e = gk::sim::apply_servo_mode(a.servo, !a.config.empty(), scenario, opt.params);
      !e.empty()) {
    throw UsageError("run: " + e);
  }
  opt.seed = a.seed;
  opt.log_dir = a.log_dir;
  opt.duration_s = a.duration;
  opt.grasp = !a.no_grasp;
  opt.injected_faults = a.faults;
  check_expect_name(a.expect, gk::explore::runs_exploration(scenario));
  if (gk::explore::runs_exploration(scenario)) {  // tactile exploration (tools/gripkit/run_explore.hpp)
    const std::string outcome = gk::explore::run_explore(
        scenario, opt.params, {a.json_out, a.seed, a.duration, a.progress_s, a.quiet, a.log_dir});
    return check_expected(a.expect, outcome);
  }

  // Run.
  std::unique_ptr<gk::sim::GraspRun> grasp;
  try {
    grasp = std::make_unique<gk::sim::GraspRun>(scenario, faults, opt);
  } catch (const gk::sim::SimError& e) {
    const std::string what = e.what();
    if (what.find("parameters refused") != std::string::npos || what.find("fault '") != std::string::npos) {
      throw UsageError("run: " + what);
    }
    throw Failure("run: " + what);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("run: ") + e.what());  // vision faults the scenario cannot take
  }
  if (!a.quiet) {
    std::printf("gripkit run: scenario %s (seed %llu, %.3f s virtual, firmware %s)\n", scenario.name.c_str(),
                static_cast<unsigned long long>(grasp->session().sim().seed()),
                gk::to_seconds(grasp->session().end_ns()), config.c_str());
    for (const std::string& w : faults.reserved)
      std::printf("gripkit run: fault '%s' is reserved (no effect)\n", w.c_str());
    std::fflush(stdout);
  }
  gk::sim::HilResult r;
  try {
    r = grasp->run(a.quiet ? std::function<void(const gk::sim::HilSession&)>{} : print_progress,
                   a.progress_s);
  } catch (const gk::sim::SimError& e) {
    throw UsageError(std::string("run: ") + e.what());  // a fault naming an unknown endpoint (first step)
  }

  // Write.
  gk::tools::write_json_file(a.json_out, grasp->report(r), "run");
  if (!a.quiet) print_summary(r, grasp->heap_allocations());
  check_expected(a.expect, gk::sim::outcome_name(r));
}

void add_run(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "lockstep HIL: firmware + emulated devices + Simbody plant in virtual time, grasp over the host link");
  cmd->add_option("-s,--scenario", a->scenario,
                  "scenario name (the config directory's scenarios/) or JSON file");
  cmd->add_option("--fault", a->faults,
                  "inject a fault KIND[:TARGET]@START[-STOP][:PARAM] (repeatable; --list-faults)")
      ->type_name("SPEC");
  cmd->add_option("--seed", a->seed, "seed (default: the scenario's)");
  cmd->add_option("--duration", a->duration, "virtual seconds at most (default: the scenario's)");
  cmd->add_option("--json", a->json_out, "write the result as JSON to OUT")->type_name("OUT");
  cmd->add_option("--log-dir", a->log_dir, "write every bus as a candump -L log DIR/<bus>.log");
  cmd->add_option("--config", a->config,
                  "firmware parameters (JSON, as gripkit-fw --config; default: "
                  "$GRIPKIT_FIRMWARE_CONFIG or firmware/sim-cell.json of the config directory)");
  cmd->add_option("--servo", a->servo,
                  "visual servo: auto (on for camera scenarios with a grasp, unless --config "
                  "is given: then its servo.enabled), on, off (e.g. the open-loop baseline)")
      ->type_name("auto|on|off");
  cmd->add_option("--progress", a->progress_s, "progress line every S virtual seconds (0: none)");
  cmd->add_flag("--no-grasp", a->no_grasp, "bring up and reset only; do not send the scenario's grasp");
  cmd->add_option("--expect", a->expect,
                  "exit 1 (after writing the JSON) when the outcome is not OUTCOME "
                  "(grasp: stable, fault, collision...; exploration: held, no-affordance...)")
      ->type_name("OUTCOME");
  cmd->add_flag("-q,--quiet", a->quiet, "no progress or summary output");
  cmd->add_flag("--list-scenarios", a->list_scenarios, "list the scenarios with a one-line description");
  cmd->add_flag("--list-faults", a->list_faults, "describe the fault specs");
  gk::explore::add_run_explore_options(cmd);
  cmd->callback([a] { run(*a); });
}

}  // namespace

GK_REGISTER_COMMAND(run, add_run);
