#include "firmware/control/force_stop.hpp"

#include <cmath>

namespace gk::fw {

const char* to_string(GripOutcome o) {
  switch (o) {
    case GripOutcome::kNone:
      return "none";
    case GripOutcome::kPending:
      return "pending";
    case GripOutcome::kBlocked:
      return "blocked";
    case GripOutcome::kReached:
      return "reached";
    case GripOutcome::kEmpty:
      return "empty";
    case GripOutcome::kStable:
      return "stable";
    case GripOutcome::kLost:
      return "lost";
    case GripOutcome::kTimeout:
      return "timeout";
    case GripOutcome::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(ForceStopPhase p) {
  switch (p) {
    case ForceStopPhase::kIdle:
      return "idle";
    case ForceStopPhase::kOpening:
      return "opening";
    case ForceStopPhase::kClosing:
      return "closing";
    case ForceStopPhase::kHolding:
      return "holding";
    case ForceStopPhase::kRechecking:
      return "rechecking";
    case ForceStopPhase::kStopped:
      return "stopped";
    case ForceStopPhase::kFault:
      return "fault";
  }
  return "unknown";
}

ForceStop::ForceStop() {
  (void)configure(ForceStopConfig{});
}

ForceStop::ForceStop(const ForceStopConfig& config) {
  if (configure(config) != Status::kOk) (void)configure(ForceStopConfig{});
}

Status ForceStop::configure(const ForceStopConfig& c) {
  const ForceStopPhase p = state_.phase;
  if (p == ForceStopPhase::kOpening || p == ForceStopPhase::kClosing || p == ForceStopPhase::kRechecking) {
    return Status::kWouldBlock;
  }
  const bool positive = c.stroke_m > 0.0 && c.speed_max_m_s > 0.0 && c.closing_speed_m_s > 0.0 &&
                        c.opening_speed_m_s > 0.0 && c.force_limit_max_n > 0.0 && c.newton_per_amp > 0.0 &&
                        c.position_tolerance_m > 0.0 && c.still_speed_m_s > 0.0 &&
                        c.progress_window_s > 0.0 && c.progress_min_m > 0.0 && c.close_timeout_s > 0.0 &&
                        c.open_timeout_s > 0.0 && c.recheck_window_s > 0.0 && c.stale_timeout_s > 0.0;
  if (!positive) return Status::kInvalid;  // also rejects NaN
  if (!(c.closed_width_m >= 0.0 && c.closed_width_m < c.stroke_m) || !(c.start_grace_s >= 0.0) ||
      !(c.contact_force_n >= 0.0) || !(c.shrink_tolerance_m >= 0.0)) {
    return Status::kInvalid;
  }
  if (c.closing_speed_m_s > c.speed_max_m_s || c.opening_speed_m_s > c.speed_max_m_s) return Status::kInvalid;
  if (!(c.blocked_force_ratio > 0.0 && c.blocked_force_ratio <= 1.0) ||
      !(c.hold_force_ratio >= 0.0 && c.hold_force_ratio <= 1.0) || c.force_debounce_samples < 1) {
    return Status::kInvalid;
  }
  config_ = c;
  progress_window_ns_ = from_seconds(c.progress_window_s);
  start_grace_ns_ = from_seconds(c.start_grace_s);
  close_timeout_ns_ = from_seconds(c.close_timeout_s);
  open_timeout_ns_ = from_seconds(c.open_timeout_s);
  recheck_window_ns_ = from_seconds(c.recheck_window_s);
  stale_timeout_ns_ = from_seconds(c.stale_timeout_s);
  return Status::kOk;
}

bool ForceStop::closed(double opening) const {
  return opening <= config_.closed_width_m + config_.position_tolerance_m;
}

void ForceStop::set_intent(GripperIntentKind kind, double force_n, double width_m, double speed_m_s) {
  GripperIntent& i = state_.intent;
  if (i.kind == kind && i.force_limit_n == force_n && i.width_m == width_m && i.speed_m_s == speed_m_s)
    return;
  i.kind = kind;
  i.force_limit_n = force_n;
  i.current_limit_a = force_n / config_.newton_per_amp;
  i.width_m = width_m;
  i.speed_m_s = speed_m_s;
  ++i.seq;
}

void ForceStop::keep_grip_intent() {
  const ForceStopPhase p = state_.phase;
  if (p == ForceStopPhase::kClosing || p == ForceStopPhase::kHolding || p == ForceStopPhase::kRechecking ||
      state_.grasped) {
    set_intent(GripperIntentKind::kHold, state_.force_limit_n, 0.0, 0.0);
  } else {
    set_intent(GripperIntentKind::kStop, 0.0, 0.0, 0.0);
  }
}

void ForceStop::finish(ForceStopPhase phase, GripOutcome outcome) {
  state_.phase = phase;
  state_.outcome = outcome;
}

ForceStopOutput ForceStop::step(const Tick& tick, const ForceStopInput& in) {
  bool fresh = in.valid;
  if (fresh) {
    const bool finite =
        std::isfinite(in.opening_m) && std::isfinite(in.velocity_m_s) && std::isfinite(in.force_n);
    const double slack = 0.005;  // m: readings slightly outside the stroke are still plausible
    const bool plausible = finite && in.opening_m > -slack && in.opening_m < config_.stroke_m + slack;
    if (!plausible) {
      counters_.invalid_samples.inc();
      fresh = false;
    }
  }
  if (fresh) {
    state_.opening_m = in.opening_m;
    state_.velocity_m_s = in.velocity_m_s;
    state_.force_n = in.force_n < 0.0 ? 0.0 : in.force_n;
    state_.last_valid_ns = tick.now_ns;
    state_.ever_valid = true;
  }
  accept(tick, in.command, fresh);
  if (fresh) {
    // Impulses are only meaningful with the sample they came with.
    const ForceStopPhase p = state_.phase;
    if (p == ForceStopPhase::kOpening) {
      const bool at = std::abs(state_.opening_m - state_.target_width_m) <= config_.position_tolerance_m &&
                      std::abs(state_.velocity_m_s) <= config_.still_speed_m_s;
      if (in.reached_impulse || at) {
        finish(ForceStopPhase::kIdle, GripOutcome::kReached);
      } else if (in.blocked_impulse) {
        set_intent(GripperIntentKind::kStop, 0.0, 0.0, 0.0);
        finish(ForceStopPhase::kStopped, GripOutcome::kBlocked);
      }
    } else if (p == ForceStopPhase::kClosing) {
      // Blocked / reached decisions use this tick's impulses.
      const bool at_force = state_.force_n >= config_.blocked_force_ratio * state_.force_limit_n;
      state_.force_count = at_force ? state_.force_count + 1 : 0;
      bool stalled = false;
      if (tick.now_ns - state_.phase_t0_ns < start_grace_ns_) {
        state_.window_t0_ns = tick.now_ns;
        state_.window_opening_m = state_.opening_m;
      } else if (tick.now_ns - state_.window_t0_ns >= progress_window_ns_) {
        stalled = state_.window_opening_m - state_.opening_m < config_.progress_min_m;
        state_.window_t0_ns = tick.now_ns;
        state_.window_opening_m = state_.opening_m;
      }
      const bool contact = state_.force_n >= config_.contact_force_n;
      const bool blocked = state_.force_count >= config_.force_debounce_samples || in.blocked_impulse ||
                           (stalled && (contact || closed(state_.opening_m)));
      const bool at_target =
          in.reached_impulse || (state_.opening_m <= state_.target_width_m + config_.position_tolerance_m &&
                                 std::abs(state_.velocity_m_s) <= config_.still_speed_m_s);
      if (blocked || at_target) {
        if (closed(state_.opening_m)) {
          state_.grasped = false;
          set_intent(GripperIntentKind::kHold, state_.force_limit_n, 0.0, 0.0);  // thin object: never release
          finish(ForceStopPhase::kStopped, GripOutcome::kEmpty);
        } else if (blocked || contact) {
          state_.grasped = true;
          state_.grip_ok = true;
          state_.grasp_width_m = state_.opening_m;
          state_.grasp_force_n = state_.force_n;
          set_intent(GripperIntentKind::kHold, state_.force_limit_n, 0.0, 0.0);
          finish(ForceStopPhase::kHolding, GripOutcome::kBlocked);
        } else {
          set_intent(GripperIntentKind::kHold, state_.force_limit_n, 0.0, 0.0);
          finish(ForceStopPhase::kStopped, GripOutcome::kReached);
        }
      }
    } else if (p == ForceStopPhase::kHolding || p == ForceStopPhase::kRechecking) {
      const bool bad = state_.grasp_width_m - state_.opening_m > config_.shrink_tolerance_m ||
                       state_.force_n < config_.hold_force_ratio * state_.force_limit_n;
      state_.grip_ok = !bad;
      if (bad) counters_.slips.inc();
      state_.bad_count = bad ? state_.bad_count + 1 : 0;
      if (p == ForceStopPhase::kRechecking) evaluate_recheck(tick);
    }
  }
  evaluate(tick, fresh);
  return output();
}

void ForceStop::evaluate_recheck(const Tick& tick) {
  GripOutcome verdict = GripOutcome::kNone;
  if (state_.bad_count >= config_.force_debounce_samples) {
    verdict = GripOutcome::kLost;
    state_.grasped = false;
    state_.grip_ok = false;
    set_intent(GripperIntentKind::kHold, state_.force_limit_n, 0.0, 0.0);  // never open on its own
    finish(ForceStopPhase::kStopped, GripOutcome::kLost);
  } else if (tick.now_ns - state_.phase_t0_ns >= recheck_window_ns_) {
    verdict = GripOutcome::kStable;
    finish(ForceStopPhase::kHolding, GripOutcome::kStable);
  }
  if (verdict == GripOutcome::kNone) return;
  if (state_.stage == RecheckStage::kAfterLift) {
    state_.after_lift = verdict;
  } else {
    state_.after_home = verdict;
  }
}

// Timeouts and staleness (run every tick, fresh or not).
void ForceStop::evaluate(const Tick& tick, bool fresh) {
  const ForceStopPhase p = state_.phase;
  const bool active = p == ForceStopPhase::kOpening || p == ForceStopPhase::kClosing ||
                      p == ForceStopPhase::kRechecking || p == ForceStopPhase::kHolding;
  if (!fresh && active) {
    const TimeNs since = state_.ever_valid ? state_.last_valid_ns : state_.phase_t0_ns;
    if (tick.now_ns - since > stale_timeout_ns_) {
      counters_.faults.inc();
      keep_grip_intent();
      if (p != ForceStopPhase::kHolding) state_.outcome = GripOutcome::kFault;
      state_.status = Status::kFault;
      state_.phase = ForceStopPhase::kFault;
      state_.grip_ok = false;
      return;
    }
  }
  const DurationNs elapsed = tick.now_ns - state_.phase_t0_ns;
  if (p == ForceStopPhase::kOpening && elapsed > open_timeout_ns_) {
    set_intent(GripperIntentKind::kStop, 0.0, 0.0, 0.0);
    finish(ForceStopPhase::kStopped, GripOutcome::kTimeout);
  } else if (p == ForceStopPhase::kClosing && elapsed > close_timeout_ns_) {
    state_.grasped = state_.force_n >= config_.contact_force_n && !closed(state_.opening_m);
    set_intent(GripperIntentKind::kHold, state_.force_limit_n, 0.0, 0.0);
    finish(ForceStopPhase::kStopped, GripOutcome::kTimeout);
  }
}

void ForceStop::accept(const Tick& tick, const ForceStopCommand& c, bool fresh) {
  if (c.id == 0 || c.id == state_.last_seen_id) return;
  state_.last_seen_id = c.id;
  state_.command_id = c.id;
  auto reject = [&](Status why) {
    counters_.rejected_commands.inc();
    state_.outcome = GripOutcome::kFault;
    state_.status = why;
  };
  const bool stale = !state_.ever_valid || (!fresh && tick.now_ns - state_.last_valid_ns > stale_timeout_ns_);
  if (stale && c.kind != ForceStopCommandKind::kHold && c.kind != ForceStopCommandKind::kStop) {
    return reject(Status::kFault);
  }
  state_.status = Status::kOk;
  switch (c.kind) {
    case ForceStopCommandKind::kOpen:
      if (!(c.width_m >= 0.0 && c.width_m <= config_.stroke_m)) return reject(Status::kInvalid);
      state_.phase = ForceStopPhase::kOpening;
      state_.outcome = GripOutcome::kPending;
      state_.target_width_m = c.width_m;
      state_.phase_t0_ns = tick.now_ns;
      state_.grasped = false;
      state_.grip_ok = false;
      state_.after_lift = state_.after_home = GripOutcome::kNone;
      set_intent(GripperIntentKind::kOpen, 0.0, c.width_m, config_.opening_speed_m_s);
      return;
    case ForceStopCommandKind::kGrasp:
      if (!(c.force_limit_n > 0.0 && c.force_limit_n <= config_.force_limit_max_n) ||
          !(c.width_m >= 0.0 && c.width_m < config_.stroke_m)) {
        return reject(Status::kInvalid);
      }
      state_.phase = ForceStopPhase::kClosing;
      state_.outcome = GripOutcome::kPending;
      state_.force_limit_n = c.force_limit_n;
      state_.target_width_m = c.width_m;
      state_.phase_t0_ns = tick.now_ns;
      state_.window_t0_ns = tick.now_ns;
      state_.window_opening_m = state_.opening_m;
      state_.force_count = 0;
      state_.grasped = false;
      state_.grip_ok = false;
      state_.grasp_width_m = 0.0;
      state_.grasp_force_n = 0.0;
      state_.after_lift = state_.after_home = GripOutcome::kNone;
      set_intent(GripperIntentKind::kMoveGrip, c.force_limit_n, c.width_m, config_.closing_speed_m_s);
      return;
    case ForceStopCommandKind::kRecheck:
      if (state_.phase == ForceStopPhase::kHolding && state_.grasped) {
        state_.phase = ForceStopPhase::kRechecking;
        state_.outcome = GripOutcome::kPending;
        state_.stage = c.stage;
        state_.bad_count = 0;
        state_.phase_t0_ns = tick.now_ns;
      } else {
        state_.outcome = GripOutcome::kLost;  // nothing held
        if (c.stage == RecheckStage::kAfterLift) {
          state_.after_lift = GripOutcome::kLost;
        } else {
          state_.after_home = GripOutcome::kLost;
        }
      }
      return;
    case ForceStopCommandKind::kHold:
      // A close in progress continues (it ends holding); holding and rechecking go on; anything else stops.
      if (state_.phase != ForceStopPhase::kClosing && state_.phase != ForceStopPhase::kHolding &&
          state_.phase != ForceStopPhase::kRechecking) {
        keep_grip_intent();
        if (state_.phase == ForceStopPhase::kOpening) state_.phase = ForceStopPhase::kStopped;
        state_.outcome = GripOutcome::kNone;
      }
      return;
    case ForceStopCommandKind::kStop:
      set_intent(GripperIntentKind::kStop, 0.0, 0.0, 0.0);
      state_.phase = ForceStopPhase::kStopped;
      state_.outcome = GripOutcome::kNone;
      state_.grasped = false;
      state_.grip_ok = false;
      return;
    case ForceStopCommandKind::kNone:
      break;
  }
  reject(Status::kInvalid);
}

ForceStopOutput ForceStop::output() const {
  ForceStopOutput o;
  o.intent = state_.intent;
  o.phase = state_.phase;
  o.command_id = state_.command_id;
  o.outcome = state_.outcome;
  o.status = state_.status;
  o.grasped = state_.grasped;
  o.grip_ok = state_.grip_ok;
  o.grasp_width_m = state_.grasp_width_m;
  o.grasp_force_n = state_.grasp_force_n;
  o.after_lift = state_.after_lift;
  o.after_home = state_.after_home;
  return o;
}

}  // namespace gk::fw
