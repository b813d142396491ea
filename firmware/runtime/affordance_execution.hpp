#pragma once
// Execution of a grasp affordance (ExploreCommand kExecute) for the HandModule: the phases kApproach,
// kClose, kLift and kHold as fingertip/TCP/palm-rotation velocity overrides of the potential-field
// controller's step, plus a grip torque the module adds to the hand torques
// (docs/tactile-exploration.md "Execution").
//
// start()   with the thumb and a single finger, the other two fingers join on that finger's face, 30 mm
//           either side across the approach (dropped by the plan or the close when they cannot touch);
//           checks the affordance and begins the plan (firmware/runtime/affordance_plan.hpp
//           AffordancePlanner: palm orientation (thumb opposition: palm x = approach, palm z = grasp axis
//           thumb -> fingers), palm position from per-finger IK, fingers that cannot reach their targets
//           dropped); cheap (no IK). Rejects what the checks find (invalid input, no finger, workspace).
//   approach  six stages, each within approach_timeout_s:
//             rise    (only with a shape recorded by set_start_shape(), explore.reshape_speed_rad_s > 0)
//                     the TCP goes straight up by explore.reshape_rise_m (not above the workspace top),
//                     the fingertips rigid with the palm: a tip resting on the object after exploration
//                     comes free;
//             reshape the hand joints' PD reference moves to the recorded shape (P law, each joint
//                     <= reshape_speed_rad_s) with the TCP held; done when every joint is within
//                     reshape_tolerance_rad of it, or 1 s after the reference got there (load error);
//                     then the plan starts again from the fingertips as they are now;
//             plan    the hand holds still while the palm search runs kPlanCandidatesPerTick candidates
//                     per tick (~0.1-0.3 ms a tick, ~16 ticks); kFailed kTargetUnreachable when the thumb
//                     or every other finger is dropped;
//             clear   the TCP goes to the clear point (approach_standoff_m + kClearM back along the
//                     approach from the grasp pose) in its start shape, never down: straight up while
//                     below the clear point, else across at the present height;
//             orient  the palm turns to the grasp orientation (P law, <= 1 rad/s) and the fingertips take
//                     their open goals (opening outside their targets, palm frame); the TCP goes down to
//                     the clear point once turned within 0.2 rad;
//             descend the hand travels rigid along the approach to the grasp pose; close when the
//                     tips are at their open goals, or 2 s after the TCP got there (a stuck tip).
//             Timeout -> kFailed kApproachTimeout (approach_stage() says where it stopped).
//   close     used fingertips towards their squeeze goals (palm frame) at close_speed_m_s; a tip in contact
//             stops advancing and its grip force ramps in (J^T F, F along its inward direction; the thumb
//             grip_force_n, the fingers share it). Every used tip in contact for 0.2 s and the grip
//             ramped in -> lift. With the thumb and at least one finger gripping, a used finger that has
//             not touched 1 s later is dropped (plan().dropped) and the lift goes on with the rest;
//             close_timeout_s -> kFailed kCloseTimeout.
//   lift      the TCP rises at lift_speed_m_s (the arm stream) to lift_height_m; the tips hold their
//             palm-frame positions (a little inside) with the grip.
//   hold      kHeld after hold_time_s with the grasp intact (then keeps holding); kLost when it breaks
//             during lift or hold: the thumb (if used) or every other used finger out of contact (one finger
//             slipping off alone is tolerated); lift_timeout_s -> kFailed kLiftFailed.
//
// The HandModule owns one AffordanceExecution, keeps the phase, the status and the contact debounce, and
// applies the returned ExecutionTransition (finish, then enter) and grip_torque_n_m().
// Units: m, s, rad, N, N m, base frame unless named palm. Real-time: step() is allocation-free, clock-free,
// O(fingers) plus, in the plan stage, kPlanCandidatesPerTick palm candidates; start() is O(fingers).
// Called at the hand rate (333 Hz).

#include <array>
#include <cstdint>

#include "firmware/control/vmc.hpp"
#include "firmware/runtime/affordance_plan.hpp"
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

enum class ApproachStage : std::uint8_t { kRise, kReshape, kPlan, kClear, kOrient, kDescend, kDone };
const char* to_string(ApproachStage s);

class AffordanceExecution {
 public:
  static constexpr double kClearM = 0.08;  // clear point: this much further back than the descent start
  static constexpr int kPlanCandidatesPerTick = 6;  // palm candidates per hand tick in the plan stage

  // `hand`: the controller's hand kinematics (must outlive this object). Configure-time.
  void configure(const ExploreParams& params, const HandKinematics& hand);

  // The hand joint angles (rad) at the start of the exploration (kStart accepted): the reshape stage's goal.
  void set_start_shape(const HandJointVec& q);
  void clear_start_shape() { have_start_q_ = false; }
  bool has_start_shape() const { return have_start_q_; }
  const HandJointVec& start_shape() const { return start_q_; }
  // Largest |q - start shape| over the hand joints when the reshape stage ended (-1: no reshape ran).
  double reshape_error_rad() const { return reshape_error_rad_; }

  // Checks and plans an affordance. `palm`: base -> palm now; `x`: RCP positions now (fingertips, TCP).
  // kNone when armed (the caller enters kApproach), else the rejection reason (nothing changes).
  hal::ExploreReason start(const hal::AffordanceSpec& affordance, const Mat4& palm,
                           const std::array<Vec3, kRcpCount>& x);

  // One hand tick in `phase` (kApproach, kClose, kLift or kHold), `elapsed_s` since the phase began.
  // `palm`, `x`: kinematics of the last tick; `in`: this tick's inputs (hand q, pad forces);
  // `in_contact`: debounced fingertip contact; `last`: the last controller output (null on the first tick).
  // Fills `o` (velocity overrides, palm angular velocity, run_field false) and grip_torque_n_m().
  ExecutionTransition step(hal::ExplorePhase phase, TimeNs now_ns, double elapsed_s, const Mat4& palm,
                           const std::array<Vec3, kRcpCount>& x, const PotentialFieldControllerInputs& in,
                           const std::array<bool, kHandFingers>& in_contact,
                           const PotentialFieldControllerOutputs* last, ControllerStepOptions& o);

  // Hand joint torques to add to the PD's this tick (grip feed-forward; zero outside close/lift/hold).
  const HandJointVec& grip_torque_n_m() const { return grip_tau_; }
  // TCP rise since the start of the lift (0 before).
  double lift_height_m() const { return lift_height_m_; }
  // The plan; complete once approach_stage() is past kPlan.
  const AffordancePlan& plan() const { return plan_; }
  ApproachStage approach_stage() const { return stage_; }
  const hal::AffordanceSpec& affordance() const { return affordance_; }

 private:
  void grip(const PotentialFieldControllerInputs& in, const Mat4& palm,
            const std::array<bool, kHandFingers>& in_contact, double dt_s,
            bool keep);  // keep: a tip out of contact keeps its grip (lift, hold)

  ExploreParams params_{};
  const HandKinematics* hand_ = nullptr;
  hal::AffordanceSpec affordance_{};
  AffordancePlanner planner_{};
  AffordancePlan plan_{};
  Mat3 tcp_rotation_goal_ = Mat3::Identity();
  Vec3 tcp_goal_m_ = Vec3::Zero();     // TCP at the grasp pose
  Vec3 tcp_clear_m_ = Vec3::Zero();    // TCP at the clear point
  Vec3 tcp_to_palm_m_ = Vec3::Zero();  // palm origin - TCP, TCP frame
  std::array<Vec3, kHandFingers> start_palm_ = zero_array<Vec3, kHandFingers>();  // tips at start, palm frame
  std::array<Vec3, kHandFingers> hold_palm_ = zero_array<Vec3, kHandFingers>();   // tips at lift start
  std::array<double, kHandFingers> grip_ramp_{};                                  // 0..1 per finger
  AffordancePlanConfig plan_config_{};
  HandJointVec start_q_ = HandJointVec::Zero();  // hand shape at kStart
  bool have_start_q_ = false;
  Vec3 tcp_rise_m_ = Vec3::Zero();  // rise / reshape: TCP goal
  TimeNs ref_there_ns_ = -1;        // reshape: the PD reference at the shape since
  double reshape_error_rad_ = -1.0;
  HandJointVec grip_tau_ = HandJointVec::Zero();
  ApproachStage stage_ = ApproachStage::kPlan;
  TimeNs stage_start_ns_ = 0;
  TimeNs descend_there_ns_ = -1;  // descend: TCP at the grasp pose since
  TimeNs last_step_ns_ = -1;
  double lift_z0_m_ = 0.0;
  double lift_height_m_ = 0.0;
  bool held_ = false;  // kHeld reported
  TimeNs held_since_ns_ = -1;
  TimeNs all_touch_since_ns_ = -1;
  TimeNs opposed_since_ns_ = -1;
};

}  // namespace gk::fw
