#pragma once
// Test helper: the ScenarioError message parse_scenario gives for `json` (file name "x.json"), or "" when
// it parses.
#include <string>

#include "sim/lockstep/scenario.hpp"

namespace gk::sim::test {

inline std::string error_of(const std::string& json) {
  try {
    parse_scenario(json, "x.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace gk::sim::test
