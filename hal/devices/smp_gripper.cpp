#include "hal/devices/smp_gripper.hpp"

#include <cmath>

#include "hal/base/check.hpp"
#include "hal/protocol/smp.hpp"

namespace gk::hal {
namespace {
namespace smp = proto::smp;
}  // namespace

const char* to_string(GripperFault f) {
  switch (f) {
    case GripperFault::kNone:
      return "none";
    case GripperFault::kNoState:
      return "no state frames";
    case GripperFault::kModuleError:
      return "module error";
    case GripperFault::kRebooted:
      return "module rebooted";
  }
  return "unknown";
}

Status SmpGripper::configure(const SmpGripperConfig& config, CanBus& bus) {
  if (config.module == 0 || config.state_period_ns <= 0 ||
      config.stale_timeout_ns <= config.state_period_ns || config.command_timeout_ns <= 0 ||
      !(config.force_constant_n_per_a > 0.0) || !(config.max_current_a > 0.0) ||
      !(config.max_opening_m > 0.0) || !(config.max_speed_m_s > 0.0))
    return Status::kInvalid;
  *this = SmpGripper{};
  config_ = config;
  bus_ = &bus;
  health_.state = DeviceState::kStarting;
  return Status::kOk;
}

Status SmpGripper::add_routes(FrameDispatcher& dispatcher) {
  GK_TRY(dispatcher.add_route(smp::from_module_id(config_.module), 0x7FF, *this));
  return dispatcher.add_route(smp::error_id(config_.module), 0x7FF, *this);
}

void SmpGripper::queue(Slot& slot, std::uint8_t command, double value) {
  slot.command = command;
  slot.value = value;
  slot.queued = true;
  slot.in_flight = false;
  slot.tries = 0;
  slot.result = CommandResult::kPending;
}

bool SmpGripper::transmit(const Slot& slot, TimeNs now) {
  smp::Request r;
  r.command = slot.command;
  r.value = slot.value;
  if (slot.command == smp::cmd::kGetState) r.mode = smp::kModePosition;
  const Expected<CanFrame> f = smp::encode_request(config_.module, r);
  if (!f) return false;
  return send_counted(*bus_, f.value(), now, config_.command_timeout_ns, health_) == Status::kOk;
}

void SmpGripper::service(Slot& slot, TimeNs now) {
  if (slot.queued) {
    slot.queued = false;
    slot.in_flight = true;
    slot.tries = 1;
    slot.deadline_ns = now + config_.command_timeout_ns;
    transmit(slot, now);
    return;
  }
  if (slot.in_flight && now >= slot.deadline_ns) {
    ++health_.timeouts;
    if (slot.tries > config_.command_retries) {
      slot.in_flight = false;
      slot.result = CommandResult::kTimeout;
      return;
    }
    ++slot.tries;
    slot.deadline_ns = now + config_.command_timeout_ns;
    transmit(slot, now);
  }
}

void SmpGripper::complete(std::uint8_t command, CommandResult result) {
  Slot* slots[] = {&stop_, &ack_, &motion_, &subscribe_};
  for (Slot* s : slots) {
    if (s->in_flight && s->command == command) {
      s->in_flight = false;
      s->result = result;
      return;
    }
  }
}

void SmpGripper::step(TimeNs now) {
  if (!bus_) return;
  if (!started_) {
    started_ = true;
    state_.arm(now, config_.stale_timeout_ns);
    queue(subscribe_, smp::cmd::kGetState, to_seconds(config_.state_period_ns));
  }
  service(stop_, now);
  service(ack_, now);
  service(motion_, now);
  service(subscribe_, now);
  if (!running_ && subscribe_.result == CommandResult::kTimeout && fault_ == GripperFault::kNone) {
    fault_ = GripperFault::kNoState;
    ++health_.fault_events;
  }
  // A module that went quiet may have restarted and forgotten the subscription.
  if (running_ && state_.stale() && now >= next_resubscribe_ns_ && !subscribe_.in_flight) {
    queue(subscribe_, smp::cmd::kGetState, to_seconds(config_.state_period_ns));
    next_resubscribe_ns_ = now + config_.stale_timeout_ns;
  }
  refresh(now);
}

void SmpGripper::on_frame(const CanFrame& frame, TimeNs now) {
  const Expected<smp::Reply> r = smp::decode_reply(frame);
  if (!r || r->module != config_.module) {
    ++health_.rx_rejected;
    return;
  }
  ++health_.rx_frames;
  health_.last_rx_ns = now;
  switch (r->kind) {
    case smp::ReplyKind::kOk:
      complete(r->command, CommandResult::kAccepted);
      break;
    case smp::ReplyKind::kMoveTime:
      last_move_time_s_ = r->value;
      complete(smp::cmd::kMovePos, CommandResult::kAccepted);
      break;
    case smp::ReplyKind::kFailed:
      last_reject_code_ = r->error;
      complete(r->command, CommandResult::kRejected);
      break;
    case smp::ReplyKind::kState: {
      complete(smp::cmd::kGetState, CommandResult::kAccepted);
      if (fault_ == GripperFault::kNoState) fault_ = GripperFault::kNone;
      const double pos = r->value;
      if (have_state_) {
        const DurationNs gap = now - last_state_ns_;
        const DurationNs nominal = config_.state_period_ns;
        const DurationNs dt = gap > nominal * 3 / 2 ? gap : nominal;
        feedback_.velocity_m_s = (pos - feedback_.opening_m) / to_seconds(dt);
      }
      have_state_ = true;
      last_state_ns_ = now;
      running_ = true;
      state_.touch(now);
      feedback_.opening_m = pos;
      feedback_.state_bits = r->state;
      const bool referenced = (r->state & smp::state_bit::kReferenced) != 0;
      if (referenced) referencing_ = false;
      if (feedback_.referenced && !referenced && !referencing_ && !rebooted_) {
        rebooted_ = true;
        grip_active_ = false;
        ++health_.fault_events;
      }
      feedback_.referenced = referenced;
      feedback_.moving = (r->state & smp::state_bit::kMoving) != 0;
      if (r->error != smp::error::kNone) feedback_.error_code = r->error;
      feedback_.error = error_latched_ || rebooted_ || (r->state & smp::state_bit::kError) != 0;
      feedback_.last_update_ns = now;
      break;
    }
    case smp::ReplyKind::kMoveBlocked:
      feedback_.blocked = true;
      ++feedback_.blocked_events;
      feedback_.impulse_position_m = r->value;
      feedback_.force_n = grip_active_ ? grip_force_n_ : 0.0;
      break;
    case smp::ReplyKind::kPosReached:
      feedback_.reached = true;
      ++feedback_.reached_events;
      feedback_.impulse_position_m = r->value;
      break;
    case smp::ReplyKind::kError:
      if (!error_latched_ || feedback_.error_code != r->error) ++health_.fault_events;
      error_latched_ = true;
      feedback_.error = true;
      feedback_.error_code = r->error;
      health_.error_code = r->error;
      grip_active_ = false;
      break;
    case smp::ReplyKind::kErrorAcknowledged:
      error_latched_ = false;
      feedback_.error = false;
      feedback_.error_code = 0;
      health_.error_code = 0;
      break;
  }
}

Status SmpGripper::reference() {
  if (!running_) return Status::kFault;
  queue(motion_, smp::cmd::kReference, 0.0);
  referencing_ = true;
  feedback_.blocked = feedback_.reached = false;
  grip_active_ = false;
  return Status::kOk;
}

Status SmpGripper::move_pos(double opening_m, double speed_m_s) {
  if (!std::isfinite(opening_m) || !std::isfinite(speed_m_s) || opening_m < 0.0 ||
      opening_m > config_.max_opening_m || !(speed_m_s > 0.0) || speed_m_s > config_.max_speed_m_s)
    return Status::kInvalid;
  if (!running_ || !feedback_.referenced || feedback_.error) return Status::kFault;
  requested_speed_m_s_ = speed_m_s;
  queue(motion_, smp::cmd::kMovePos, opening_m);
  feedback_.blocked = feedback_.reached = false;
  grip_active_ = false;
  return Status::kOk;
}

Status SmpGripper::move_grip(double force_n) {
  if (!std::isfinite(force_n) || force_n <= 0.0) return Status::kInvalid;
  if (!running_ || !feedback_.referenced || feedback_.error) return Status::kFault;
  double current = force_n / config_.force_constant_n_per_a;
  if (current > config_.max_current_a) current = config_.max_current_a;
  grip_current_a_ = current;
  grip_force_n_ = current * config_.force_constant_n_per_a;
  grip_active_ = true;
  queue(motion_, smp::cmd::kMoveGrip, current);
  feedback_.blocked = feedback_.reached = false;
  return Status::kOk;
}

Status SmpGripper::stop() {
  queue(stop_, smp::cmd::kStop, 0.0);
  // A stop cancels any motion not yet sent.
  if (motion_.queued) {
    motion_.queued = false;
    motion_.result = CommandResult::kNone;
  }
  return Status::kOk;
}

Status SmpGripper::ack() {
  queue(ack_, smp::cmd::kAck, 0.0);
  rebooted_ = false;
  feedback_.error = error_latched_;
  return Status::kOk;
}

void SmpGripper::refresh(TimeNs now) {
  if (state_.update(now)) ++health_.stale_events;
  feedback_.stale = running_ && state_.stale();
  feedback_.force_n = grip_active_ && feedback_.blocked ? grip_force_n_ : 0.0;
  health_.rx_age_ns = state_.age_ns(now);
  health_.bus_state = bus_->error_state().state;
  const GripperFault shown =
      error_latched_ ? GripperFault::kModuleError : (rebooted_ ? GripperFault::kRebooted : fault_);
  health_.fault_reason = static_cast<std::uint8_t>(shown);
  if (shown != GripperFault::kNone) {
    health_.state = DeviceState::kFault;
  } else if (!running_) {
    health_.state = DeviceState::kStarting;
  } else if (state_.stale()) {
    health_.state = DeviceState::kStale;
  } else {
    health_.state = DeviceState::kOperational;
  }
}

}  // namespace gk::hal
