#pragma once
// Gripper force-stop logic for a PG70-class parallel gripper (SMP MOVE_GRIP with a current limit, or a
// velocity command with force watching).
//
// Commands (ForceStopCommand, acted on once per new id):
//  - kGrasp(force_limit_n, width_m): close with the force limit towards width_m (0 = fully closed). The close
//    stops when blocked: the force stays at the limit (>= blocked_force_ratio * limit for
//    force_debounce_samples), or the opening does not shrink by progress_min_m within progress_window_s
//    (after start_grace_s), or a MOVE_BLOCKED impulse arrives. Outcome:
//      kBlocked - stopped before fully closed: an object is held (success); the intent becomes kHold.
//      kEmpty   - stopped or reached at/below closed_width_m (+ tolerance): nothing in the jaws.
//      kReached - reached width_m (> closed) without contact force (POS_REACHED, or at target and still).
//      kTimeout - none of the above within close_timeout_s (the intent becomes kHold: never release).
//  - kRecheck(stage): after lift / after return home. Over recheck_window_s the grasp is kStable when the
//  opening
//    did not shrink beyond shrink_tolerance_m below the blocked width and the force persists above
//    hold_force_ratio * limit; kLost otherwise (force_debounce_samples bad samples). Verdicts are kept per
//    stage.
//  - kOpen(width_m): open to width_m; kReached, or kTimeout after open_timeout_s.
//  - kHold: keep the grip. Holding stays holding; a close in progress continues until it blocks (keeping
//  grip);
//    otherwise the jaws stop where they are. It never opens.
//  - kStop: stop the jaws (SMP STOP). This may release grip force: the safe-state paths use kHold instead.
// Inputs per tick: opening (m, 0 = closed), jaw velocity (m/s, negative closing), force (N, >= 0), the SMP
// impulses MOVE_BLOCKED and POS_REACHED (true on the tick they arrived), and `valid` (fresh sample).
// Faults: invalid (non-finite) or stale inputs for longer than stale_timeout_s latch a kFault outcome for the
// current command; the intent then keeps the grip (kHold if closing/holding, else kStop). New commands are
// refused (status kFault) while inputs stay stale.
// Output: a GripperIntent (what the gripper should be doing; `seq` changes whenever it changes, so the shell
// sends exactly one device command per seq), the phase, and the outcome of the last command.
//
// Units: m, m/s, N, A, s. Ownership: the runtime owns one instance per gripper. Not thread-safe.
// Real-time: step() is @rt_safe, O(1), no heap. Call rate: the gripper rate group (e.g. 100 Hz) or faster;
// the windows are in seconds, the debounce counts in samples.

#include <cstdint>

#include "hal/base/counters.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

enum class GripperIntentKind : std::uint8_t {
  kNone = 0,  // nothing commanded yet
  kMoveGrip,  // close with force/current limit until blocked (SMP MOVE_GRIP)
  kStop,      // stop the jaws (SMP STOP)
  kHold,      // keep the present grip; send nothing new (the module holds after MOVE_BLOCKED)
  kOpen,      // move to width_m (SMP MOVE_POS)
};

struct GripperIntent {
  GripperIntentKind kind = GripperIntentKind::kNone;
  double force_limit_n = 0.0;    // kMoveGrip, kHold
  double current_limit_a = 0.0;  // force_limit_n / newton_per_amp (MOVE_GRIP takes a current)
  double width_m = 0.0;          // kOpen target opening; kMoveGrip target (0 = fully closed)
  double speed_m_s = 0.0;        // kMoveGrip, kOpen
  std::uint32_t seq = 0;         // increments on every change
};

enum class ForceStopCommandKind : std::uint8_t { kNone = 0, kOpen, kGrasp, kRecheck, kHold, kStop };
enum class RecheckStage : std::uint8_t { kAfterLift = 0, kAfterHome };

struct ForceStopCommand {
  std::uint32_t id = 0;  // 0 = none; a new id is acted on once
  ForceStopCommandKind kind = ForceStopCommandKind::kNone;
  double width_m = 0.0;        // kOpen: target opening; kGrasp: close target (0 = fully closed)
  double force_limit_n = 0.0;  // kGrasp
  RecheckStage stage = RecheckStage::kAfterLift;
};

struct ForceStopInput {
  ForceStopCommand command{};
  double opening_m = 0.0;
  double velocity_m_s = 0.0;
  double force_n = 0.0;
  bool blocked_impulse = false;  // SMP MOVE_BLOCKED arrived this tick
  bool reached_impulse = false;  // SMP POS_REACHED arrived this tick
  bool valid = false;            // a fresh, plausible sample this tick
};

enum class ForceStopPhase : std::uint8_t {
  kIdle = 0,
  kOpening,
  kClosing,
  kHolding,
  kRechecking,
  kStopped,
  kFault
};

enum class GripOutcome : std::uint8_t {
  kNone = 0,
  kPending,  // command running
  kBlocked,  // grasp: stopped by an object before fully closed (success)
  kReached,  // open: at width; grasp: at the target width without contact
  kEmpty,    // grasp: closed on nothing
  kStable,   // recheck: grasp held
  kLost,     // recheck: grasp lost (or nothing was held)
  kTimeout,
  kFault,  // inputs invalid/stale during the command, or the command was malformed (status kInvalid)
};

const char* to_string(GripOutcome o);
const char* to_string(ForceStopPhase p);

// Defaults of fields that are firmware parameters are the parameters' (gripper.*).
struct ForceStopConfig {
  double stroke_m = param_defaults::gripper::max_opening_m;  // fully open
  double speed_max_m_s = param_defaults::gripper::max_speed_m_s;
  double closing_speed_m_s = param_defaults::gripper::closing_speed_m_s;
  double opening_speed_m_s = param_defaults::gripper::opening_speed_m_s;
  double force_limit_max_n = param_defaults::gripper::force_limit_max_n;
  double newton_per_amp =
      param_defaults::gripper::force_constant_n_per_a;  // jaw force per motor current (for current_limit_a)
  double closed_width_m = param_defaults::gripper::closed_width_m;  // opening at/below this (+
                                                                    // position_tolerance_m) is fully closed
  double position_tolerance_m = 0.0005;
  double still_speed_m_s = 0.002;    // |velocity| below this counts as at rest
  double blocked_force_ratio = 0.9;  // force >= ratio * limit counts as at the limit
  double contact_force_n =
      param_defaults::gripper::contact_force_n;  // force that shows an object between the jaws
  int force_debounce_samples = 3;
  double progress_window_s = 0.06;  // no-progress window
  double progress_min_m = 0.0005;   // the opening must shrink at least this per window while closing
  double start_grace_s = 0.1;       // motor start-up: no-progress check disabled
  double close_timeout_s = param_defaults::gripper::close_timeout_s;  // full stroke at 50 mm/s is 1.4 s
  double open_timeout_s = 2.5;
  double recheck_window_s = 0.1;
  double shrink_tolerance_m = 0.002;  // allowed closing beyond the blocked width
  double hold_force_ratio = 0.5;      // force that must persist, relative to the grasp's force limit
  double stale_timeout_s = 0.05;      // invalid inputs for longer than this latch a fault
};

struct ForceStopOutput {
  GripperIntent intent{};
  ForceStopPhase phase = ForceStopPhase::kIdle;
  std::uint32_t command_id = 0;              // last command acted on
  GripOutcome outcome = GripOutcome::kNone;  // of that command
  Status status = Status::kOk;               // kInvalid: malformed command; kFault: inputs stale
  bool grasped = false;                      // an object is held (blocked, not found lost since)
  bool grip_ok = false;                      // holding and, this tick, width and force as expected
  double grasp_width_m = 0.0;                // opening when the close blocked
  double grasp_force_n = 0.0;
  GripOutcome after_lift = GripOutcome::kNone;  // recheck verdicts
  GripOutcome after_home = GripOutcome::kNone;
};

struct ForceStopCounters {
  Counter invalid_samples;
  Counter faults;
  Counter rejected_commands;
  Counter slips;  // holding samples with width or force out of tolerance
};

class ForceStop {
 public:
  struct State {
    ForceStopPhase phase = ForceStopPhase::kIdle;
    GripperIntent intent{};
    std::uint32_t last_seen_id = 0;
    std::uint32_t command_id = 0;
    GripOutcome outcome = GripOutcome::kNone;
    Status status = Status::kOk;
    TimeNs phase_t0_ns = 0;
    TimeNs last_valid_ns = 0;
    bool ever_valid = false;
    double target_width_m = 0.0;
    double force_limit_n = 0.0;
    int force_count = 0;      // consecutive samples at the force limit
    TimeNs window_t0_ns = 0;  // no-progress window start
    double window_opening_m = 0.0;
    bool grasped = false;
    bool grip_ok = false;
    double grasp_width_m = 0.0;
    double grasp_force_n = 0.0;
    RecheckStage stage = RecheckStage::kAfterLift;
    int bad_count = 0;  // consecutive bad recheck/holding samples
    GripOutcome after_lift = GripOutcome::kNone;
    GripOutcome after_home = GripOutcome::kNone;
    double opening_m = 0.0;  // last valid sample
    double velocity_m_s = 0.0;
    double force_n = 0.0;
  };

  ForceStop();
  explicit ForceStop(const ForceStopConfig& config);
  Status configure(const ForceStopConfig& config);  // only while idle/stopped; kInvalid keeps the old one
  const ForceStopConfig& config() const { return config_; }
  const State& state() const { return state_; }
  const ForceStopCounters& counters() const { return counters_; }

  ForceStopOutput step(const Tick& tick, const ForceStopInput& in);  // @rt_safe, O(1)

 private:
  void accept(const Tick& tick, const ForceStopCommand& c, bool fresh);
  void evaluate(const Tick& tick, bool fresh);
  void evaluate_recheck(const Tick& tick);
  void finish(ForceStopPhase phase, GripOutcome outcome);
  void set_intent(GripperIntentKind kind, double force_n, double width_m, double speed_m_s);
  void keep_grip_intent();
  bool closed(double opening) const;
  ForceStopOutput output() const;

  ForceStopConfig config_;
  State state_;
  ForceStopCounters counters_;
  DurationNs progress_window_ns_ = 0;
  DurationNs start_grace_ns_ = 0;
  DurationNs close_timeout_ns_ = 0;
  DurationNs open_timeout_ns_ = 0;
  DurationNs recheck_window_ns_ = 0;
  DurationNs stale_timeout_ns_ = 0;
};

}  // namespace gk::fw
