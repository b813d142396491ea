#include "sim/lockstep/fault_spec.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace gk::sim {

FaultSpecParts split_fault_spec(std::string_view text) {
  FaultSpecParts p;
  const std::size_t at = text.find('@');
  p.has_time = at != std::string_view::npos;
  const std::string_view head = p.has_time ? text.substr(0, at) : text;
  const std::size_t colon = head.find(':');
  p.kind = std::string(head.substr(0, colon));
  if (!p.has_time) {
    p.has_param = colon != std::string_view::npos;
    if (p.has_param) p.param = std::string(head.substr(colon + 1));
    return p;
  }
  p.has_target = colon != std::string_view::npos;
  if (p.has_target) p.target = std::string(head.substr(colon + 1));
  const std::string_view tail = text.substr(at + 1);
  const std::size_t pcolon = tail.find(':');
  p.has_param = pcolon != std::string_view::npos;
  if (p.has_param) p.param = std::string(tail.substr(pcolon + 1));
  p.times = std::string(tail.substr(0, pcolon));
  return p;
}

bool parse_fault_number(std::string_view s, double& out) {
  if (s.empty()) return false;
  const std::string str(s);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(str.c_str(), &end);
  if (errno != 0 || end != str.c_str() + str.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

FaultTimesError parse_fault_times(std::string_view times, double& start, double& stop) {
  std::size_t dash = std::string_view::npos;  // START-STOP separator (not the sign of an exponent)
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (times[i] == '-' && times[i - 1] != 'e' && times[i - 1] != 'E') {
      dash = i;
      break;
    }
  }
  stop = -1.0;
  if (!parse_fault_number(times.substr(0, dash), start) || start < 0.0) return FaultTimesError::kBadStart;
  if (start > kMaxFaultTimeS) return FaultTimesError::kStartBeyond;
  if (dash == std::string_view::npos) return FaultTimesError::kNone;
  if (!parse_fault_number(times.substr(dash + 1), stop) || stop <= start) return FaultTimesError::kBadStop;
  if (stop > kMaxFaultTimeS) return FaultTimesError::kStopBeyond;
  return FaultTimesError::kNone;
}

std::string fault_param_seconds(const std::string& v) {
  auto strip = [&](std::size_t n, double scale) -> std::string {
    const std::string num = v.substr(0, v.size() - n);
    char* end = nullptr;
    const double d = std::strtod(num.c_str(), &end);
    if (num.empty() || *end != '\0') return v;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", d * scale);
    return buf;
  };
  if (v.size() > 2 && v.compare(v.size() - 2, 2, "ms") == 0) return strip(2, 1e-3);
  if (v.size() > 1 && v.back() == 's') return strip(1, 1.0);
  return v;
}

std::string fault_error(std::string_view spec, std::string_view why) {
  return "fault '" + std::string(spec) + "': " + std::string(why);
}

}  // namespace gk::sim
