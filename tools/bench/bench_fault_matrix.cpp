// bench_fault_matrix: every fault kind x the pick, servo and explore scenarios x injection in the approach,
// the close and the lift, lockstep with the real firmware. A report, not a test.
//
//   bench_fault_matrix [--only pick|servo|explore]... [--phase approach|close|lift]... [--json OUT]
//                      [--markdown OUT] [--config FW.json] [--check REFERENCE.json] [-q]
//
// The table of docs/fault-matrix.md, from the tree's root:
//   build/release/tools/bench/bench_fault_matrix --json docs/figures/fault-matrix.json --markdown
//   docs/fault-matrix.md
//
// Scenarios: pick = pick-box; servo = servo-calib-error with the rendered stereo head and the visual servo
// (its approach column is the servo refinement); explore = explore-box with a kinematic prior and a short
// firmware exploration (600 steps of 3 ms), so that the execution (approach, close, lift) comes soon.
// Each scenario first runs clean; its phase times place every injection at 40 % into the phase. A case:
//   outcome       the grasp outcome (explore: the exploration outcome)
//   reported      the fault reports on the host link (code name and device), first first
//   to stop (s)   from the injection to the first latched fault: the supervisor's controlled stop begins
//   grip          lift injections only: held (object still >= 2 cm up at the end) or dropped
//   verdict       tolerated (clean outcome, nothing reported), reported (a fault report), or UNREPORTED
//                 (the outcome differs from the clean run's and nothing was reported: misleading)
// Lockstep runs are deterministic: --check REFERENCE.json re-runs the selected cases and compares each row
// with the reference (exit 1 on a difference), which is how the docs are kept true.
// Exit status: 0 done (any verdicts), 1 a --check difference or a case that could not run, 2 bad input.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "firmware/runtime/config/config_loader.hpp"
#include "hal/platform/data_dir.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/host_link_client.hpp"
#include "sim/lockstep/scenario.hpp"
#include "tools/explore/explore_session.hpp"
#include "tools/gripkit/run_servo_report.hpp"
#include "tools/gripkit/vision_producer.hpp"

namespace {

using json = nlohmann::json;

constexpr const char* kPhases[] = {"approach", "close", "lift"};
constexpr double kPhaseFraction = 0.4;
constexpr double kHeldRiseM = 0.02;

// A fault kind as written for each scenario family ("" = not applicable); @T is appended.
struct FaultRow {
  const char* kind;
  const char* gripper_cell;  // pick, servo
  const char* hand_cell;     // explore
  const char* param;         // appended after @T (may be empty)
};
constexpr FaultRow kFaults[] = {
    {"drop", "drop:arm", "drop:arm", ":0.3"},
    {"burst", "burst:arm", "burst:arm", ":0.05"},
    {"delay", "delay:tool", "delay:hand", ":0.005"},
    {"duplicate", "duplicate:arm", "duplicate:arm", ":0.5"},
    {"corrupt (bits)", "corrupt:arm", "corrupt:arm", ":0.01"},
    {"errors", "errors:arm.5", "errors:arm.5", ":0.3"},
    {"busoff", "busoff:tool", "busoff:hand", ""},
    {"babble", "babble:arm", "babble:arm", ":0x000"},
    {"silent drive", "silent:arm.5", "silent:arm.5", ""},
    {"silent gripper / hand", "silent:tool.gripper", "silent:hand.hand", ""},
    {"silent F/T", "silent:tool.ft", "silent:tool.ft", ""},
    {"corrupt values (nan)", "corrupt:tool.gripper", "", ":nan"},
    {"corrupt values (range)", "corrupt:arm", "",
     ":range"},  // value corruption is not wired into explore runs
    {"estop", "estop", "estop", ""},
    {"reboot drive", "reboot:arm.5", "reboot:arm.5", ""},
    {"reboot gripper / hand", "reboot:tool.gripper", "reboot:hand", ""},
    {"controller lost on the arm bus", "silent:arm.firmware", "silent:arm.firmware", ""},
    {"vision lost", "vision-stale", "", ""},  // servo only
};

struct Family {
  const char* key;
  const char* scenario;
  bool hand;
};
constexpr Family kFamilies[] = {
    {"pick", "pick-box", false}, {"servo", "servo-calib-error", false}, {"explore", "explore-box", true}};

struct Args {
  std::vector<std::string> only, phases;
  std::string json_out, markdown_out, config, check;
  bool quiet = false;
};

// What one run gives, clean or faulted.
struct RunOutcome {
  std::string outcome;
  std::vector<std::pair<std::string, double>> reports;  // "name (device)", firmware time s
  double final_rise_m = 0.0;
  std::vector<std::pair<std::string, double>> phase_starts;  // phase key, virtual s
  double end_s = 0.0;
};

void add_phase(RunOutcome& o, const char* key, double t) {
  for (const auto& p : o.phase_starts) {
    if (p.first == key) return;  // the first entry only
  }
  o.phase_starts.push_back({key, t});
}

std::optional<std::pair<double, double>> phase_window(const RunOutcome& clean, const std::string& key) {
  for (std::size_t i = 0; i < clean.phase_starts.size(); ++i) {
    if (clean.phase_starts[i].first != key) continue;
    const double t0 = clean.phase_starts[i].second;
    const double t1 = i + 1 < clean.phase_starts.size() ? clean.phase_starts[i + 1].second : clean.end_s;
    return std::make_pair(t0, t1);
  }
  return std::nullopt;
}

RunOutcome run_grasp(const Family& f, const gk::fw::Params& base, const std::string& fault, bool servo) {
  gk::sim::Scenario scenario = gk::sim::load_scenario(f.scenario);
  gk::sim::HilOptions opt;
  opt.params = base;
  gk::tools::VisionFaults vision_faults;
  std::vector<std::string> reserved;
  if (!fault.empty()) {
    std::string error;
    const int v = gk::tools::parse_vision_fault(fault, vision_faults, error);
    if (v < 0 || (v == 0 && !gk::sim::add_fault(scenario, fault, opt.corruptions, reserved, error))) {
      throw std::invalid_argument(error);
    }
  }
  if (servo) {
    const std::string e = gk::tools::apply_servo_mode("on", false, scenario, opt.params);
    if (!e.empty()) throw std::invalid_argument(e);
  }
  gk::sim::HilSession session(scenario, opt);
  std::unique_ptr<gk::tools::VisionProducer> vision;
  if (servo) vision = gk::tools::attach_vision(session, vision_faults);
  const gk::sim::HilResult r = session.run();
  RunOutcome o;
  o.outcome = gk::sim::outcome_name(r);
  for (const auto& fr : r.faults)
    o.reports.push_back({fr.name + " (" + gk::sim::to_string(fr.device) + ")", fr.time_s});
  o.final_rise_m = r.final_rise_m;
  for (const auto& p : r.phases) {
    if (p.phase == gk::hal::SequencerPhase::kApproach && !servo) add_phase(o, "approach", p.time_s);
    if (p.phase == gk::hal::SequencerPhase::kServo) add_phase(o, "approach", p.time_s);
    if (p.phase == gk::hal::SequencerPhase::kClose) add_phase(o, "close", p.time_s);
    if (p.phase == gk::hal::SequencerPhase::kLift) add_phase(o, "lift", p.time_s);
    if (p.phase == gk::hal::SequencerPhase::kVerify) add_phase(o, "verify", p.time_s);
  }
  o.end_s = r.duration_s;
  return o;
}

RunOutcome run_explore(const Family& f, const gk::fw::Params& base, const std::string& fault) {
  gk::sim::Scenario scenario = gk::sim::load_scenario(f.scenario);
  if (!fault.empty()) {
    std::string error;
    std::vector<gk::sim::ValueCorruption> corruptions;
    std::vector<std::string> reserved;
    if (!gk::sim::add_fault(scenario, fault, corruptions, reserved, error))
      throw std::invalid_argument(error);
    if (!corruptions.empty())
      throw std::invalid_argument("fault '" + fault + "': value corruption is not wired into explore runs");
  }
  gk::explore::ExploreRunOptions o;
  o.params = base;
  o.kinematic_prior = true;
  o.steps = 600;
  o.step_s = 0.003;
  const gk::explore::ExploreRunResult r = gk::explore::run_exploration(scenario, o);
  RunOutcome out;
  out.outcome = r.outcome.result;
  for (const std::string& line : r.faults) {
    // "name (device) at T s"
    const std::size_t at = line.rfind(" at ");
    out.reports.push_back(
        {line.substr(0, at), at == std::string::npos ? 0.0 : std::atof(line.c_str() + at + 4)});
  }
  out.final_rise_m = r.outcome.success || r.outcome.lift_m >= kHeldRiseM ? r.outcome.lift_m : 0.0;
  for (const auto& c : r.status_changes) {
    if (c.phase == gk::hal::ExplorePhase::kApproach) add_phase(out, "approach", c.time_s);
    if (c.phase == gk::hal::ExplorePhase::kClose) add_phase(out, "close", c.time_s);
    if (c.phase == gk::hal::ExplorePhase::kLift) add_phase(out, "lift", c.time_s);
    if (c.phase == gk::hal::ExplorePhase::kHold) add_phase(out, "hold", c.time_s);
  }
  out.end_s = r.sim_s;
  return out;
}

RunOutcome run_case(const Family& f, const gk::fw::Params& params, const std::string& fault) {
  if (f.hand) return run_explore(f, params, fault);
  return run_grasp(f, params, fault, std::string(f.key) == "servo");
}

std::string fmt(double v, const char* spec) {
  char b[32];
  std::snprintf(b, sizeof b, spec, v);
  return b;
}

json case_json(const Family& f, const FaultRow& row, const std::string& phase, const std::string& spec,
               double t, const RunOutcome& clean, const RunOutcome& o) {
  json j;
  j["scenario"] = f.key;
  j["fault"] = row.kind;
  j["phase"] = phase;
  j["spec"] = spec;
  j["inject_s"] = std::round(t * 1e3) / 1e3;
  j["outcome"] = o.outcome;
  // Each report name once, in order of first appearance, with its count.
  std::vector<std::pair<std::string, int>> names;
  for (const auto& [name, time] : o.reports) {
    auto it = std::find_if(names.begin(), names.end(), [&](const auto& n) { return n.first == name; });
    if (it == names.end())
      names.push_back({name, 1});
    else
      ++it->second;
  }
  j["reports"] = json::array();
  for (const auto& [name, n] : names) j["reports"].push_back(n > 1 ? name + " x" + std::to_string(n) : name);
  double first = -1.0;
  for (const auto& [name, time] : o.reports) {
    if (time >= t - 1e-9 && (first < 0 || time < first)) first = time;
  }
  j["to_stop_s"] = first >= 0 ? json(std::round((first - t) * 1e3) / 1e3) : json(nullptr);
  j["final_rise_m"] = std::round(o.final_rise_m * 1e4) / 1e4;
  j["grip"] = phase == "lift" ? (o.final_rise_m >= kHeldRiseM ? "held" : "dropped") : "n/a";
  const bool reported = first >= 0;
  j["verdict"] = reported ? "reported" : (o.outcome == clean.outcome ? "tolerated" : "UNREPORTED");
  return j;
}

std::string markdown(const json& cases, const json& clean) {
  std::string md;
  md += "| scenario | fault | injected in | outcome | reported | to stop (s) | grip | verdict |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    if (c.contains("error")) {
      md += "| " + c["scenario"].get<std::string>() + " | " + c["fault"].get<std::string>() + " | " +
            c["phase"].get<std::string>() + " | not run: " + c["error"].get<std::string>() + " | | | | |\n";
      continue;
    }
    std::string reports;
    for (const auto& r : c["reports"]) reports += (reports.empty() ? "" : ", ") + r.get<std::string>();
    md += "| " + c["scenario"].get<std::string>() + " | `" + c["spec"].get<std::string>() + "` | " +
          c["phase"].get<std::string>() + " | " + c["outcome"].get<std::string>() + " | " +
          (reports.empty() ? "-" : reports) + " | " +
          (c["to_stop_s"].is_null() ? std::string("-") : fmt(c["to_stop_s"].get<double>(), "%.3f")) + " | " +
          c["grip"].get<std::string>() + " | " + c["verdict"].get<std::string>() + " |\n";
  }
  md += "\nClean runs: ";
  bool first = true;
  for (const auto& [k, v] : clean.items()) {
    md += (first ? "" : "; ") + k + " " + v["outcome"].get<std::string>();
    first = false;
  }
  md += ".\n";
  return md;
}

bool selected(const std::vector<std::string>& list, const std::string& v) {
  return list.empty() || std::find(list.begin(), list.end(), v) != list.end();
}

int run(const Args& a) {
  for (const std::string& s : a.only) {
    if (s != "pick" && s != "servo" && s != "explore") {
      std::fprintf(stderr, "bench_fault_matrix: --only %s: expected pick, servo or explore\n", s.c_str());
      return 2;
    }
  }
  for (const std::string& p : a.phases) {
    if (p != "approach" && p != "close" && p != "lift") {
      std::fprintf(stderr, "bench_fault_matrix: --phase %s: expected approach, close or lift\n", p.c_str());
      return 2;
    }
  }
  gk::fw::Params params;
  const std::string config = a.config.empty() ? gk::hal::config_path("firmware/sim-cell.json") : a.config;
  if (const gk::fw::LoadResult r = gk::fw::load_params_file(config.c_str(), params); !r.ok) {
    std::fprintf(stderr, "bench_fault_matrix: --config %s: %s\n", config.c_str(), r.message.data());
    return 2;
  }
  json reference;
  if (!a.check.empty()) {
    std::ifstream in(a.check);
    if (!in) {
      std::fprintf(stderr, "bench_fault_matrix: --check %s: cannot read\n", a.check.c_str());
      return 2;
    }
    try {
      reference = json::parse(in);
    } catch (const json::exception& e) {
      std::fprintf(stderr, "bench_fault_matrix: --check %s: %s\n", a.check.c_str(), e.what());
      return 2;
    }
  }
  json cases = json::array(), clean_runs = json::object();
  int failures = 0, differences = 0;
  for (const Family& f : kFamilies) {
    if (!selected(a.only, f.key)) continue;
    const RunOutcome clean = run_case(f, params, "");
    clean_runs[f.key] = {{"outcome", clean.outcome}, {"final_rise_m", clean.final_rise_m}};
    for (const auto& [k, t] : clean.phase_starts) clean_runs[f.key]["phases"][k] = t;
    if (!a.quiet) std::printf("%s clean: %s\n", f.key, clean.outcome.c_str());
    for (const char* phase : kPhases) {
      if (!selected(a.phases, phase)) continue;
      const auto window = phase_window(clean, phase);
      for (const FaultRow& row : kFaults) {
        const std::string target = f.hand ? row.hand_cell : row.gripper_cell;
        if (target.empty()) continue;
        if (std::string(row.kind) == "vision lost" && std::string(f.key) != "servo") continue;
        json c;
        if (!window) {
          c = {{"scenario", f.key},
               {"fault", row.kind},
               {"phase", phase},
               {"error", "the clean run has no such phase"}};
          ++failures;
        } else {
          const double t = window->first + kPhaseFraction * (window->second - window->first);
          const std::string spec = target + "@" + fmt(t, "%.3f") + row.param;
          try {
            c = case_json(f, row, phase, spec, std::stod(fmt(t, "%.3f")), clean, run_case(f, params, spec));
          } catch (const std::exception& e) {
            c = {{"scenario", f.key},
                 {"fault", row.kind},
                 {"phase", phase},
                 {"spec", spec},
                 {"error", e.what()}};
            ++failures;
          }
        }
        if (!a.quiet) {
          std::printf(
              "%-7s %-8s %-32s %s\n", f.key, phase, c.value("spec", std::string(row.kind)).c_str(),
              c.contains("error")
                  ? ("error: " + c["error"].get<std::string>()).c_str()
                  : (c["outcome"].get<std::string>() + ", " + c["verdict"].get<std::string>()).c_str());
          std::fflush(stdout);
        }
        if (!reference.is_null()) {
          bool found = false;
          for (const auto& ref : reference["cases"]) {
            if (ref["scenario"] == c["scenario"] && ref["fault"] == c["fault"] &&
                ref["phase"] == c["phase"]) {
              found = true;
              if (ref != c) {
                ++differences;
                std::fprintf(stderr,
                             "bench_fault_matrix: %s / %s / %s differs from %s:\n  now %s\n  ref %s\n", f.key,
                             row.kind, phase, a.check.c_str(), c.dump().c_str(), ref.dump().c_str());
              }
            }
          }
          if (!found) {
            ++differences;
            std::fprintf(stderr, "bench_fault_matrix: %s / %s / %s is not in %s\n", f.key, row.kind, phase,
                         a.check.c_str());
          }
        }
        cases.push_back(c);
      }
    }
  }
  json out = {{"clean", clean_runs}, {"cases", cases}};
  int unreported = 0;
  for (const auto& c : cases) unreported += c.value("verdict", std::string()) == "UNREPORTED";
  out["unreported"] = unreported;
  if (!a.json_out.empty()) {
    std::ofstream f(a.json_out);
    f << out.dump(2) << "\n";
    if (!f) {
      std::fprintf(stderr, "bench_fault_matrix: cannot write %s\n", a.json_out.c_str());
      return 1;
    }
  }
  const std::string md = markdown(cases, clean_runs);
  if (!a.markdown_out.empty()) {
    std::ofstream f(a.markdown_out);
    f << "# Fault matrix\n\nGenerated by `bench_fault_matrix` (tools/bench/bench_fault_matrix.cpp): every "
         "fault kind "
         "injected 40 % into the approach, the close and the lift of three lockstep scenarios, with the "
         "firmware in "
         "the loop. Columns and verdicts are described in docs/hil.md (Fault matrix).\n\n"
      << md;
    if (!f) {
      std::fprintf(stderr, "bench_fault_matrix: cannot write %s\n", a.markdown_out.c_str());
      return 1;
    }
  }
  if (!a.quiet)
    std::printf("\n%s\n%zu cases, %d unreported, %d not run\n", md.c_str(), cases.size(), unreported,
                failures);
  if (differences > 0)
    std::fprintf(stderr, "bench_fault_matrix: %d case(s) differ from %s\n", differences, a.check.c_str());
  return differences > 0 || failures > 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"bench_fault_matrix: every fault kind x pick/servo/explore x approach/close/lift, lockstep"};
  app.add_option("--only", a.only, "scenario family: pick, servo, explore (repeatable; default all)");
  app.add_option("--phase", a.phases, "injection phase: approach, close, lift (repeatable; default all)");
  app.add_option("--json", a.json_out, "write every case as JSON");
  app.add_option("--markdown", a.markdown_out, "write the table as a markdown page");
  app.add_option("--config", a.config, "firmware parameters (default: config/firmware/sim-cell.json)");
  app.add_option("--check", a.check,
                 "compare every case run with this reference JSON (exit 1 on a difference)");
  app.add_flag("-q,--quiet", a.quiet, "no progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return run(a);
}
