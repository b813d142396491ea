#include "firmware/control/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace gk::fw {
namespace {

constexpr double kMinPathLength = 1e-9;  // m or rad: below this a move is already done

}  // namespace

const char* to_string(RequestState s) {
  switch (s) {
    case RequestState::kNone:
      return "none";
    case RequestState::kActive:
      return "active";
    case RequestState::kDone:
      return "done";
    case RequestState::kRejected:
      return "rejected";
    case RequestState::kStopped:
      return "stopped";
    case RequestState::kFailed:
      return "failed";
  }
  return "unknown";
}

const char* to_string(TrajectoryPhase p) {
  switch (p) {
    case TrajectoryPhase::kUninitialized:
      return "uninitialized";
    case TrajectoryPhase::kHolding:
      return "holding";
    case TrajectoryPhase::kMoving:
      return "moving";
    case TrajectoryPhase::kStopping:
      return "stopping";
    case TrajectoryPhase::kStreaming:
      return "streaming";
  }
  return "unknown";
}

Trajectory::Trajectory() : ik_(config_.ik) {}

Trajectory::Trajectory(const TrajectoryConfig& config) : ik_(config_.ik) {
  (void)configure(config);
}

Status Trajectory::configure(const TrajectoryConfig& c) {
  if (state_.phase == TrajectoryPhase::kMoving || state_.phase == TrajectoryPhase::kStopping ||
      state_.phase == TrajectoryPhase::kStreaming) {
    return Status::kWouldBlock;
  }
  if (!c.joint_speed_max.allFinite() || !c.joint_accel_max.allFinite() ||
      (c.joint_speed_max.array() <= 0.0).any() || (c.joint_accel_max.array() <= 0.0).any()) {
    return Status::kInvalid;
  }
  if (!(c.linear_speed_max_m_s > 0.0) || !(c.linear_accel_max_m_s2 > 0.0) ||
      !(c.angular_speed_max_rad_s > 0.0) || !(c.angular_accel_max_rad_s2 > 0.0)) {
    return Status::kInvalid;
  }
  if (c.ik_iterations_per_tick < 1 || c.ik_iterations_per_tick > c.ik.max_iterations) return Status::kInvalid;
  if (!(c.tracking_position_tolerance_m > 0.0) || !(c.tracking_orientation_tolerance_rad > 0.0) ||
      !(c.joint_speed_margin >= 1.0) || !(c.validation_max_joint_jump_rad > 0.0)) {
    return Status::kInvalid;
  }
  if (c.validation_samples < 1 || c.validation_samples > kMaxValidationSamples) return Status::kInvalid;
  IkDls ik;
  const Status s = ik.configure(c.ik);
  if (s != Status::kOk) return s;
  config_ = c;
  ik_ = ik;
  return Status::kOk;
}

Status Trajectory::reinitialise(const JointVec& q) {
  if (state_.phase == TrajectoryPhase::kMoving || state_.phase == TrajectoryPhase::kStopping ||
      state_.phase == TrajectoryPhase::kStreaming) {
    return Status::kWouldBlock;
  }
  if (!q.allFinite()) return Status::kInvalid;
  state_.q = q;
  state_.qd.setZero();
  state_.phase = TrajectoryPhase::kHolding;
  return Status::kOk;
}

TrajectoryOutput Trajectory::step(const Tick& tick, const TrajectoryInput& in) {
  if (state_.phase == TrajectoryPhase::kUninitialized) {
    if (in.q_measured_valid && in.q_measured.allFinite()) {
      state_.q = in.q_measured;
      state_.qd.setZero();
      state_.phase = TrajectoryPhase::kHolding;
      state_.last_sample_ns = tick.now_ns;
    } else {
      if (in.q_measured_valid) counters_.invalid_input.inc();
      return output();
    }
  }

  absorb_stall(tick);
  const bool stop_now = in.stop || pending_stop_;
  pending_stop_ = false;
  if (stop_now && state_.phase == TrajectoryPhase::kMoving) begin_path_stop();
  if (stop_now && state_.phase == TrajectoryPhase::kStreaming) state_.stream_braking = true;
  accept(tick, in.request, in.stop);
  const JointVec q_before = state_.q;
  if (state_.phase == TrajectoryPhase::kHolding || state_.phase == TrajectoryPhase::kStreaming) {
    double dt = to_seconds(tick.now_ns - state_.last_sample_ns);
    if (!(dt > 0.0)) dt = to_seconds(tick.period_ns);
    advance_stream(tick, in.stream, in.stop, dt);
  } else {
    advance(tick);
  }
  if (!state_.q.allFinite() || !state_.qd.allFinite()) {
    // Invariant violation (cannot happen with finite inputs): hold the last finite target, report kFailed.
    counters_.invalid_output.inc();
    state_.q = q_before;
    state_.qd.setZero();
    state_.phase = TrajectoryPhase::kHolding;
    state_.move = MoveKind::kNone;
    state_.stop = StopKind::kNone;
    state_.stream_braking = false;
    if (state_.request_state == RequestState::kActive) state_.request_state = RequestState::kFailed;
    state_.request_status = Status::kFault;
  }
  state_.last_dt_s = to_seconds(tick.now_ns - state_.last_sample_ns);
  state_.last_sample_ns = tick.now_ns;
  return output();
}

void Trajectory::absorb_stall(const Tick& tick) {
  // A gap beyond kMaxPathStepPeriods is slipped: every path clock moves forward by the excess, as if the
  // previous sample had been taken max_step ago, so the motion is delayed rather than jumped.
  const DurationNs max_step = kMaxPathStepPeriods * tick.period_ns;
  const DurationNs gap = tick.now_ns - state_.last_sample_ns;
  if (tick.period_ns <= 0 || gap <= max_step) return;
  const DurationNs slip = gap - max_step;
  state_.move_t0_ns += slip;
  state_.stop_t0_ns += slip;
  state_.last_sample_ns += slip;
  if (state_.phase == TrajectoryPhase::kMoving || state_.phase == TrajectoryPhase::kStopping) {
    counters_.time_slips.inc();
  }
}

void Trajectory::accept(const Tick& tick, const ArmMotionRequest& r, bool safety_stop) {
  if (r.id == 0 || r.id == state_.last_seen_id) return;
  state_.last_seen_id = r.id;
  auto reject = [&](Status why) {
    // A rejected request does not disturb a motion in progress; it only replaces the report.
    state_.request_id = r.id;
    state_.request_state = RequestState::kRejected;
    state_.request_status = why;
    counters_.rejected.inc();
  };
  switch (r.kind) {
    case ArmMotionKind::kStop:
      state_.request_id = r.id;
      state_.request_status = Status::kOk;
      state_.kstop_request = true;
      if (state_.phase == TrajectoryPhase::kMoving) begin_path_stop();
      if (state_.phase == TrajectoryPhase::kStreaming) state_.stream_braking = true;
      state_.request_state =
          state_.phase == TrajectoryPhase::kHolding ? RequestState::kDone : RequestState::kActive;
      return;
    case ArmMotionKind::kJointMove:
    case ArmMotionKind::kCartesianMove: {
      if (safety_stop) return reject(Status::kFault);
      if (state_.phase != TrajectoryPhase::kHolding) return reject(Status::kWouldBlock);
      if (!std::isfinite(r.speed_scale) || !(r.speed_scale > 0.0) || r.speed_scale > 1.0) {
        return reject(Status::kInvalid);
      }
      const Status s = r.kind == ArmMotionKind::kJointMove ? start_joint(tick, r) : start_cartesian(tick, r);
      if (s != Status::kOk) return reject(s);
      state_.request_id = r.id;
      state_.request_status = Status::kOk;
      state_.kstop_request = false;
      return;
    }
    case ArmMotionKind::kNone:
      break;
  }
  reject(Status::kInvalid);
}

Status Trajectory::start_joint(const Tick& tick, const ArmMotionRequest& r) {
  if (!r.joint_goal.allFinite()) return Status::kInvalid;
  if (!ik_.within_limits(r.joint_goal)) return Status::kOutOfRange;
  const JointVec delta = r.joint_goal - state_.q;
  double sd_max = 1e300, sdd_full = 1e300;
  for (int i = 0; i < kNumJoints; ++i) {
    const double d = std::abs(delta(i));
    if (d < kMinPathLength) continue;
    sd_max = std::min(sd_max, config_.joint_speed_max(i) * r.speed_scale / d);
    sdd_full = std::min(sdd_full, config_.joint_accel_max(i) / d);
  }
  const double sdd_max = sdd_full * r.speed_scale;
  state_.q_start = state_.q;
  state_.q_goal = r.joint_goal;
  if (sd_max >= 1e300) {  // already there
    state_.q = r.joint_goal;
    state_.request_state = RequestState::kDone;
    state_.s = 1.0;
    return Status::kOk;
  }
  state_.profile = TrapezoidProfile::plan(1.0, sd_max, sdd_max);
  state_.path_accel = sdd_full;
  state_.move = MoveKind::kJoint;
  state_.stop = StopKind::kNone;
  state_.phase = TrajectoryPhase::kMoving;
  state_.move_t0_ns = tick.now_ns;
  state_.s = 0.0;
  state_.sd = 0.0;
  state_.request_state = RequestState::kActive;
  return Status::kOk;
}

Pose Trajectory::path_pose(double s) const {
  Pose p;
  p.position = state_.pose_start.position + s * (state_.pose_goal.position - state_.pose_start.position);
  p.orientation = state_.pose_start.orientation.slerp(s, state_.pose_goal.orientation).normalized();
  return p;
}

Status Trajectory::start_cartesian(const Tick& tick, const ArmMotionRequest& r) {
  if (!is_valid_pose(r.pose_goal)) return Status::kInvalid;
  state_.pose_start = ik_.kinematics().forward_pose(state_.q);
  state_.pose_goal = r.pose_goal;
  state_.pose_goal.orientation.normalize();
  const double length = (state_.pose_goal.position - state_.pose_start.position).norm();
  const double angle = orientation_distance(state_.pose_goal.orientation, state_.pose_start.orientation);
  if (length < kMinPathLength && angle < kMinPathLength) {
    state_.request_state = RequestState::kDone;
    state_.s = 1.0;
    return Status::kOk;
  }
  // Validate the whole line by a chain of IK solves (bounded: validation_samples * ik.max_iterations).
  JointVec qv = state_.q;
  const int n = config_.validation_samples;
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / static_cast<double>(n);
    const IkResult res = ik_.solve_bounded(path_pose(s), qv, config_.ik.max_iterations);
    if (res.status != Status::kOk) return Status::kOutOfRange;
    if ((res.q - qv).cwiseAbs().maxCoeff() > config_.validation_max_joint_jump_rad)
      return Status::kOutOfRange;
    qv = res.q;
  }
  double sd_max = 1e300, sdd_full = 1e300;
  if (length >= kMinPathLength) {
    sd_max = std::min(sd_max, config_.linear_speed_max_m_s * r.speed_scale / length);
    sdd_full = std::min(sdd_full, config_.linear_accel_max_m_s2 / length);
  }
  if (angle >= kMinPathLength) {
    sd_max = std::min(sd_max, config_.angular_speed_max_rad_s * r.speed_scale / angle);
    sdd_full = std::min(sdd_full, config_.angular_accel_max_rad_s2 / angle);
  }
  state_.profile = TrapezoidProfile::plan(1.0, sd_max, sdd_full * r.speed_scale);
  state_.path_accel = sdd_full;
  state_.move = MoveKind::kCartesian;
  state_.stop = StopKind::kNone;
  state_.phase = TrajectoryPhase::kMoving;
  state_.move_t0_ns = tick.now_ns;
  state_.q_start = state_.q;
  state_.s = 0.0;
  state_.sd = 0.0;
  state_.request_state = RequestState::kActive;
  return Status::kOk;
}

void Trajectory::begin_path_stop() {
  state_.braking = BrakingProfile::plan(state_.s, state_.sd, state_.path_accel);
  state_.stop_t0_ns = state_.last_sample_ns;
  state_.stop = StopKind::kPath;
  state_.phase = TrajectoryPhase::kStopping;
}

void Trajectory::begin_joint_brake() {
  double duration = 0.0;
  for (int i = 0; i < kNumJoints; ++i)
    duration = std::max(duration, std::abs(state_.qd(i)) / config_.joint_accel_max(i));
  state_.brake_v0 = state_.qd;
  state_.brake_decel = duration > 0.0 ? JointVec(state_.qd / duration) : JointVec::Zero();
  state_.brake_duration_s = duration;
  state_.q_start = state_.q;
  state_.stop_t0_ns = state_.last_sample_ns;
  state_.stop = StopKind::kJoint;
  state_.phase = TrajectoryPhase::kStopping;
  state_.request_status = Status::kOutOfRange;
}

bool Trajectory::sample_cartesian(double s, double dt) {
  const Pose target = path_pose(s);
  const IkResult r = ik_.solve_bounded(target, state_.q, config_.ik_iterations_per_tick);
  if (!(r.position_error_m <= config_.tracking_position_tolerance_m) ||
      !(r.orientation_error_rad <= config_.tracking_orientation_tolerance_rad)) {
    counters_.ik_track_lost.inc();
    return false;
  }
  if (dt > 0.0) {
    const JointVec step = (r.q - state_.q).cwiseAbs();
    for (int i = 0; i < kNumJoints; ++i) {
      if (step(i) > config_.joint_speed_max(i) * config_.joint_speed_margin * dt) {
        counters_.joint_speed_exceeded.inc();
        return false;
      }
    }
    const JointVec qd = (r.q - state_.q) / dt;
    const JointVec dqd = (qd - state_.qd).cwiseAbs();
    // Two difference quotients lie (dt_prev + dt) / 2 apart; max(dt_prev, dt) bounds that when ticks are
    // uneven.
    const double spacing = std::max(dt, state_.last_dt_s);
    for (int i = 0; i < kNumJoints; ++i) {
      if (dqd(i) > config_.joint_accel_max(i) * config_.joint_speed_margin * spacing) {
        counters_.joint_accel_exceeded.inc();
        return false;
      }
    }
    state_.qd = qd;
  }
  state_.q = r.q;
  return true;
}

void Trajectory::finish_motion(RequestState final_state) {
  const bool failed = state_.stop == StopKind::kJoint;
  state_.phase = TrajectoryPhase::kHolding;
  state_.qd.setZero();
  state_.sd = 0.0;
  state_.move = MoveKind::kNone;
  state_.stop = StopKind::kNone;
  if (state_.request_state == RequestState::kActive) {
    if (failed) {
      state_.request_state = RequestState::kFailed;
    } else {
      state_.request_state = state_.kstop_request ? RequestState::kDone : final_state;
    }
  }
}

void Trajectory::advance(const Tick& tick) {
  // The time since the last sample, not the nominal period: a late tick advances the path by the time that
  // really passed, and the speed checks divide by that same time (absorb_stall() bounds it).
  double dt = to_seconds(tick.now_ns - state_.last_sample_ns);
  if (!(dt > 0.0)) dt = to_seconds(tick.period_ns);
  if (state_.phase == TrajectoryPhase::kMoving) {
    const double t = to_seconds(tick.now_ns - state_.move_t0_ns);
    const ProfileSample p = state_.profile.at(t);
    const bool end = t >= state_.profile.duration_s();
    if (state_.move == MoveKind::kJoint) {
      const JointVec delta = state_.q_goal - state_.q_start;
      state_.q = end ? state_.q_goal : JointVec(state_.q_start + p.s * delta);
      state_.qd = end ? JointVec::Zero() : JointVec(p.v * delta);
    } else if (!sample_cartesian(end ? 1.0 : p.s, dt)) {
      begin_joint_brake();
      // fall through to the brake below, at this tick
    }
    if (state_.phase == TrajectoryPhase::kMoving) {
      state_.s = end ? 1.0 : p.s;
      state_.sd = end ? 0.0 : p.v;
      if (end) finish_motion(RequestState::kDone);
      return;
    }
  }
  if (state_.phase != TrajectoryPhase::kStopping) return;
  const double tau = to_seconds(tick.now_ns - state_.stop_t0_ns);
  if (state_.stop == StopKind::kPath) {
    const ProfileSample b = state_.braking.at(tau);
    const bool end = tau >= state_.braking.duration_s();
    bool ok = true;
    if (state_.move == MoveKind::kJoint) {
      const JointVec delta = state_.q_goal - state_.q_start;
      state_.q = state_.q_start + b.s * delta;
      state_.qd = b.v * delta;
    } else {
      ok = sample_cartesian(b.s, dt);
      if (!ok) begin_joint_brake();
    }
    if (ok) {
      state_.s = b.s;
      state_.sd = b.v;
      if (end) finish_motion(RequestState::kStopped);
      return;
    }
  }
  // Joint-space brake (the fallback): q(t) = q0 + v0 t - a t^2 / 2, every joint at rest at the same time.
  const double tb = to_seconds(tick.now_ns - state_.stop_t0_ns);
  const double t = std::min(std::max(tb, 0.0), state_.brake_duration_s);
  state_.q = ik_.clamp_to_limits(state_.q_start + state_.brake_v0 * t - 0.5 * t * t * state_.brake_decel);
  state_.qd = state_.brake_v0 - t * state_.brake_decel;
  if (tb >= state_.brake_duration_s) finish_motion(RequestState::kFailed);
}

void Trajectory::advance_stream(const Tick& tick, const ArmStream& stream, bool safety_stop, double dt) {
  const DurationNs age = tick.now_ns - stream.stamp_ns;
  const bool fresh =
      stream.active && age >= 0 && age <= kStreamFreshPeriods * tick.period_ns && stream.qd_rad_s.allFinite();
  if (state_.phase == TrajectoryPhase::kHolding) {
    if (!fresh || safety_stop) return;
    state_.phase = TrajectoryPhase::kStreaming;
    state_.stream_braking = false;
    state_.qd.setZero();
  }
  const bool follow = fresh && !safety_stop && !state_.stream_braking;
  bool limited = false;
  JointVec cmd = JointVec::Zero();
  if (follow) {
    // Speed limits: scale the whole command, so the joint-space direction is kept.
    cmd = stream.qd_rad_s;
    double scale = 1.0;
    for (int i = 0; i < kNumJoints; ++i) {
      const double v = std::abs(cmd(i));
      if (v > config_.joint_speed_max(i)) scale = std::min(scale, config_.joint_speed_max(i) / v);
    }
    if (scale < 1.0) {
      cmd *= scale;
      limited = true;
    }
  }
  // Position limits: a joint may approach a limit no faster than it can still stop before it, counting this
  // tick's step: v dt + v^2 / (2 a) <= d.
  const JointVec& q_min = config_.ik.q_min;
  const JointVec& q_max = config_.ik.q_max;
  auto v_cap = [dt](double a, double d) {
    return a * (std::sqrt(dt * dt + 2.0 * std::max(d, 0.0) / a) - dt);
  };
  for (int i = 0; i < kNumJoints; ++i) {
    const double a = config_.joint_accel_max(i);
    const double v_up = v_cap(a, q_max(i) - state_.q(i));
    const double v_down = v_cap(a, state_.q(i) - q_min(i));
    if (cmd(i) > v_up) {
      cmd(i) = v_up;
      limited = limited || follow;
    } else if (cmd(i) < -v_down) {
      cmd(i) = -v_down;
      limited = limited || follow;
    }
  }
  // Acceleration limits: scale the whole velocity change (a synchronised change, also when braking).
  JointVec dv = cmd - state_.qd;
  double scale = 1.0;
  for (int i = 0; i < kNumJoints; ++i) {
    const double lim = config_.joint_accel_max(i) * dt;
    const double d = std::abs(dv(i));
    if (d > lim) scale = std::min(scale, lim / d);
  }
  if (scale < 1.0) {
    dv *= scale;
    limited = limited || follow;
  }
  JointVec qd = state_.qd + dv;
  JointVec q = state_.q + qd * dt;
  for (int i = 0; i < kNumJoints; ++i) {
    if (q(i) > q_max(i) || q(i) < q_min(i)) {
      q(i) = std::min(std::max(q(i), q_min(i)), q_max(i));
      qd(i) = 0.0;
      limited = limited || follow;
    }
  }
  if (limited) counters_.stream_limited.inc();
  state_.q = q;
  state_.qd = qd;
  if (!follow && (qd.array() == 0.0).all()) {
    // At rest after the stream ended or a stop: hold.
    state_.phase = TrajectoryPhase::kHolding;
    state_.stream_braking = false;
    if (state_.request_state == RequestState::kActive && state_.kstop_request) {
      state_.request_state = RequestState::kDone;
    }
  }
}

TrajectoryOutput Trajectory::output() const {
  TrajectoryOutput o;
  o.phase = state_.phase;
  o.request_id = state_.request_id;
  o.request_state = state_.request_state;
  o.request_status = state_.request_status;
  o.progress = state_.s;
  if (state_.phase == TrajectoryPhase::kUninitialized) return o;
  o.valid = true;
  o.q_target = state_.q;
  o.qd_target = state_.qd;
  o.tcp_target = ik_.kinematics().forward_pose(state_.q);
  return o;
}

}  // namespace gk::fw
