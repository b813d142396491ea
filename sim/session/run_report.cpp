#include "sim/session/run_report.hpp"

#include <cstdio>

#include "host/link/vocabulary.hpp"

namespace gk::sim {
namespace {

using json = nlohmann::json;

std::string hex_digest(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

std::string hex_code(std::uint32_t code) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X", code);
  return b;
}

std::string fault_line(const HilFault& f) {
  char at[48];
  std::snprintf(at, sizeof at, "%.3f s", f.time_s);
  return f.name + " (" + host::link::to_string(f.device) + ") at " + at;
}

json faults_json(const std::vector<HilFault>& faults, DeviceErrorForm form) {
  json out = json::array();
  for (const HilFault& f : faults) {
    out.push_back({{"code", hex_code(f.code)},
                   {"name", f.name},
                   {"device", host::link::to_string(f.device)},
                   {"detail", f.detail},
                   {"device_error",
                    form == DeviceErrorForm::kHex ? json(hex_code(f.device_error)) : json(f.device_error)},
                   {"time_s", f.time_s}});
  }
  return out;
}

json phases_json(const std::vector<HilPhase>& phases) {
  json out = json::array();
  for (const HilPhase& p : phases)
    out.push_back({{"time_s", p.time_s}, {"phase", host::link::to_string(p.phase)}});
  return out;
}

json timing_section_json(const RunTiming& t) {
  return {{"sim_s", t.sim_s},
          {"wall_s", t.wall_s},
          {"real_time_factor", t.real_time_factor},
          {"firmware_ticks", t.firmware_ticks}};
}

void write_run_report(const RunReport& r, json& j) {
  j["scenario"] = r.scenario;
  if (r.scenario_file) j["scenario_file"] = *r.scenario_file;
  if (r.seed) j["seed"] = *r.seed;
  if (r.outcome) {
    j["outcome"] = *r.outcome;
    j["reason"] = r.reason;
  }
  if (r.faults) j["faults"] = faults_json(*r.faults);
  if (r.phases) j["phases"] = phases_json(*r.phases);
  if (r.timing) {
    j["duration_s"] = r.timing->sim_s;
    j["ticks"] = r.timing->ticks;
    j["firmware_ticks"] = r.timing->firmware_ticks;
    j["wall_s"] = r.timing->wall_s;
    j["real_time_factor"] = r.timing->real_time_factor;
    j["plant_wall_s"] = r.timing->plant_wall_s;
  }
  if (r.buses) {
    j["bus_logs"] = json::object();
    j["buses"] = json::array();
    for (const HilBus& b : *r.buses) {
      if (!b.log_path.empty()) j["bus_logs"][b.name] = b.log_path;
      j["buses"].push_back({{"name", b.name},
                            {"digest", hex_digest(b.digest)},
                            {"lines", b.lines},
                            {"frames", b.frames},
                            {"load", b.load}});
    }
  }
  if (r.fault_specs) {
    j["injected_faults"] = r.fault_specs->injected;
    j["reserved_faults"] = r.fault_specs->reserved;
    j["corrupted_frames"] = r.fault_specs->corrupted_frames;
  }
  if (r.allocations) {
    j["heap_allocations_after_configure"] = r.allocations->in_firmware_ticks;
    if (!r.allocations->method.empty()) j["allocation_counting"] = r.allocations->method;
  }
  if (r.plant_fault) j["plant_fault"] = *r.plant_fault;
  if (r.warnings) j["warnings"] = *r.warnings;
}

RunReport run_report_of(const HilSession& session, const HilResult& result) {
  RunReport r;
  r.scenario = session.scenario().name;
  r.seed = session.sim().seed();
  r.outcome = outcome_name(result);
  r.reason = result.finished ? result.reason_name : "none";
  r.faults = result.faults;
  r.phases = result.phases;
  r.timing = RunTiming{result.duration_s,   result.wall_s, result.real_time_factor,
                       result.plant_wall_s, result.ticks,  session.loop().firmware_ticks()};
  r.buses = result.buses;
  r.plant_fault = session.sim().plant_faulted() ? session.sim().plant_fault() : "";
  r.warnings = session.sim().warnings();
  return r;
}

}  // namespace gk::sim
