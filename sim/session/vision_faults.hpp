#pragma once
// Vision faults of a lockstep run (the vision host task in sim/scenarios/vision acts on them), in the one
// fault grammar (sim/lockstep/fault_spec.hpp):
//   vision-drop:P          each stereo frame lost with probability P in [0, 1]
//   vision-latency:S       every VisionMeasurement reaches the host link S s (0..10) after capture
//   vision-occlude@T[:S]   the wrist markers hidden from T (for S s); vision-stale@T[:S] is the same
// Not real-time code.

#include <limits>
#include <string>
#include <vector>

#include "sim/lockstep/hil_session.hpp"

namespace gk::sim {

struct VisionFaults {
  double drop_probability = 0.0;  // vision-drop:P
  double latency_s = 0.0;         // vision-latency:S
  double occlude_from_s =
      std::numeric_limits<double>::infinity();  // vision-occlude@T[:S], vision-stale@T[:S]
  double occlude_for_s = std::numeric_limits<double>::infinity();
  std::vector<std::string> specs;  // as written
};

// The vision kinds with syntax and help (for --list-faults).
using VisionFaultKind = FaultKindInfo;
const std::vector<VisionFaultKind>& vision_fault_kinds();

// 0: `spec` is not a vision fault (KIND not vision-*); 1: parsed into `faults`; -1: a malformed vision
// fault (`error`: "fault 'SPEC': WHY").
int parse_vision_fault(const std::string& spec, VisionFaults& faults, std::string& error);

}  // namespace gk::sim
