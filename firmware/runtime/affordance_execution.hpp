#pragma once
// Execution of a grasp affordance (ExploreCommand kExecute) for the HandModule: the phases kApproach,
// kClose, kLift and kHold as fingertip/TCP velocity overrides of the potential-field controller's step
// (docs/tactile-exploration.md "Execution").
//
//   approach  first the used fingertips pre-shape relative to the palm (preshape_offset_m outside their
//             targets, away from the targets' centroid; at most 1.5 s), then the hand travels rigid until
//             the used fingertips' centroid is approach_clearance_m back along the approach from the
//             targets' centroid (TCP by a P law, speed limited).
//   close     used fingertips towards squeeze_depth_m inside their targets at close_speed_m_s; each stops
//             advancing (keeps a light push) once in contact; every used tip in contact for 0.2 s -> lift.
//   lift      all RCPs up at lift_speed_m_s (the arm part through the arm stream) to lift_height_m.
//   hold      outcome kHeld after hold_time_s with every used tip in contact; kLost when one loses contact
//             during lift or hold; kFailed with the step's timeout reason. Unused fingers move with the palm.
//
// The HandModule owns one AffordanceExecution, keeps the phase, the status and the contact debounce, and
// applies the returned ExecutionTransition (finish, then enter).
// Units: m, s, base frame. Real-time: start() and step() are allocation-free, no clock reads, O(fingers);
// called at the hand rate (333 Hz) while the phase is an execution phase.

#include <array>

#include "firmware/control/vmc.hpp"
#include "firmware/runtime/params.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

// What the HandModule does after an execution step: report (finish) and/or change phase (enter).
struct ExecutionTransition {
  bool finish = false;
  hal::ExploreOutcome outcome = hal::ExploreOutcome::kNone;
  hal::ExploreReason reason = hal::ExploreReason::kNone;
  bool change_phase = false;
  hal::ExplorePhase phase = hal::ExplorePhase::kIdle;
};

class AffordanceExecution {
 public:
  void configure(const ExploreParams& params);

  // Checks and arms an affordance. `x`: RCP positions now (fingertips 0..3, TCP 4), base frame.
  // kNone when armed (the caller enters kApproach), else the rejection reason (nothing changes).
  hal::ExploreReason start(const hal::AffordanceSpec& affordance, const std::array<Vec3, kRcpCount>& x);

  // One hand tick in `phase` (kApproach, kClose, kLift or kHold), `elapsed_s` since the phase began.
  // `x`: RCP positions of the last tick; `in_contact`: debounced fingertip contact; `last`: the last
  // controller output (null on the first tick). Fills the velocity overrides of `o` (run_field false).
  ExecutionTransition step(hal::ExplorePhase phase, TimeNs now_ns, double elapsed_s,
                           const std::array<Vec3, kRcpCount>& x, const std::array<bool, kHandFingers>& in_contact,
                           const PotentialFieldControllerOutputs* last, ControllerStepOptions& o);

  // TCP rise since the start of the lift (0 before).
  double lift_height_m() const { return lift_height_m_; }
  const hal::AffordanceSpec& affordance() const { return affordance_; }

 private:
  ExploreParams params_{};
  hal::AffordanceSpec affordance_{};
  Vec3 grasp_centre_m_ = Vec3::Zero();
  Vec3 tcp_goal_m_ = Vec3::Zero();
  std::array<Vec3, kHandFingers> preshape_m_ = zero_array<Vec3, kHandFingers>();
  std::array<Vec3, kHandFingers> close_goal_m_ = zero_array<Vec3, kHandFingers>();
  double lift_z0_m_ = 0.0;
  double lift_height_m_ = 0.0;
  bool preshaped_ = false;
  bool held_ = false;  // kHeld reported
  TimeNs held_since_ns_ = -1;
  TimeNs all_touch_since_ns_ = -1;
};

}  // namespace gk::fw
