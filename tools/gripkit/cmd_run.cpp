// gripkit run: lockstep HIL. The real firmware (the code gripkit-fw runs), the emulated devices and the
// Simbody plant on in-process buses in virtual time; a host-side client sends the scenario's grasp over
// the host link (ISO-TP on the host bus) and waits for the outcome. See docs/hil.md.
//
//   gripkit run --scenario pick-box --json out.json [--fault SPEC]... [--seed N] [--duration S]
//               [--log-dir DIR] [--config FIRMWARE.json] [--servo auto|on|off] [--progress S] [-q]
//   gripkit run --list-scenarios | --list-faults
// Exit status: 0 the run completed (whatever the grasp outcome; read the JSON), 1 run-time failure or,
// with --expect OUTCOME, an outcome other than OUTCOME, 2 bad input (unknown scenario, bad fault spec,
// refused firmware parameters...).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "firmware/runtime/config/config_loader.hpp"
#include "firmware/runtime/time_source.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tools/explore/run_explore.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/command.hpp"
#include "tools/gripkit/run_servo_report.hpp"
#include "tools/gripkit/vision_producer.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;
using json = nlohmann::json;

// Counts heap allocations inside each firmware tick (the guard is armed only around Firmware::tick: the
// plant and the host-side client allocate and are not firmware).
class AllocationCounter final : public gk::sim::FirmwareTickHooks {
 public:
  void before_firmware_tick(const gk::Tick&) override { guard_.emplace(); }
  void after_firmware_tick(const gk::Tick&) override {
    count_ += guard_->allocations();
    guard_.reset();
  }
  std::uint64_t count() const { return count_; }

 private:
  std::optional<gk::test::AllocGuard> guard_;
  std::uint64_t count_ = 0;
};

class SteadyClock final : public gk::fw::TimeSource {
 public:
  gk::TimeNs now_ns() override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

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

std::string hex16(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", v);
  return b;
}
std::string hex64(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

json pose_json(const gk::hal::Pose& p) {
  return {{"xyz", p.position_m}, {"wxyz", p.orientation_wxyz}};
}

void list_faults() {
  std::printf("Fault specs: KIND[:TARGET]@START[-STOP][:PARAM], times in seconds of virtual time.\n");
  std::printf("Buses: arm (drives, nodes 3..8 or node3..node8), hand, tool (gripper, ft), host.\n\n");
  for (const auto& k : gk::sim::fault_kinds()) {
    if (std::string(k.name) != "vision-stale") std::printf("  %-38s %s\n", k.syntax, k.help);  // listed below
  }
  for (const auto& k : gk::tools::vision_fault_kinds())
    std::printf("  %-38s %s\n", k.syntax, k.help);  // camera scenarios
  std::printf(
      "\nExamples: silent:tool.gripper@6.0  busoff:arm@5.0  delay:tool@2.0:5ms  estop@7.5  "
      "corrupt:tool.ft@6.0:range\n");
}

void print_progress(const gk::sim::HilSession& s) {
  const auto& st = s.sim().stats();
  std::printf("gripkit run: t=%8.3f s  rtf %6.2f  phase %-9s", gk::to_seconds(s.sim().now()),
              st.real_time_factor(), gk::sim::to_string(s.host_phase()));
  for (const std::string& b : s.sim().bus_names()) {
    if (const auto* bus = s.sim().inproc_bus(b)) {
      std::printf("  %s %llu", b.c_str(), static_cast<unsigned long long>(bus->stats().frames.value()));
    }
  }
  std::printf(" frames\n");
  std::fflush(stdout);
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

  gk::sim::Scenario scenario;
  try {
    scenario = gk::sim::load_scenario(a.scenario);
  } catch (const gk::sim::ScenarioError& e) {
    throw UsageError(std::string("run: ") + e.what());
  }
  gk::sim::HilOptions opt;
  std::vector<std::string> reserved;
  gk::tools::VisionFaults vision_faults;
  for (const std::string& f : a.faults) {
    std::string error;
    const int v = gk::tools::parse_vision_fault(f, vision_faults, error);
    if (v < 0) throw UsageError("run: " + error);
    if (v > 0) continue;
    if (!gk::sim::add_fault(scenario, f, opt.corruptions, reserved, error)) throw UsageError("run: " + error);
  }
  std::string config;
  opt.params = gk::tools::load_cell_params(a.config, "run", &config);
  // Camera scenarios refine with the servo, unless --config or --servo says otherwise.
  if (const std::string e = gk::tools::apply_servo_mode(a.servo, !a.config.empty(), scenario, opt.params);
      !e.empty()) {
    throw UsageError("run: " + e);
  }
  opt.sim.seed = a.seed;
  opt.sim.log_dir = a.log_dir;
  opt.duration_s = a.duration;
  opt.grasp = !a.no_grasp;
  AllocationCounter allocations;
  opt.hooks = &allocations;
  check_expect_name(a.expect, gk::explore::runs_exploration(scenario));
  if (gk::explore::runs_exploration(scenario)) {  // tactile exploration (tools/explore/run_explore.hpp)
    const std::string outcome = gk::explore::run_explore(
        scenario, opt.params, {a.json_out, a.seed, a.duration, a.progress_s, a.quiet, a.log_dir},
        &allocations, [&allocations] { return allocations.count(); });
    return check_expected(a.expect, outcome);
  }

  std::unique_ptr<gk::sim::HilSession> session;
  try {
    session = std::make_unique<gk::sim::HilSession>(scenario, opt);
  } catch (const gk::sim::SimError& e) {
    const std::string what = e.what();
    if (what.find("parameters refused") != std::string::npos || what.find("fault '") != std::string::npos) {
      throw UsageError("run: " + what);
    }
    throw Failure("run: " + what);
  }
  std::unique_ptr<gk::tools::VisionProducer> vision;  // vision host agent (camera scenarios)
  try {
    vision = gk::tools::attach_vision(*session, vision_faults);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("run: ") + e.what());
  }
  const auto servo_report = gk::tools::attach_servo_report(*session);  // ground-truth servo figures
  SteadyClock clock;
  session->firmware().set_time_source(&clock);
  if (!a.quiet) {
    std::printf("gripkit run: scenario %s (seed %llu, %.3f s virtual, firmware %s)\n", scenario.name.c_str(),
                static_cast<unsigned long long>(session->sim().seed()), gk::to_seconds(session->end_ns()),
                config.c_str());
    for (const std::string& w : reserved)
      std::printf("gripkit run: fault '%s' is reserved (no effect)\n", w.c_str());
    std::fflush(stdout);
  }
  gk::sim::HilResult r;
  try {
    r = session->run(a.quiet ? std::function<void(const gk::sim::HilSession&)>{} : print_progress,
                     a.progress_s);
  } catch (const gk::sim::SimError& e) {
    throw UsageError(std::string("run: ") + e.what());  // a fault naming an unknown endpoint (first step)
  }

  const gk::fw::Firmware& fw = session->firmware();
  const auto& cost = fw.executive().tick_cost();
  json j;
  j["scenario"] = scenario.name;
  j["scenario_file"] = scenario.source;
  j["seed"] = session->sim().seed();
  j["outcome"] = gk::sim::outcome_name(r);
  j["reason"] = r.finished ? r.reason_name : "none";
  j["faults"] = json::array();
  for (const auto& f : r.faults) {
    j["faults"].push_back({{"code", hex16(f.code)},
                           {"name", f.name},
                           {"device", gk::sim::to_string(f.device)},
                           {"detail", f.detail},
                           {"device_error", hex16(f.device_error)},
                           {"time_s", f.time_s}});
  }
  {
    // The authenticated host link as both ends count it (docs/can-protocol.md, host link security).
    const auto& host = session->host();
    const gk::hal::HostLinkAuth fw_auth = session->firmware().host_endpoint().auth();
    j["host_link"] = {{"session", fw_auth.session},
                      {"host_counter", fw_auth.host_counter},
                      {"firmware_rejected",
                       {{"bad_mac", fw_auth.bad_mac},
                        {"stale_counter", fw_auth.stale_counter},
                        {"wrong_session", fw_auth.wrong_session}}},
                      {"heartbeats_sent", host.counters().heartbeats_sent},
                      {"commands_sent", host.counters().commands_sent},
                      {"host_rejected",
                       {{"bad_mac", host.counters().bad_mac},
                        {"stale_counter", host.counters().stale_counter},
                        {"wrong_session", host.counters().wrong_session}}}};
  }
  j["lift_height_m"] = r.lift_height_m;
  j["final_rise_m"] = r.final_rise_m;
  j["reported_lift_height_m"] = r.reported_lift_height_m;
  j["duration_s"] = r.duration_s;
  j["ticks"] = r.ticks;
  j["firmware_ticks"] = session->loop().firmware_ticks();
  j["wall_s"] = r.wall_s;
  j["real_time_factor"] = r.real_time_factor;
  j["plant_wall_s"] = r.plant_wall_s;
  j["heap_allocations_after_configure"] = allocations.count();
  j["allocation_counting"] = std::string(gk::test::counting_method()) + ", armed around every Firmware::tick";
  j["tick_cost_us"] = {{"p50", static_cast<double>(cost.percentile_ns(0.5)) * 1e-3},
                       {"p99", static_cast<double>(cost.percentile_ns(0.99)) * 1e-3},
                       {"max", static_cast<double>(cost.max_ns()) * 1e-3},
                       {"mean", static_cast<double>(cost.mean_ns()) * 1e-3}};
  if (scenario.grasp.present) {
    const auto& c = session->grasp_command();
    j["grasp"] = {{"sent_s", r.grasp_sent_s},
                  {"attempts", r.attempts},
                  {"resets", r.resets},
                  {"outcome_time_s", r.outcome_time_s},
                  {"command",
                   {{"pre_grasp", pose_json(c.pre_grasp)},
                    {"grasp", pose_json(c.grasp)},
                    {"approach", c.approach},
                    {"opening_m", c.opening_m},
                    {"force_limit_n", c.force_limit_n}}}};
  }
  j["phases"] = json::array();
  for (const auto& p : r.phases)
    j["phases"].push_back({{"time_s", p.time_s}, {"phase", gk::sim::to_string(p.phase)}});
  j["bus_logs"] = json::object();
  j["buses"] = json::array();
  for (const auto& b : r.buses) {
    if (!b.log_path.empty()) j["bus_logs"][b.name] = b.log_path;
    j["buses"].push_back({{"name", b.name},
                          {"digest", hex64(b.digest)},
                          {"lines", b.lines},
                          {"frames", b.frames},
                          {"load", b.load}});
  }
  j["injected_faults"] = a.faults;
  j["reserved_faults"] = reserved;
  j["corrupted_frames"] = r.corrupted_frames;
  j["plant_fault"] = session->sim().plant_faulted() ? session->sim().plant_fault() : "";
  j["warnings"] = session->sim().warnings();
  if (vision) j["vision"] = vision->to_json(true);
  j["servo_enabled"] = opt.params.servo.enabled;
  if (servo_report) servo_report->write(j);

  std::ofstream out(a.json_out);
  if (!out) throw Failure("run: cannot write '" + a.json_out + "'");
  out << j.dump(2) << "\n";
  if (!out) throw Failure("run: cannot write '" + a.json_out + "'");
  if (!a.quiet) {
    std::printf(
        "gripkit run: %s (%s) after %.3f s virtual, %llu ticks, rtf %.2f, lift %.3f m, %zu fault(s), "
        "%llu heap allocations in firmware ticks\n",
        gk::sim::outcome_name(r).c_str(), j["reason"].get<std::string>().c_str(), r.duration_s,
        static_cast<unsigned long long>(r.ticks), r.real_time_factor, r.lift_height_m, r.faults.size(),
        static_cast<unsigned long long>(allocations.count()));
    for (const auto& f : r.faults) {
      std::printf("gripkit run:   fault %s %s (%s) at %.3f s\n", hex16(f.code).c_str(), f.name.c_str(),
                  gk::sim::to_string(f.device), f.time_s);
    }
    for (const auto& b : r.buses) {
      if (!b.log_path.empty()) std::printf("gripkit run: log %s\n", b.log_path.c_str());
    }
  }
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
