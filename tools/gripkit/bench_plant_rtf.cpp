// gripkit bench plant: real-time factor of the scenarios at their 1 ms step, in lockstep with the
// firmware and the grasp (the plant does the contact work of a real run). RTF = virtual time / wall time,
// for the plant's step alone and for the whole lockstep step (buses, devices, firmware, host), and the
// same against the thread's CPU time, which other processes on a shared machine do not inflate.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "tools/gripkit/bench_commands.hpp"
#include "tools/gripkit/bench_machine.hpp"
#include "tools/gripkit/bench_replay.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools::bench {

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double r2(double v) {
  return std::round(v * 100.0) / 100.0;
}

}  // namespace

void run_bench_plant(const PlantOptions& o) {
  if (!(o.duration_s > 0 && o.duration_s <= 3600))
    throw UsageError("bench plant: --duration-s must be in (0, 3600]");
  nlohmann::json out;
  out["benchmark"] = "plant";
  out["machine"] = machine_description();
  out["load_before"] = load_snapshot();
  nlohmann::json rows = nlohmann::json::array();
  for (const std::string& name : o.scenarios) {
    sim::Scenario scenario;
    try {
      scenario = sim::load_scenario(name);
    } catch (const sim::ScenarioError& e) {
      throw UsageError(std::string("bench plant: ") + e.what());
    }
    sim::HilOptions opt;
    opt.params = load_firmware_params(o.config);
    opt.duration_s = o.duration_s;
    opt.stop_at_outcome = false;
    std::unique_ptr<sim::HilSession> session;
    try {
      session = std::make_unique<sim::HilSession>(scenario, opt);
    } catch (const std::exception& e) {
      throw Failure(std::string("bench plant: ") + name + ": " + e.what());
    }
    if (!o.quiet) std::fprintf(stderr, "bench plant: %s, %.1f s virtual...\n", name.c_str(), o.duration_s);
    const double cpu0 = thread_cpu_s();
    const sim::HilResult r = session->run();
    const double cpu = thread_cpu_s() - cpu0;
    const sim::SimulatorStats& st = session->sim().stats();
    const double plant_share = st.wall_s > 0 ? st.plant_wall_s / st.wall_s : 0.0;
    nlohmann::json row = {
        {"scenario", scenario.name},
        {"tool", session->firmware().params().hand.enabled ? "hand" : "gripper"},
        {"step_ms", scenario.tick_s * 1e3},
        {"integrator", sim::to_string(scenario.plant.integrator.kind)},
        {"integrator_accuracy", scenario.plant.integrator.accuracy},
        {"virtual_s", r2(st.sim_s)},
        {"ticks", st.ticks},
        {"grasp_outcome", sim::outcome_name(r)},
        {"wall_s", r2(st.wall_s)},
        {"plant_wall_s", r2(st.plant_wall_s)},
        {"cpu_s", r2(cpu)},
        {"rtf_plant", r2(st.plant_wall_s > 0 ? st.sim_s / st.plant_wall_s : 0.0)},
        {"rtf_lockstep", r2(st.real_time_factor())},
        {"rtf_lockstep_cpu", r2(cpu > 0 ? st.sim_s / cpu : 0.0)},
        {"rtf_plant_cpu_estimate", r2(cpu > 0 && plant_share > 0 ? st.sim_s / (cpu * plant_share) : 0.0)},
        {"plant_share_of_step", r2(plant_share)}};
    rows.push_back(row);
    if (!o.quiet) {
      std::fprintf(stderr, "bench plant: %s: rtf plant %.2f, lockstep %.2f (cpu %.2f), grasp %s\n",
                   name.c_str(), row["rtf_plant"].get<double>(), row["rtf_lockstep"].get<double>(),
                   row["rtf_lockstep_cpu"].get<double>(), row["grasp_outcome"].get<std::string>().c_str());
    }
  }
  out["scenarios"] = rows;
  out["load_after"] = load_snapshot();
  write_output(o.json_out, out.dump(2) + "\n");
}

}  // namespace gk::tools::bench
