#pragma once
// The one grammar of fault specs, shared by every fault parser (bus and device faults in scenario.hpp,
// value corruption in hil_session.hpp, vision faults in sim/session/vision_faults.hpp):
//
//   KIND[:TARGET]@START[-STOP][:PARAM]     timed faults (times in seconds of virtual time)
//   KIND:PARAM                             whole-run faults (vision-drop:P, vision-latency:S)
//
// Every parser reports a bad spec in one style, fault_error(): "fault 'SPEC': WHY" (one line).
// Pure string functions; not real-time code.

#include <string>
#include <string_view>

namespace gk::sim {

// Fault times and durations are at most this many seconds (the longest scenario duration_s).
inline constexpr double kMaxFaultTimeS = 1e6;
inline constexpr const char* kMaxFaultTimeText = "1e6";

// A spec cut along the grammar. For a timed spec (has_time): kind and target from before the '@',
// times = START[-STOP], param after the first ':' behind the '@'. Without '@': kind before the first
// ':', param after it.
struct FaultSpecParts {
  std::string kind, target, times, param;
  bool has_target = false;  // a ':' before the '@' (target may still be empty)
  bool has_time = false;    // an '@'
  bool has_param = false;   // a ':' after the '@' (or after the kind without '@'; param may be empty)
};
FaultSpecParts split_fault_spec(std::string_view text);

// A finite decimal number spanning all of `s` (strtod syntax, no overflow). False otherwise.
bool parse_fault_number(std::string_view s, double& out);

// START[-STOP] (the '-' that is not an exponent's sign separates them). stop is -1 without STOP.
enum class FaultTimesError { kNone, kBadStart, kStartBeyond, kBadStop, kStopBeyond };
FaultTimesError parse_fault_times(std::string_view times, double& start, double& stop);

// A PARAM in seconds that may carry a unit suffix: "5ms" -> 0.005, "2s" -> 2; text without a suffix is
// returned unchanged (the caller parses it).
std::string fault_param_seconds(const std::string& param);

// "fault 'SPEC': WHY".
std::string fault_error(std::string_view spec, std::string_view why);

}  // namespace gk::sim
