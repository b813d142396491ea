#pragma once
// The run report: the part of the JSON every lockstep run writes, whatever its session, written by one
// function (write_run_report); each session adds its own section next to it (gripkit run's grasp section:
// sim/scenarios/grasp/grasp_run.hpp; the exploration's: explore_report.hpp; the demo's per-object report).
// A field left empty is not written, so each session's report keeps exactly its keys:
//   scenario, scenario_file, seed
//   outcome, reason
//   faults           [{code "0x%04X", name, device, detail, device_error "0x%04X", time_s}] (FaultReports)
//   phases           [{time_s, phase}]                   (sequencer phases the host saw)
//   duration_s, ticks, firmware_ticks, wall_s, real_time_factor, plant_wall_s
//   bus_logs {BUS: path}, buses [{name, digest (16 hex digits), lines, frames, load}]
//   injected_faults, reserved_faults, corrupted_frames   (the run's fault specs)
//   heap_allocations_after_configure, allocation_counting (allocations inside firmware ticks)
//   plant_fault, warnings
// Units: s, as the keys say. Not real-time code.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sim/lockstep/grasp_script.hpp"
#include "sim/lockstep/hil_session.hpp"

namespace gk::sim {

struct RunTiming {
  double sim_s = 0.0;  // virtual time run ("duration_s" in the run report)
  double wall_s = 0.0;
  double real_time_factor = 0.0;
  double plant_wall_s = 0.0;  // wall time inside the plant's steps
  std::uint64_t ticks = 0;    // simulator ticks
  std::uint64_t firmware_ticks = 0;
};

struct RunFaultSpecs {
  std::vector<std::string> injected;  // as given
  std::vector<std::string> reserved;  // accepted with no effect
  std::uint64_t corrupted_frames = 0;
};

struct RunAllocations {
  std::uint64_t in_firmware_ticks = 0;  // heap allocations counted inside every Firmware::tick
  std::string method;                   // how they were counted; empty: not written
};

struct RunReport {
  std::string scenario;
  std::optional<std::string> scenario_file;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> outcome;
  std::string reason;  // written with the outcome
  std::optional<std::vector<HilFault>> faults;
  std::optional<std::vector<HilPhase>> phases;
  std::optional<RunTiming> timing;
  std::optional<std::vector<HilBus>> buses;
  std::optional<RunFaultSpecs> fault_specs;
  std::optional<RunAllocations> allocations;
  std::optional<std::string> plant_fault;  // "" when the plant did not fail
  std::optional<std::vector<std::string>> warnings;
};

// Writes the fields of `r` that are set into `j` (an object), at the keys above.
void write_run_report(const RunReport& r, nlohmann::json& j);

// A grasp run's report: scenario, seed, outcome, faults, phases, timing, buses, plant fault and warnings
// of `session` after `result` (scenario_file, fault specs and allocations are the caller's).
RunReport run_report_of(const HilSession& session, const HilResult& result);

// The pieces, for a session's own section:
enum class DeviceErrorForm : std::uint8_t { kHex, kNumber };
nlohmann::json faults_json(const std::vector<HilFault>& faults, DeviceErrorForm form = DeviceErrorForm::kHex);
nlohmann::json phases_json(const std::vector<HilPhase>& phases);
// {sim_s, wall_s, real_time_factor, firmware_ticks}
nlohmann::json timing_section_json(const RunTiming& t);
// "0x%04X" (fault and device error codes)
std::string hex_code(std::uint32_t code);
// A fault in one line: "NAME (DEVICE) at T.TTT s"
std::string fault_line(const HilFault& f);

}  // namespace gk::sim
