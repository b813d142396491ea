#pragma once
// Execution of a grasp affordance (firmware/control/affordance.hpp): the phases kApproach, kClose, kLift
// and kHold as fingertip/TCP/palm-rotation velocity overrides of the potential-field controller's step,
// plus a grip torque the caller adds to the hand torques (docs/tactile-exploration.md "Execution").
// Config (AffordanceExecutionConfig) + state (AffordanceExecutionState) + step(); every stage of the
// state machine is its own function (rise() .. hold()), which step() calls for the phase and stage.
//
// start()   with the thumb and a single finger, the other two fingers join on that finger's face, 30 mm
//           either side across the approach (dropped by the plan or the close when they cannot touch);
//           checks the affordance and begins the plan (firmware/control/affordance_plan.hpp
//           AffordancePlanner: palm orientation (thumb opposition: palm x = approach, palm z = grasp axis
//           thumb -> fingers), palm position from per-finger IK, fingers that cannot reach their targets
//           dropped); cheap (no IK). Rejects what the checks find (invalid input, no finger, workspace).
//   approach  six stages, each within approach_timeout_s:
//             rise    (only with a shape recorded by set_start_shape(), reshape_speed_rad_s > 0)
//                     the TCP goes straight up by reshape_rise_m (not above the workspace top),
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
// The caller (the HandModule) owns one AffordanceExecution, keeps the phase, the status and the contact
// debounce, and applies the returned ExecutionTransition (finish, then enter) and grip_torque_n_m().
// Units: m, s, rad, N, N m, base frame unless named palm. Real-time: step() is allocation-free, clock-free,
// O(fingers) plus, in the plan stage, kPlanCandidatesPerTick palm candidates; start() is O(fingers).
// Called at the hand rate (333 Hz).

#include <array>
#include <cstdint>

#include "firmware/control/affordance.hpp"
#include "firmware/control/affordance_plan.hpp"
#include "firmware/control/vmc.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

struct AffordanceExecutionConfig {
  Vec3 workspace_min_m = Vec3(-1.0, -1.0, -0.02);  // base frame: used targets inside
  Vec3 workspace_max_m = Vec3(1.0, 1.0, 1.0);      // (its top also caps the rise)
  bool arm_enabled = true;                         // false: nothing can lift (start() refuses)
  double tcp_gain_per_s = 2.0;                     // P gain of the TCP, the tips and the palm rotation
  double tcp_max_speed_m_s = 0.05;
  double fingertip_max_speed_m_s = 0.05;
  double approach_tolerance_m = 0.01;
  double approach_timeout_s = 10.0;   // per approach stage
  double approach_standoff_m = 0.06;  // the descent starts this far back along the approach from the grasp
  double close_speed_m_s = 0.02;
  double close_timeout_s = 5.0;
  double lift_speed_m_s = 0.03;
  double lift_timeout_s = 10.0;
  double hold_time_s = 2.0;          // lifted and the grasp intact this long: held
  double grip_force_n = 5.0;         // squeeze of the thumb (the fingers share it)
  double reshape_rise_m = 0.04;      // rise before the reshape
  double reshape_speed_rad_s = 1.0;  // reshape joint rate limit (0: no rise/reshape)
  double reshape_tolerance_rad = 0.1;
  AffordancePlanConfig plan{};  // open, squeeze and clearance offsets of the plan
};

// What the caller does after an execution step: report (finish) and/or change phase (enter).
enum class ExecutionPhase : std::uint8_t { kIdle, kApproach, kClose, kLift, kHold };
enum class ExecutionOutcome : std::uint8_t { kNone, kHeld, kLost, kFailed };
struct ExecutionTransition {
  bool finish = false;
  ExecutionOutcome outcome = ExecutionOutcome::kNone;
  AffordanceReason reason = AffordanceReason::kNone;
  bool change_phase = false;
  ExecutionPhase phase = ExecutionPhase::kIdle;
};

enum class ApproachStage : std::uint8_t { kRise, kReshape, kPlan, kClear, kOrient, kDescend, kDone };
const char* to_string(ApproachStage s);

// Everything the execution remembers between ticks (set by start(), changed by the stages).
struct AffordanceExecutionState {
  Affordance affordance{};  // after widening a thumb + single finger affordance
  AffordancePlanner planner{};
  AffordancePlan plan{};
  ApproachStage stage = ApproachStage::kPlan;
  TimeNs stage_start_ns = 0;  // -1: the next step starts the stage clock
  TimeNs last_step_ns = -1;
  Vec3 tcp_goal_m = Vec3::Zero();                                                // TCP at the grasp pose
  Vec3 tcp_clear_m = Vec3::Zero();                                               // TCP at the clear point
  Vec3 tcp_rise_m = Vec3::Zero();                                                // rise / reshape: TCP goal
  std::array<Vec3, kHandFingers> start_palm = zero_array<Vec3, kHandFingers>();  // tips at start, palm frame
  std::array<Vec3, kHandFingers> hold_palm = zero_array<Vec3, kHandFingers>();   // tips at lift start
  std::array<double, kHandFingers> grip_ramp{};                                  // 0..1 per finger
  HandJointVec grip_tau = HandJointVec::Zero();
  HandJointVec start_q = HandJointVec::Zero();  // hand shape at the exploration's start
  bool have_start_q = false;
  TimeNs ref_there_ns = -1;  // reshape: the PD reference at the shape since
  double reshape_error_rad = -1.0;
  TimeNs descend_there_ns = -1;  // descend: TCP at the grasp pose since
  double lift_z0_m = 0.0;
  double lift_height_m = 0.0;
  bool held = false;  // kHeld reported
  TimeNs held_since_ns = -1;
  TimeNs all_touch_since_ns = -1;
  TimeNs opposed_since_ns = -1;
};

// One tick's inputs as the stages read them (begin_tick() makes it and advances the step clocks).
struct ExecutionTick {
  TimeNs now_ns = 0;
  double elapsed_s = 0.0;                 // since the phase began
  double stage_s = 0.0;                   // since the approach stage began
  double dt_s = 0.0;                      // since the previous step (0 on the first)
  Mat3 palm_rotation = Mat3::Identity();  // base <- palm, last tick
  Vec3 palm_origin_m = Vec3::Zero();
  std::array<Vec3, kRcpCount> x = zero_array<Vec3, kRcpCount>();  // RCP positions, last tick
  PotentialFieldControllerInputs in{};                            // this tick's hand q, pads
  std::array<bool, kHandFingers> in_contact{};                    // debounced fingertip contact
  const PotentialFieldControllerOutputs* last = nullptr;          // last controller output (null: none)
  Vec3 rotation_error = Vec3::Zero();   // rotation vector of plan palm rotation * palm^T
  Vec3 palm_rate_rad_s = Vec3::Zero();  // P law on rotation_error, <= 1 rad/s
};

class AffordanceExecution {
 public:
  static constexpr double kClearM = 0.08;  // clear point: this much further back than the descent start
  static constexpr int kPlanCandidatesPerTick = 6;  // palm candidates per hand tick in the plan stage

  // `hand`: the controller's hand kinematics (must outlive this object). Configure-time.
  void configure(const AffordanceExecutionConfig& config, const HandKinematics& hand);

  // The hand joint angles (rad) at the start of the exploration (kStart accepted): the reshape stage's goal.
  void set_start_shape(const HandJointVec& q);
  void clear_start_shape() { s_.have_start_q = false; }
  bool has_start_shape() const { return s_.have_start_q; }
  const HandJointVec& start_shape() const { return s_.start_q; }
  // Largest |q - start shape| over the hand joints when the reshape stage ended (-1: no reshape ran).
  double reshape_error_rad() const { return s_.reshape_error_rad; }

  // Checks and plans an affordance. `palm`: base -> palm now; `x`: RCP positions now (fingertips, TCP).
  // kNone when armed (the caller enters kApproach), else the rejection reason (nothing changes).
  AffordanceReason start(const Affordance& affordance, const Mat4& palm,
                         const std::array<Vec3, kRcpCount>& x);

  // One hand tick in `phase` (kApproach, kClose, kLift or kHold), `elapsed_s` since the phase began.
  // `palm`, `x`: kinematics of the last tick; `in`: this tick's inputs (hand q, pad forces);
  // `in_contact`: debounced fingertip contact; `last`: the last controller output (null on the first tick).
  // Fills `o` (velocity overrides, palm angular velocity, run_field false) and grip_torque_n_m().
  // kApproach fails with kApproachTimeout when the stage has run longer than approach_timeout_s.
  ExecutionTransition step(ExecutionPhase phase, TimeNs now_ns, double elapsed_s, const Mat4& palm,
                           const std::array<Vec3, kRcpCount>& x, const PotentialFieldControllerInputs& in,
                           const std::array<bool, kHandFingers>& in_contact,
                           const PotentialFieldControllerOutputs* last, ControllerStepOptions& o);

  // The first half of step(): advances the step and stage clocks and derives the palm rotation error.
  ExecutionTick begin_tick(TimeNs now_ns, double elapsed_s, const Mat4& palm,
                           const std::array<Vec3, kRcpCount>& x, const PotentialFieldControllerInputs& in,
                           const std::array<bool, kHandFingers>& in_contact,
                           const PotentialFieldControllerOutputs* last);

  // The stages (the second half of step()). Each fills `o` for its tick and says what follows.
  ExecutionTransition rise(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition reshape(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition plan_palm(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition clear(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition orient(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition descend(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition close(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition lift(const ExecutionTick& t, ControllerStepOptions& o);
  ExecutionTransition hold(const ExecutionTick& t, ControllerStepOptions& o);

  // Hand joint torques to add to the PD's this tick (grip feed-forward; zero outside close/lift/hold).
  const HandJointVec& grip_torque_n_m() const { return s_.grip_tau; }
  // TCP rise since the start of the lift (0 before).
  double lift_height_m() const { return s_.lift_height_m; }
  // The plan; complete once approach_stage() is past kPlan.
  const AffordancePlan& plan() const { return s_.plan; }
  ApproachStage approach_stage() const { return s_.stage; }
  const Affordance& affordance() const { return s_.affordance; }
  const AffordanceExecutionConfig& config() const { return config_; }
  const AffordanceExecutionState& state() const { return s_; }
  // Tests: a stage set up directly.
  AffordanceExecutionState& state() { return s_; }

 private:
  void next(ApproachStage stage, TimeNs now_ns);
  // Every RCP moves with the palm (v_tcp, omega) plus a P law towards its palm-frame goal; the largest
  // tip distance to its goal.
  double drive(const ExecutionTick& t, const Vec3& v_tcp, const Vec3& omega,
               const std::array<Vec3, kHandFingers>& goal_palm, double tip_speed,
               ControllerStepOptions& o) const;
  // The TCP velocity without its component into the surface at every fingertip contact of the last tick.
  Vec3 tangential(const ExecutionTick& t, Vec3 v) const;
  // Light push of fingertip f towards the targets' centroid (no thumb).
  Vec3 push(const ExecutionTick& t, std::size_t f) const;
  void grip(const ExecutionTick& t, bool keep);  // keep: a tip out of contact keeps its grip (lift, hold)
  // Lift and hold: the carry; a kLost transition when the grasp broke (finish false otherwise).
  ExecutionTransition carry(const ExecutionTick& t, bool lifting, ControllerStepOptions& o);

  AffordanceExecutionConfig config_{};
  const HandKinematics* hand_ = nullptr;
  Vec3 tcp_to_palm_m_ = Vec3::Zero();  // palm origin - TCP, TCP frame
  AffordanceExecutionState s_{};
};

}  // namespace gk::fw
