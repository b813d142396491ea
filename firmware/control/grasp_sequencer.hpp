#pragma once
// Grasp sequencer for a parallel gripper: pre-grasp, approach (F/T collision watch), optional visual-servo
// refinement (a hook, disabled by default), close (force-stop), lift, verify, home, re-verify.
//
// It commands the other control modules through their request structs and reads their outputs back; it never
// talks to a device. Per tick the runtime shell should run: SafetySupervisor -> GraspSequencer -> Trajectory
// (arm request, stop = safety.stop_request) -> ForceStop (gripper command) -> CollisionDetector (armed/tare),
// feeding each module's latest output into the next GraspSequencer::step.
//
// Steps (each with a timeout; every fault has a defined exit):
//  validate  (on a new GraspCommand, in the tick it arrives) finite poses, unit quaternions, approach vector,
//            opening and force within the gripper's range; both poses inside the workspace; the pre-grasp to
//            grasp line along the approach vector; IK (within joint limits) of pre-grasp from the current
//            joints and of the grasp (and, for power grasps, the overtravel point) from there. Else kRejected
//            + reason.
//  pre-grasp joint move to IK(pre-grasp) while the gripper opens to opening_width_m.
//  approach  tare the F/T sensor, arm the collision watch, then a straight line (approach_speed_scale):
//            pinch: to the grasp pose; a contact is kCollision.
//            power: to the grasp pose + power_overtravel_m along the approach; a contact stops the arm, then
//            it moves to the contact point (the TCP target when contact was detected) backed off by
//            power_backoff_m against the approach (reaching the end without contact also proceeds).
//  servo     (only with visual_servo_enabled) the pinch approach then stops refine_standoff_m short of the
//  grasp
//            pose (back along the approach: an uncorrected arm calibration error would put the jaws on the
//            object), and after the approach move ended, refine.active is set with the grasp pose. Stage 1
//            servos to the standoff pose (refine.target_offset_m = -standoff * approach: lateral alignment
//            clear of the object), stage 2 (refine.stage 2, offset 0) down to the grasp pose. The visual
//            servo streams the arm (no arm request from the sequencer) until it reports kConverged in stage 2
//            (then close) or kFailed (kFault: kVisionLost when vision went stale past the servo's timeout,
//            else kRefineFailed), or refine_timeout_s passes (kTimeout, kStepTimeout). kHolding (vision
//            stale, the servo streams zero velocity: no motion on stale data) keeps waiting.
//  close     ForceStop kGrasp(force_limit): kBlocked continues; kEmpty/kReached -> kEmpty; kTimeout; kFault.
//  lift      straight line up by lift_height_m (base +z).      verify   ForceStop recheck after lift.
//  home      joint move to home_joints.                          reverify ForceStop recheck after home ->
//  kStable.
// Exit on any failure (safety not allowing motion, a rejected or failed arm motion, a gripper fault, a step
// timeout, collision, abort): the arm gets a kStop request (controlled stop, then hold), the gripper kHold
// (keep the grip, never open), the collision watch is disarmed, and the outcome, reason and failed phase are
// reported.
//
// Arm state: the sequencer plans from the trajectory generator's output (q_target, tcp_target: the commanded
// CSP state, from which every move starts); the measured joints are the safety supervisor's business.
// Visual-servo hook: while refine.active the sequencer sends no arm request; the shell routes the servo's
// output to the arm and reports the servo's state in SequencerInput::refine. Units: m, rad, N, s. Poses: TCP
// in the arm base frame. Ownership: the runtime owns one instance; inputs/outputs are plain copies. Not
// thread-safe. Real-time: step() is @rt_safe and bounded. Most ticks are O(1); the tick that validates a
// command runs up to three IK solves (at most ik.max_iterations * (1 + ik.restarts) + 2 * ik.max_iterations
// iterations). Call rate: every tick of the arm rate group.

#include <cstddef>
#include <cstdint>

#include "firmware/control/arm_motion.hpp"
#include "firmware/control/collision_detector.hpp"
#include "firmware/control/force_stop.hpp"
#include "firmware/control/ik_dls.hpp"
#include "firmware/control/math_types.hpp"
#include "firmware/control/trajectory.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

enum class GraspType : std::uint8_t { kPinch = 0, kPower };

struct GraspCommand {
  std::uint32_t id = 0;  // 0 = none; a new id starts (or is rejected) once
  Pose pre_grasp{};      // TCP, base frame
  Pose grasp{};
  Vec3 approach_dir = Vec3(0.0, 0.0, -1.0);  // unit, base frame: direction of travel towards the object
  double opening_width_m = 0.06;             // opening before the approach
  double force_limit_n = 50.0;
  GraspType type = GraspType::kPinch;
};

enum class SequencerPhase : std::uint8_t {
  kIdle = 0,
  kPreGrasp,
  kApproach,
  kServo,  // visual-servo refinement (only with visual_servo_enabled)
  kClose,
  kLift,
  kVerify,
  kHome,
  kReverify,
  kDone,
};
const char* to_string(SequencerPhase p);

enum class GraspOutcome : std::uint8_t {
  kNone = 0,
  kRunning,
  kStable,     // held through lift and return home
  kEmpty,      // closed on nothing
  kLost,       // the object was lost (verify or re-verify)
  kTimeout,    // a step exceeded its timeout
  kCollision,  // unexpected contact during the approach
  kFault,      // safety, arm-motion, gripper or refinement fault
  kRejected,   // the command was not started (see reason)
  kAborted,
};
const char* to_string(GraspOutcome o);

enum class GraspReason : std::uint8_t {
  kNone = 0,
  kInvalidCommand,  // non-finite, non-unit, or out of the gripper's range
  kOutsideWorkspace,
  kJointLimits,       // no IK solution within the joint limits
  kApproachMismatch,  // pre-grasp -> grasp is not along the approach vector
  kBusy,              // a sequence is running
  kArmNotReady,       // the trajectory generator has no valid position yet
  kSafetyNotReady,    // motion not allowed when the command arrived
  kSafetyFault,       // motion no longer allowed during the sequence
  kTrajectoryRejected,
  kTrajectoryFailed,  // stopped or failed while moving
  kGripperFault,
  kGripperTimeout,
  kStepTimeout,
  kRefineFailed,
  kUnexpectedContact,
  kNoObject,
  kObjectLost,
  kAbortRequested,
  kVisionLost,  // servo: no fresh vision measurement within the servo's timeout
};
inline constexpr std::size_t kGraspReasonCount = 20;

// Visual-servo refinement hook.
enum class RefineState : std::uint8_t { kIdle = 0, kRunning, kConverged, kFailed, kHolding };
struct RefineRequest {
  bool active = false;                  // the visual servo owns the arm while set
  Pose target{};                        // the commanded grasp pose
  Vec3 target_offset_m = Vec3::Zero();  // added to the measured target position (base frame) in this stage
  std::uint8_t stage = 0;  // 1: to the standoff, 2: to the grasp pose; a change restarts the servo
};
struct RefineFeedback {
  RefineState state = RefineState::kIdle;  // kHolding: vision stale, holding still
  bool vision_lost = false;                // with kFailed: the failure was a vision timeout
};

struct WorkspaceLimits {
  double min_radius_m = 0.15;  // horizontal distance from the base z axis (keeps clear of the column)
  double max_reach_m = 0.85;   // distance from the shoulder
  double min_z_m = -0.10;
  double max_z_m = 1.0;
};

// Defaults of fields that are firmware parameters are the parameters' (sequencer.*, gripper.*, servo.*).
struct SequencerConfig {
  IkConfig ik = [] {
    IkConfig c;
    c.restarts = 2;
    c.max_iterations = 60;
    return c;
  }();
  JointVec home_joints =
      JointVec(Eigen::Map<const JointVec>(param_defaults::sequencer::home_joints_rad.data()));
  WorkspaceLimits workspace{};
  double opening_max_m = param_defaults::gripper::max_opening_m;
  double force_limit_max_n = param_defaults::gripper::force_limit_max_n;
  double approach_alignment_max_rad = 0.35;
  double min_approach_distance_m = 0.005;
  double power_overtravel_m = param_defaults::sequencer::power_overtravel_m;
  double power_backoff_m = param_defaults::sequencer::power_backoff_m;
  double lift_height_m = param_defaults::sequencer::lift_height_m;
  double approach_speed_scale = param_defaults::sequencer::approach_speed_scale;
  double refine_standoff_m = param_defaults::servo::refine_standoff_m;  // servo on, pinch: the approach stops
                                                                        // this short; refine does the rest
  double move_speed_scale = 1.0;
  bool visual_servo_enabled = param_defaults::servo::enabled;
  double pre_grasp_timeout_s = param_defaults::sequencer::pre_grasp_timeout_s;
  double approach_timeout_s = param_defaults::sequencer::approach_timeout_s;
  double refine_timeout_s = param_defaults::servo::refine_timeout_s;
  double close_timeout_s = param_defaults::sequencer::close_timeout_s;
  double lift_timeout_s = 10.0;
  double verify_timeout_s = 2.0;
  double home_timeout_s = 15.0;
  double reverify_timeout_s = 2.0;
};

struct SequencerInput {
  GraspCommand command{};
  bool abort = false;                // level
  bool safety_allow_motion = false;  // SafetyOutput::allow_motion
  TrajectoryOutput trajectory{};
  ForceStopOutput gripper{};
  CollisionOutput collision{};
  RefineFeedback refine{};
  // The arm's feedback had a gap recently (lost TPDOs): the motion was not as commanded, so a contact the
  // approach watch reports then is not trusted as one; the approach fails trajectory-failed instead.
  bool arm_link_disturbed = false;
};

struct CollisionControl {
  bool armed = false;
  std::uint32_t tare_request_id = 0;
  bool clear = false;
};

struct SequencerOutput {
  ArmMotionRequest arm{};        // for the trajectory generator (re-sent every tick; acted on per id)
  ForceStopCommand gripper{};    // for ForceStop
  CollisionControl collision{};  // for CollisionDetector
  RefineRequest refine{};        // for the (future) visual servo
  SequencerPhase phase = SequencerPhase::kIdle;
  GraspOutcome outcome = GraspOutcome::kNone;
  GraspReason reason = GraspReason::kNone;
  SequencerPhase failed_phase = SequencerPhase::kIdle;
  std::uint32_t command_id = 0;   // the command the outcome belongs to
  std::uint32_t rejected_id = 0;  // a command refused while another ran
  GraspReason rejected_reason = GraspReason::kNone;
};

struct SequencerCounters {
  Counter started;
  Counter succeeded;
  Counter failed;
  Counter rejected;
};

class GraspSequencer {
 public:
  enum class ApproachStep : std::uint8_t { kTare, kMove, kContactStop, kBackoff };

  struct State {
    SequencerPhase phase = SequencerPhase::kIdle;
    ApproachStep approach = ApproachStep::kTare;
    TimeNs phase_t0_ns = 0;
    GraspCommand command{};
    JointVec q_pre_grasp = JointVec::Zero();
    std::uint32_t last_command_id = 0;
    std::uint32_t next_arm_id = 0;
    std::uint32_t next_gripper_id = 0;
    std::uint32_t next_tare_id = 0;
    ArmMotionRequest arm{};
    ForceStopCommand gripper{};
    CollisionControl collision{};
    RefineRequest refine{};
    bool gripper_opened = false;
    Pose contact_pose{};  // power grasp: TCP target when the contact was detected
    GraspOutcome outcome = GraspOutcome::kNone;
    GraspReason reason = GraspReason::kNone;
    SequencerPhase failed_phase = SequencerPhase::kIdle;
    std::uint32_t command_id = 0;
    std::uint32_t rejected_id = 0;
    GraspReason rejected_reason = GraspReason::kNone;
  };

  GraspSequencer();
  explicit GraspSequencer(const SequencerConfig& config);
  Status configure(const SequencerConfig& config);  // only while idle/done; kInvalid keeps the old one
  const SequencerConfig& config() const { return config_; }
  const State& state() const { return state_; }
  const SequencerCounters& counters() const { return counters_; }

  SequencerOutput step(const Tick& tick, const SequencerInput& in);  // @rt_safe, bounded

 private:
  enum class Progress : std::uint8_t { kWaiting, kDone, kFailed, kRejected };
  GraspReason validate(const SequencerInput& in, JointVec* q_pre) const;
  void start(const Tick& tick, const SequencerInput& in, const JointVec& q_pre);
  void enter(SequencerPhase p, const Tick& tick, const SequencerInput& in);
  void run_phase(const Tick& tick, const SequencerInput& in);
  void fail(GraspOutcome outcome, GraspReason reason);
  void succeed();
  Progress arm_progress(const SequencerInput& in) const;
  void request_joint_move(const JointVec& goal, double scale);
  void request_cartesian_move(const Pose& goal, double scale);
  void request_stop();
  void command_gripper(ForceStopCommandKind kind, double width, double force, RecheckStage stage);
  bool gripper_answered(const SequencerInput& in) const;
  bool in_workspace(const Vec3& p) const;
  double standoff_m() const;  // refine standoff of the running command (0: none)
  double timeout_s(SequencerPhase p) const;
  bool running() const;
  SequencerOutput output() const;

  SequencerConfig config_;
  IkDls ik_;
  State state_;
  SequencerCounters counters_;
};

}  // namespace gk::fw
