#pragma once
// Trajectory generator: turns ArmMotionRequests into per-tick joint position targets for cyclic synchronous
// position (CSP) drives.
//
// Moves (both rest to rest, trapezoidal time scaling of a normalised path parameter s in [0, 1]):
//  - joint move: q(s) = q0 + s (q1 - q0); all joints arrive together; per-joint speed/acceleration limits
//  hold.
//  - Cartesian move: p(s) = p0 + s (p1 - p0), R(s) = slerp(R0, R1, s); linear and angular speed/acceleration
//    limits hold. Each sample is solved by IK warm-started from the previous joint target. On start the path
//    is checked by a chain of IK solves at `validation_samples` points; an unreachable path is rejected.
// Stop (request kStop, input `stop`, or stop()): brake along the current path at the path's full acceleration
//    limit (not reduced by the move's speed_scale), then hold. If IK loses track or a joint would exceed its
//    speed or acceleration limit (times joint_speed_margin) during a Cartesian move (near a singularity), the
//    generator brakes in joint space instead (each joint decelerates from its current velocity, synchronised,
//    within its acceleration limit) and reports kFailed.
// Hold: the target stays constant with zero velocity.
// Stream (input `stream`, ArmStream): while holding and the stream is active and fresh (0 <= now - stamp <=
//    kStreamFreshPeriods periods), the generator integrates the streamed joint velocity into the target
//    (phase kStreaming). The command is scaled as a whole (direction kept) to the joint speed limits, its
//    change per tick is scaled as a whole to the joint acceleration limits, and each joint's speed towards a
//    limit is bounded by sqrt(2 a d) (d = distance to the limit), so the target never leaves [q_min, q_max].
//    When the stream goes inactive or stale, or on a stop (input `stop`, stop(), or a kStop request), the
//    generator decelerates to rest within the acceleration limits and holds; while `stop` is set the stream
//    is ignored. Move requests are rejected (kWouldBlock) while streaming, as while moving.
// Moves start from the last target (not the measured position): the generator is initialised from the first
// valid measured position, and re-initialise() aligns it again (only at rest).
//
// Inputs (TrajectoryInput): request, measured joints (rad), safety stop (level).
// Outputs (TrajectoryOutput): q_target (rad), qd_target (rad/s), phase, request report, TCP pose of q_target.
// Units: rad, rad/s, rad/s^2, m, m/s, m/s^2, s. Time from gk::Tick only.
// Ownership: the runtime owns one instance; it holds its Config and State by value. Not thread-safe.
// Real-time: step() is @rt_safe. Bounded: one IK solve of at most ik_iterations_per_tick iterations per tick,
// plus, on the tick a Cartesian move starts, validation_samples IK solves of at most ik.max_iterations each.
// Call rate: every tick of the arm rate group (the CSP period, e.g. 1 kHz or 250 Hz); tick.period_ns must be
// the nominal period between calls.
// Late ticks: the path follows the time that really passed since the last sample, but by at most
// kMaxPathStepPeriods nominal periods per sample. A longer gap (a stalled loop) is absorbed as a delay of
// the motion (counted in time_slips) instead of a jump of the target, which the drives would follow with a
// jerk.

#include <cstdint>

#include "firmware/control/arm_motion.hpp"
#include "firmware/control/ik_dls.hpp"
#include "firmware/control/math_types.hpp"
#include "firmware/control/time_scaling.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

inline constexpr int kMaxValidationSamples = 16;
inline constexpr int kMaxPathStepPeriods = 2;  // largest path advance per sample, in nominal periods
inline constexpr int kStreamFreshPeriods = 2;  // an ArmStream older than this many periods is stale

// IK defaults for per-tick tracking: tighter tolerances than one-off solves, so successive Cartesian samples
// are smooth at the joint level (the warm-started solve usually needs 1-2 iterations).
inline IkConfig trajectory_ik_defaults() {
  IkConfig c;
  c.position_tolerance_m = 1e-7;
  c.orientation_tolerance_rad = 1e-7;
  return c;
}

// Defaults of fields that are firmware parameters are the parameters' (motion.*).
struct TrajectoryConfig {
  IkConfig ik = trajectory_ik_defaults();  // kinematics and joint limits
  JointVec joint_speed_max =
      JointVec(Eigen::Map<const JointVec>(param_defaults::motion::joint_speed_max_rad_s.data()));  // rad/s
  JointVec joint_accel_max =
      JointVec(Eigen::Map<const JointVec>(param_defaults::motion::joint_accel_max_rad_s2.data()));  // rad/s^2
  double linear_speed_max_m_s = param_defaults::motion::linear_speed_max_m_s;
  double linear_accel_max_m_s2 = param_defaults::motion::linear_accel_max_m_s2;
  double angular_speed_max_rad_s = param_defaults::motion::angular_speed_max_rad_s;
  double angular_accel_max_rad_s2 = param_defaults::motion::angular_accel_max_rad_s2;
  int ik_iterations_per_tick = 8;               // 1..ik.max_iterations
  double tracking_position_tolerance_m = 1e-4;  // per-sample IK residual that counts as on track
  double tracking_orientation_tolerance_rad = 1e-3;
  double joint_speed_margin = 1.2;             // Cartesian samples may exceed the joint speed and
                                               // acceleration limits by this factor
  int validation_samples = 8;                  // 1..kMaxValidationSamples
  double validation_max_joint_jump_rad = 0.8;  // between consecutive validation samples (branch flip)
};

enum class TrajectoryPhase : std::uint8_t {
  kUninitialized = 0,  // no valid measured position seen yet; output invalid
  kHolding,
  kMoving,
  kStopping,
  kStreaming,  // following an ArmStream (or decelerating to rest after it ended)
};

const char* to_string(TrajectoryPhase p);

struct TrajectoryInput {
  ArmMotionRequest request{};
  JointVec q_measured = JointVec::Zero();
  bool q_measured_valid = false;
  bool stop = false;   // level: safety stop request; brakes any motion and rejects new moves while set
  ArmStream stream{};  // streamed joint velocity, followed only while holding (see header comment)
};

struct TrajectoryOutput {
  bool valid = false;  // false until initialised; do not command the drives then
  JointVec q_target = JointVec::Zero();
  JointVec qd_target = JointVec::Zero();
  Pose tcp_target{};  // FK of q_target with the configured (nominal) kinematics
  TrajectoryPhase phase = TrajectoryPhase::kUninitialized;
  std::uint32_t request_id = 0;  // last request acted on
  RequestState request_state = RequestState::kNone;
  Status request_status = Status::kOk;  // why a request was rejected or failed
  double progress = 0.0;                // s in [0, 1] of the current or last move
};

struct TrajectoryCounters {
  Counter rejected;
  Counter ik_track_lost;
  Counter joint_speed_exceeded;
  Counter joint_accel_exceeded;
  Counter time_slips;  // samples whose gap exceeded kMaxPathStepPeriods periods (the motion was delayed)
  Counter invalid_input;
  Counter invalid_output;  // a non-finite target was produced and replaced by a hold (invariant violation)
  Counter stream_limited;  // streaming ticks whose command was cut by a speed, acceleration or position limit
};

class Trajectory {
 public:
  enum class MoveKind : std::uint8_t { kNone, kJoint, kCartesian };
  enum class StopKind : std::uint8_t { kNone, kPath, kJoint };

  struct State {
    TrajectoryPhase phase = TrajectoryPhase::kUninitialized;
    MoveKind move = MoveKind::kNone;
    StopKind stop = StopKind::kNone;
    JointVec q = JointVec::Zero();  // current target
    JointVec qd = JointVec::Zero();
    JointVec q_start = JointVec::Zero();  // joint move start / joint-brake start
    JointVec q_goal = JointVec::Zero();
    JointVec brake_decel = JointVec::Zero();
    JointVec brake_v0 = JointVec::Zero();
    Pose pose_start{};
    Pose pose_goal{};
    TrapezoidProfile profile{};
    BrakingProfile braking{};
    double s = 0.0;  // path parameter of the current target
    double sd = 0.0;
    double path_accel = 0.0;  // ds2/dt2 limit of the current path, unscaled (braking uses the full limit)
    TimeNs move_t0_ns = 0;
    TimeNs stop_t0_ns = 0;
    TimeNs last_sample_ns = 0;
    double last_dt_s = 0.0;  // time between the last two samples (qd is their difference quotient)
    double brake_duration_s = 0.0;
    std::uint32_t last_seen_id = 0;
    std::uint32_t request_id = 0;
    RequestState request_state = RequestState::kNone;
    Status request_status = Status::kOk;
    bool kstop_request = false;   // the active request is a kStop
    bool stream_braking = false;  // streaming: decelerate to rest, ignoring the stream (a stop)
  };

  Trajectory();
  explicit Trajectory(const TrajectoryConfig& config);
  // Checks and adopts a config; only while not moving. kInvalid/kWouldBlock keep the old one.
  Status configure(const TrajectoryConfig& config);
  const TrajectoryConfig& config() const { return config_; }
  const State& state() const { return state_; }
  const TrajectoryCounters& counters() const { return counters_; }
  const IkDls& ik() const { return ik_; }

  // One tick. @rt_safe, bounded (see header comment).
  TrajectoryOutput step(const Tick& tick, const TrajectoryInput& in);

  // Direct controls for a shell that does not use request ids. Take effect on the next step().
  void stop() { pending_stop_ = true; }  // controlled stop, then hold
  void hold() { pending_stop_ = true; }  // hold here; if moving, brake first (never a velocity step)
  // Re-aligns the target to q (only when holding or uninitialised). kWouldBlock while moving.
  Status reinitialise(const JointVec& q);

 private:
  void accept(const Tick& tick, const ArmMotionRequest& r, bool safety_stop);
  Status start_joint(const Tick& tick, const ArmMotionRequest& r);
  Status start_cartesian(const Tick& tick, const ArmMotionRequest& r);
  void begin_path_stop();
  void begin_joint_brake();
  void absorb_stall(const Tick& tick);
  void advance(const Tick& tick);
  void advance_stream(const Tick& tick, const ArmStream& stream, bool safety_stop, double dt);
  void sample_joint_move(double t);
  bool sample_cartesian(double s, double dt);
  void finish_motion(RequestState final_state);
  Pose path_pose(double s) const;
  TrajectoryOutput output() const;

  TrajectoryConfig config_;
  IkDls ik_;
  State state_;
  TrajectoryCounters counters_;
  bool pending_stop_ = false;
};

}  // namespace gk::fw
