#include "sim/devices/smp_gripper.hpp"

#include <algorithm>
#include <cmath>

#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace smp = proto::smp;

namespace {

// Standard SMP framing on a request id (what decode_request checks before the parameters).
bool well_framed(const hal::CanFrame& f) {
  if (f.extended || f.rtr || f.error || f.fd || f.len < 2 || f.len > 8) return false;
  const std::uint8_t dlen = f.data[0];
  return dlen >= 1 && dlen <= smp::kMaxDLen && dlen + 1 <= f.len;
}

double trapezoid_time(double distance, double v, double a) {
  if (distance <= 0.0) return 0.0;
  if (v <= 0.0 || a <= 0.0) return 0.0;
  if (distance >= v * v / a) return distance / v + v / a;
  return 2.0 * std::sqrt(distance / a);
}

}  // namespace

SmpGripper::SmpGripper(hal::CanBus& port, Plant& plant, const SmpGripperConfig& config)
    : EmulatedDevice(port, "gripper"), plant_(plant), config_(config), noise_(config.seed) {
  max_opening_ = plant_.config().gripper.max_opening_m;
}

void SmpGripper::power_on(TimeNs now) {
  powered_ = true;
  referenced_ = config_.start_referenced;
  error_ = 0;
  estop_ = false;
  state_period_ = 0;
  next_state_ = now;
  move_end_ = position_reached_ = false;
  start(Motion::kIdle, now);
}

double SmpGripper::position_m() const {
  return plant_.gripper_opening_m();
}

std::uint8_t SmpGripper::state_bits() const {
  std::uint8_t s = 0;
  if (referenced_) s |= smp::state_bit::kReferenced;
  const bool moving = motion_ == Motion::kReference || motion_ == Motion::kPosition ||
                      motion_ == Motion::kCurrent || motion_ == Motion::kGrip ||
                      (motion_ == Motion::kVelocity && target_ != 0.0);
  if (moving) s |= smp::state_bit::kMoving;
  if (error_ != 0) s |= smp::state_bit::kError;
  if (motion_ == Motion::kIdle) s |= smp::state_bit::kBrake;
  if (move_end_) s |= smp::state_bit::kMoveEnd;
  if (position_reached_) s |= smp::state_bit::kPositionReached;
  return s;
}

void SmpGripper::hold_here() {
  plant_.command_gripper_position(plant_.gripper_opening_m(), config_.max_velocity_m_s,
                                  config_.nominal_current_a);
}

void SmpGripper::start(Motion m, TimeNs now) {
  motion_ = m;
  motion_since_ = now;
  slow_since_ = -1;
  if (m != Motion::kIdle && m != Motion::kHold) move_end_ = position_reached_ = false;
  switch (m) {
    case Motion::kIdle:
      hold_here();
      break;
    case Motion::kReference:
      plant_.command_gripper_position(max_opening_, config_.reference_velocity_m_s,
                                      config_.nominal_current_a);
      break;
    case Motion::kPosition:
      plant_.command_gripper_position(target_, config_.max_velocity_m_s, config_.nominal_current_a);
      break;
    case Motion::kVelocity:
      plant_.command_gripper_velocity(target_, config_.nominal_current_a);
      break;
    case Motion::kCurrent:
      plant_.set_gripper_current(target_);
      break;
    case Motion::kGrip: {
      const double direction = target_ >= 0.0 ? -1.0 : 1.0;  // positive current closes
      plant_.command_gripper_velocity(direction * config_.grip_velocity_m_s, std::fabs(target_));
      break;
    }
    case Motion::kHold:
      if (hold_current_ != 0.0)
        plant_.set_gripper_current(hold_current_);
      else
        hold_here();
      break;
  }
}

void SmpGripper::reply_ok(std::uint8_t command) {
  const Expected<hal::CanFrame> f = smp::ok(config_.module, command);
  if (f) send(*f);
}

void SmpGripper::reply_failed(std::uint8_t command, std::uint8_t code) {
  const Expected<hal::CanFrame> f = smp::failed(config_.module, command, code);
  if (f) send(*f);
}

void SmpGripper::send_state() {
  const double pos = std::max(0.0, position_m() + noise_.gaussian(config_.position_noise_m));
  const Expected<hal::CanFrame> f = smp::state(config_.module, pos, state_bits(), error_);
  if (f) send(*f);
}

void SmpGripper::impulse_blocked() {
  move_end_ = true;
  const Expected<hal::CanFrame> f = smp::move_blocked(config_.module, std::max(0.0, position_m()));
  if (f) send(*f);
}

void SmpGripper::impulse_reached() {
  move_end_ = true;
  position_reached_ = true;
  const Expected<hal::CanFrame> f = smp::pos_reached(config_.module, std::max(0.0, position_m()));
  if (f) send(*f);
}

void SmpGripper::latch_error(std::uint8_t code, TimeNs now) {
  error_ = code;
  if (motion_ != Motion::kHold) start(Motion::kIdle, now);
  const Expected<hal::CanFrame> f = smp::error_impulse(config_.module, code);
  if (f) send(*f);
  next_error_impulse_ = now + from_seconds(config_.error_repeat_s);
}

void SmpGripper::set_emergency_stop(bool active, TimeNs now) {
  estop_ = active;
  if (active && powered_) latch_error(smp::error::kEmergencyStop, now);
}

bool SmpGripper::refuse_motion(std::uint8_t command) {
  if (error_ != 0) {
    reply_failed(command, error_);
    return true;
  }
  if (!referenced_) {
    reply_failed(command, smp::error::kInitialize);
    return true;
  }
  return false;
}

void SmpGripper::on_request(const smp::Request& r, TimeNs now) {
  switch (r.command) {
    case smp::cmd::kReference:
      if (error_ != 0) {
        reply_failed(r.command, error_);
        return;
      }
      reply_ok(r.command);
      target_ = max_opening_;
      start(Motion::kReference, now);
      return;
    case smp::cmd::kMovePos: {
      if (refuse_motion(r.command)) return;
      if (r.value < 0.0) {
        reply_failed(r.command, smp::error::kSoftLow);
        return;
      }
      if (r.value > max_opening_ + 1e-6) {
        reply_failed(r.command, smp::error::kSoftHigh);
        return;
      }
      target_ = r.value;
      const double t = trapezoid_time(std::fabs(r.value - position_m()), config_.max_velocity_m_s,
                                      config_.acceleration_m_s2);
      const Expected<hal::CanFrame> f = smp::move_time(config_.module, t);
      if (f) send(*f);
      start(Motion::kPosition, now);
      return;
    }
    case smp::cmd::kMoveVel:
      if (refuse_motion(r.command)) return;
      if (std::fabs(r.value) > config_.max_velocity_m_s * 1.001) {
        reply_failed(r.command, smp::error::kTooFast);
        return;
      }
      reply_ok(r.command);
      target_ = r.value;
      start(Motion::kVelocity, now);
      return;
    case smp::cmd::kMoveCur:
      if (refuse_motion(r.command)) return;
      reply_ok(r.command);
      target_ = std::clamp(r.value, -config_.max_current_a, config_.max_current_a);
      start(Motion::kCurrent, now);
      return;
    case smp::cmd::kMoveGrip:
      if (refuse_motion(r.command)) return;
      reply_ok(r.command);
      target_ = std::clamp(r.value, -config_.max_current_a, config_.max_current_a);
      start(Motion::kGrip, now);
      return;
    case smp::cmd::kStop:
      reply_ok(r.command);
      hold_current_ = 0.0;
      start(Motion::kIdle, now);
      return;
    case smp::cmd::kAck:
      if (estop_) {
        reply_failed(r.command, smp::error::kEmergencyStop);
        return;
      }
      reply_ok(r.command);
      if (error_ != 0) {
        error_ = 0;
        const Expected<hal::CanFrame> f = smp::encode_reply(
            config_.module, {0, smp::ReplyKind::kErrorAcknowledged, smp::cmd::kErrorAcknowledged});
        if (f) send(*f);
      }
      return;
    case smp::cmd::kEmergencyStop:
      reply_ok(r.command);
      latch_error(smp::error::kEmergencyStop, now);
      return;
    case smp::cmd::kGetState:
      send_state();
      if (r.value > 0.0) {
        state_period_ = std::max<DurationNs>(ms(1), from_seconds(r.value));
        next_state_ = now + state_period_;
      } else {
        state_period_ = 0;
      }
      return;
    default:
      reply_failed(r.command, smp::error::kInvalidPhrase);
      return;
  }
}

void SmpGripper::handle(const hal::CanFrame& f, TimeNs now) {
  if (f.extended || f.error || f.fd || f.id != smp::to_module_id(config_.module)) {
    counters_.rx_ignored.inc();
    return;
  }
  if (!well_framed(f)) {
    counters_.rx_malformed.inc();
    return;
  }
  const Expected<smp::Request> r = smp::decode_request(f);
  if (!r) {
    counters_.rx_malformed.inc();
    reply_failed(f.data[1], smp::error::kInvalidPhrase);  // unknown command or wrong parameter length
    return;
  }
  on_request(*r, now);
}

void SmpGripper::supervise(const Tick& tick) {
  const TimeNs t = tick.now_ns + tick.period_ns;
  const double opening = plant_.gripper_opening_m();
  const double v = plant_.gripper_velocity();
  const double current = std::fabs(plant_.gripper_current_a());
  const bool slow = std::fabs(v) < config_.blocked_velocity_m_s;
  const DurationNs debounce = from_seconds(config_.blocked_time_s);
  // True once `condition` held for the debounce time.
  const auto debounced = [&](bool condition) {
    if (!condition) {
      slow_since_ = -1;
      return false;
    }
    if (slow_since_ < 0) slow_since_ = t;
    return t - slow_since_ >= debounce;
  };
  switch (motion_) {
    case Motion::kIdle:
    case Motion::kHold:
      return;
    case Motion::kReference:
    case Motion::kPosition: {
      if (std::fabs(opening - target_) <= config_.position_tolerance_m && slow) {
        if (motion_ == Motion::kReference) referenced_ = true;
        impulse_reached();
        motion_ = Motion::kIdle;  // the position servo keeps holding the target
        return;
      }
      if (debounced(slow && current >= 0.9 * config_.nominal_current_a)) {
        impulse_blocked();
        hold_current_ = 0.0;
        start(Motion::kHold, t);
        move_end_ = true;
      }
      return;
    }
    case Motion::kVelocity:
      if (target_ == 0.0) return;
      // Soft limits: the module stops at either end of its stroke (the motion counts as aborted).
      if ((target_ > 0.0 && opening >= max_opening_ - config_.position_tolerance_m) ||
          (target_ < 0.0 && opening <= config_.position_tolerance_m)) {
        plant_.command_gripper_position(target_ > 0.0 ? max_opening_ : 0.0, config_.max_velocity_m_s,
                                        config_.nominal_current_a);
        impulse_blocked();
        hold_current_ = 0.0;
        motion_ = Motion::kHold;
        move_end_ = true;
        return;
      }
      if (debounced(slow && t - motion_since_ >= debounce)) {
        impulse_blocked();
        hold_current_ = 0.0;
        start(Motion::kHold, t);
        move_end_ = true;
      }
      return;
    case Motion::kCurrent:
      if (debounced(slow && t - motion_since_ >= debounce)) {
        impulse_blocked();
        hold_current_ = target_;
        start(Motion::kHold, t);
        move_end_ = true;
      }
      return;
    case Motion::kGrip: {
      const double limit = std::fabs(target_);
      if (!debounced(slow && t - motion_since_ >= debounce && current >= 0.8 * limit)) return;
      // Blocked either by an object or, with nothing in the jaws, by the end stop: MOVE_BLOCKED with the
      // position in both cases (docs/can-protocol.md 5); the position tells them apart.
      impulse_blocked();
      hold_current_ = target_;
      start(Motion::kHold, t);
      move_end_ = true;
      return;
    }
  }
}

void SmpGripper::step(const Tick& tick) {
  hal::CanFrame f;
  while (receive(f)) {
    if (!powered_) {
      counters_.rx_ignored.inc();
      continue;
    }
    handle(f, tick.now_ns);
  }
}

void SmpGripper::publish(const Tick& tick) {
  if (!powered_) return;
  supervise(tick);
  const TimeNs now = tick.now_ns;
  if (state_period_ > 0 && now >= next_state_) {
    send_state();
    next_state_ += state_period_;
    if (next_state_ <= now) next_state_ = now + state_period_;
  }
  if (error_ != 0 && config_.error_repeat_s > 0.0 && now >= next_error_impulse_) {
    const Expected<hal::CanFrame> f = smp::error_impulse(config_.module, error_);
    if (f) send(*f);
    next_error_impulse_ = now + from_seconds(config_.error_repeat_s);
  }
}

}  // namespace gk::sim
