#include "sim/session/fault_plan.hpp"

namespace gk::sim {

bool add_fault(Scenario& scenario, FaultPlan& plan, const std::string& spec, std::string& error) {
  const int v = parse_vision_fault(spec, plan.vision, error);
  if (v != 0) return v > 0;
  return add_fault(scenario, spec, plan.corruptions, plan.reserved, error);
}

const std::vector<FaultKindInfo>& all_fault_kinds() {
  static const std::vector<FaultKindInfo> kinds = [] {
    std::vector<FaultKindInfo> k;
    // vision-stale is listed once, with the vision kinds (it is one of them when a camera runs).
    for (const FaultKindInfo& f : fault_kinds()) {
      if (std::string(f.name) != "vision-stale") k.push_back(f);
    }
    for (const FaultKindInfo& f : vision_fault_kinds()) k.push_back(f);
    return k;
  }();
  return kinds;
}

}  // namespace gk::sim
