#include "sim/session/vision_faults.hpp"

#include "sim/lockstep/fault_spec.hpp"

namespace gk::sim {

const std::vector<VisionFaultKind>& vision_fault_kinds() {
  static const std::vector<VisionFaultKind> k = {
      {"vision-drop", "vision-drop:P", "the vision host loses each stereo frame with probability P (0..1)"},
      {"vision-latency", "vision-latency:S",
       "every VisionMeasurement reaches the host link S s after capture"},
      {"vision-occlude", "vision-occlude@T[:S]",
       "the wrist markers are hidden from T (for S s): no measurements"},
      {"vision-stale", "vision-stale@T[:S]", "same as vision-occlude: vision goes stale from T (for S s)"},
  };
  return k;
}

int parse_vision_fault(const std::string& spec, VisionFaults& f, std::string& error) {
  if (spec.rfind("vision-", 0) != 0) return 0;
  auto bad = [&](const std::string& why) {
    error = fault_error(spec, why);
    return -1;
  };
  const FaultSpecParts p = split_fault_spec(spec);
  // Whole-run kinds: KIND:PARAM.
  const bool whole_run = !p.has_time && p.has_param;
  if (p.kind == "vision-drop" && whole_run) {
    double v = 0.0;
    if (!parse_fault_number(p.param, v) || v < 0.0 || v > 1.0)
      return bad("expected vision-drop:P with P in [0, 1]");
    f.drop_probability = v;
  } else if (p.kind == "vision-latency" && whole_run) {
    double s = 0.0;
    if (!parse_fault_number(p.param, s) || s < 0.0 || s > 10.0)
      return bad("expected vision-latency:S with S in [0, 10] s");
    f.latency_s = s;
  } else if ((p.kind == "vision-occlude" || p.kind == "vision-stale") && p.has_time && !p.has_target) {
    // Timed kinds: KIND@T[:S] (one instant T, S a duration).
    double t = 0.0, d = std::numeric_limits<double>::infinity();
    if (!parse_fault_number(p.times, t) || t < 0.0 || t > kMaxFaultTimeS) {
      return bad("expected KIND@T[:S] with T in [0, 1e6] s");
    }
    if (p.has_param && (!parse_fault_number(p.param, d) || d <= 0.0 || d > kMaxFaultTimeS)) {
      return bad("expected KIND@T[:S] with S in (0, 1e6] s");
    }
    f.occlude_from_s = t;
    f.occlude_for_s = d;
  } else {
    return bad(
        "unknown vision fault (vision-drop:P, vision-latency:S, vision-occlude@T[:S], vision-stale@T[:S])");
  }
  f.specs.push_back(spec);
  return 1;
}

}  // namespace gk::sim
