#pragma once
// The affordance the planner and execution tests grasp: a 60 mm wide box face pair seen from above, the
// fingers on the face at x = -width / 2, the thumb on x = +width / 2 of the centre (0.49, 0.09, 0.04) m +
// `offset`, the approach straight down, a 0.1 m lift.

#include "firmware/control/affordance.hpp"

namespace gk::fw::testing {

inline Affordance box_pair(double width = 0.06, const Vec3& offset = Vec3::Zero()) {
  Affordance a;
  const Vec3 c = Vec3(0.49, 0.09, 0.04) + offset;
  a.target_m = {c + Vec3(-width / 2, -0.03, 0.0), c + Vec3(-width / 2, 0.0, 0.0),
                c + Vec3(-width / 2, 0.03, 0.0), c + Vec3(width / 2, 0.0, 0.0)};
  a.used = {true, true, true, true};
  a.approach = Vec3(0.0, 0.0, -1.0);
  a.lift_height_m = 0.1;
  return a;
}

}  // namespace gk::fw::testing
