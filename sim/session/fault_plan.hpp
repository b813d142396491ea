#pragma once
// Every fault a lockstep run accepts, through one entry point: bus and device faults (scenario.hpp),
// value corruption (hil_session.hpp) and vision faults (vision_faults.hpp), all in the one grammar of
// sim/lockstep/fault_spec.hpp and with its one error style ("fault 'SPEC': WHY").
// gripkit run, the fault-matrix bench and the tests build their runs from it. Not real-time code.

#include <string>
#include <vector>

#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/session/vision_faults.hpp"

namespace gk::sim {

// Where each accepted fault goes.
struct FaultPlan {
  std::vector<ValueCorruption> corruptions;  // for HilOptions::corruptions
  VisionFaults vision;                       // for the vision host task (attach_vision)
  std::vector<std::string> reserved;         // accepted with no effect in this run
};

// Adds `spec`: vision-* to plan.vision, corrupt:...:nan|range to plan.corruptions, bus and device faults
// to scenario.faults (a PARAM in seconds may carry a unit suffix, 5ms). False with `error` for a bad spec.
bool add_fault(Scenario& scenario, FaultPlan& plan, const std::string& spec, std::string& error);

// Every kind with syntax and help, in --list-faults order: bus and device faults, value corruption, then
// the vision faults.
const std::vector<FaultKindInfo>& all_fault_kinds();

}  // namespace gk::sim
