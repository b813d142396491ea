#pragma once
// Test helpers for the plant: sim/plant/nominal_arm.hpp's nominal UR5 kinematics and joint moves under the
// test namespace.

#include "sim/plant/nominal_arm.hpp"

namespace gk::sim::test {

using nominal::dh_forward;
using nominal::dh_inverse;
using nominal::Joints;
using nominal::move_arm;
using nominal::tool_down;

}  // namespace gk::sim::test
