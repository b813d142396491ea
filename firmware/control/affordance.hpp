#pragma once
// A grasp affordance for the Allegro hand as the planner and the execution see it: one contact point per
// fingertip, the approach direction and the lift height, plus why a plan or an execution stopped.
// Plain values, base frame, m. The runtime converts the host's ExploreCommand affordance into this.

#include <array>
#include <cstdint>

#include "firmware/control/hand_kinematics.hpp"
#include "firmware/control/math_types.hpp"
#include "firmware/control/potential_field.hpp"  // zero_array

namespace gk::fw {

// Finger order: 0 index, 1 middle, 2 ring, 3 thumb (kThumb).
struct Affordance {
  std::array<Vec3, kHandFingers> target_m = zero_array<Vec3, kHandFingers>();  // contact points, base
  std::array<bool, kHandFingers> used{};  // false: the finger stays out of the grasp
  Vec3 approach = Vec3(0.0, 0.0, -1.0);   // direction the TCP moves in on the approach, base
  double lift_height_m = 0.0;             // rise of the TCP after closing
};

// Why an affordance was refused or its execution failed.
enum class AffordanceReason : std::uint8_t {
  kNone = 0,
  kNotConfigured,           // the execution has no hand kinematics
  kNoFingerAssigned,        // no used finger
  kTargetOutsideWorkspace,  // a used target outside the workspace
  kInvalidInput,            // non-finite targets or approach, or a zero approach
  kTargetUnreachable,       // the thumb or every other used finger cannot reach its target
  kApproachTimeout,         // an approach stage took longer than its timeout
  kCloseTimeout,            // not every used fingertip touched within the close timeout
  kLiftFailed,              // no arm to lift with, or the lift took longer than its timeout
};

}  // namespace gk::fw
