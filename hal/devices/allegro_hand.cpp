#include "hal/devices/allegro_hand.hpp"

#include <cmath>

#include "hal/protocol/tactile.hpp"

namespace gk::hal {
namespace {
namespace al = proto::allegro;
namespace tc = proto::tactile;
}  // namespace

const char* to_string(HandFault f) {
  switch (f) {
    case HandFault::kNone:
      return "none";
    case HandFault::kNoInfo:
      return "no INFO reply";
    case HandFault::kTemperature:
      return "temperature fault";
    case HandFault::kRebooted:
      return "hand rebooted";
  }
  return "unknown";
}

Status AllegroHand::configure(const AllegroHandConfig& config, CanBus& bus) {
  if (config.device > al::kMaxDevice || config.period_ms == 0 || config.stale_timeout_ns <= 0 ||
      config.tactile_stale_timeout_ns <= 0 || config.init_timeout_ns <= 0 || config.info_poll_ns <= 0 ||
      !(config.torque_limit >= 0.0))
    return Status::kInvalid;
  *this = AllegroHand{};
  config_ = config;
  bus_ = &bus;
  health_.state = DeviceState::kStarting;
  for (TactilePad& p : feedback_.tactile) p.stale = true;
  return Status::kOk;
}

Status AllegroHand::send(const CanFrame& frame, TimeNs now) {
  return send_counted(*bus_, frame, now, ms(config_.period_ms), health_);
}

void AllegroHand::step(TimeNs now) {
  if (!bus_) return;
  if (!started_) {
    started_ = true;
    positions_.arm(now, config_.stale_timeout_ns);
    for (Freshness& p : pads_) p.arm(now, config_.tactile_stale_timeout_ns);
  }
  switch (phase_) {
    case HandPhase::kInit:
      send(al::encode_system_off(config_.device), now);
      send(al::encode_info_request(config_.device), now);
      deadline_ns_ = now + config_.init_timeout_ns;
      tries_ = 1;
      phase_ = HandPhase::kWaitInfo;
      break;
    case HandPhase::kWaitInfo:
      if (have_info_) {
        al::Period period;
        period.position_ms = config_.period_ms;
        send(al::encode_set_period(period, config_.device), now);
        if (config_.servo_on_at_start) {
          servo_cmd_ = true;
          send(al::encode_system_on(config_.device), now);
        }
        phase_ = HandPhase::kRunning;
        positions_.arm(now, config_.stale_timeout_ns);
        next_info_poll_ns_ = now + config_.info_poll_ns;
      } else if (now >= deadline_ns_) {
        ++health_.timeouts;
        if (tries_ > config_.init_retries) {
          phase_ = HandPhase::kFailed;
          fault_ = HandFault::kNoInfo;
          ++health_.fault_events;
        } else {
          send(al::encode_info_request(config_.device), now);
          deadline_ns_ = now + config_.init_timeout_ns;
          ++tries_;
        }
      }
      break;
    case HandPhase::kRunning:
      if (servo_pending_) {
        send(servo_cmd_ ? al::encode_system_on(config_.device) : al::encode_system_off(config_.device), now);
        servo_pending_ = false;
      }
      if (now >= next_info_poll_ns_) {
        send(al::encode_info_request(config_.device), now);
        next_info_poll_ns_ = now + config_.info_poll_ns;
      }
      break;
    case HandPhase::kFailed:
      break;
  }
  refresh(now);
}

void AllegroHand::on_info(const al::HandInfo& info) {
  info_ = info;
  if (!have_info_) scaling_.scale = al::torque_scale_for(info.hw_version);
  have_info_ = true;
  feedback_.status = info.status;
  feedback_.servo_on = info.servo_on();
  feedback_.comm_timeout = info.communication_timeout();
  feedback_.temperature_fault = info.temperature_fault() || info.palm_temperature_fault();
  // Rebooted: silent, servo off although commanded on, and not the hand's own communication timeout.
  if (phase_ == HandPhase::kRunning && have_set_ && positions_.stale() && servo_cmd_ && !servo_pending_ &&
      !info.servo_on() && !info.communication_timeout() && fault_ == HandFault::kNone) {
    fault_ = HandFault::kRebooted;
    ++health_.fault_events;
  }
  if (feedback_.temperature_fault && fault_ == HandFault::kNone) {
    fault_ = HandFault::kTemperature;
    ++health_.fault_events;
    health_.error_code = info.status;
  }
}

void AllegroHand::send_torques(TimeNs now) {
  const bool drive = servo_cmd_ && fault_ == HandFault::kNone && !positions_.stale();
  for (std::uint8_t f = 0; f < kHandFingers; ++f) {
    al::FingerTorques t;
    t.device = config_.device;
    t.finger = f;
    for (std::size_t k = 0; k < kHandJointsPerFinger; ++k) {
      const double tau = drive ? torque_cmd_[f * kHandJointsPerFinger + k] : 0.0;
      t.torque[k] = tau > config_.torque_limit ? config_.torque_limit
                                               : (tau < -config_.torque_limit ? -config_.torque_limit : tau);
    }
    const Expected<CanFrame> frame = al::encode_torques(t, scaling_);
    if (frame) send(frame.value(), now);
  }
  ++torque_sets_;
}

void AllegroHand::on_frame(const CanFrame& frame, TimeNs now) {
  if (frame.extended || frame.error) return;
  if (al::split_id(frame.id).device != config_.device) return;
  switch (al::classify(frame)) {
    case al::Kind::kHandInfo: {
      const Expected<al::HandInfo> info = al::decode_info(frame);
      if (!info) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      on_info(info.value());
      return;
    }
    case al::Kind::kPosition: {
      const Expected<al::FingerPositions> p = al::decode_positions(frame);
      if (!p) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      if (phase_ != HandPhase::kRunning) return;
      const std::uint8_t bit = static_cast<std::uint8_t>(1u << p->finger);
      if (mask_ & bit) {
        ++partial_sets_;  // a finger repeated: the previous set lost a frame; start over with this one
        mask_ = 0;
      }
      mask_ |= bit;
      for (std::size_t k = 0; k < kHandJointsPerFinger; ++k)
        pending_[p->finger * kHandJointsPerFinger + k] = p->rad[k];
      if (mask_ != 0x0F) return;
      mask_ = 0;
      const DurationNs nominal = ms(config_.period_ms);
      const DurationNs gap = now - last_set_ns_;
      const DurationNs dt = (gap > nominal * 3 / 2) ? gap : nominal;
      for (std::size_t i = 0; i < kHandJoints; ++i) {
        if (have_set_)
          feedback_.velocity_rad_s[i] = (pending_[i] - feedback_.position_rad[i]) / to_seconds(dt);
        feedback_.position_rad[i] = pending_[i];
      }
      have_set_ = true;
      last_set_ns_ = now;
      feedback_.last_update_ns = now;
      positions_.touch(now);
      ++cycles_;
      send_torques(now);
      return;
    }
    case al::Kind::kTactile: {
      const Expected<tc::Tip> tip = tc::decode(frame);
      if (!tip) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      TactilePad& pad = feedback_.tactile[tip->finger];
      pad.fault = tip->fault;
      pad.contact = tip->contact && !tip->fault;
      pad.saturated = tip->saturated;
      pad.location_m = {tip->u_m, tip->v_m};
      pad.normal_force_n = tip->normal_force_n;
      pad.last_update_ns = now;
      pad.stale = false;
      pads_[tip->finger].touch(now);
      return;
    }
    default:
      return;  // our own commands, temperature/IMU replies we do not request
  }
}

Status AllegroHand::servo_on() {
  if (fault_ != HandFault::kNone) return Status::kFault;
  servo_cmd_ = true;
  servo_pending_ = true;
  return Status::kOk;
}

Status AllegroHand::fault_reset() {
  if (fault_ == HandFault::kNone && phase_ != HandPhase::kFailed) return Status::kOk;
  fault_ = HandFault::kNone;
  health_.error_code = 0;
  phase_ = HandPhase::kInit;
  have_set_ = false;
  mask_ = 0;
  return Status::kOk;
}

Status AllegroHand::servo_off() {
  servo_cmd_ = false;
  servo_pending_ = true;
  return Status::kOk;
}

Status AllegroHand::set_torques(const HandJoints& tau) {
  for (double t : tau) {
    if (!std::isfinite(t)) return Status::kInvalid;
  }
  torque_cmd_ = tau;
  return Status::kOk;
}

void AllegroHand::refresh(TimeNs now) {
  const bool running = phase_ == HandPhase::kRunning;
  if (running && positions_.update(now)) ++health_.stale_events;
  for (std::size_t f = 0; f < kHandFingers; ++f) {
    pads_[f].update(now);
    feedback_.tactile[f].stale = pads_[f].stale() || !pads_[f].seen();
    if (feedback_.tactile[f].stale) feedback_.tactile[f].contact = false;
  }
  feedback_.stale = running && positions_.stale();
  if (!have_info_) feedback_.servo_on = servo_cmd_;
  health_.rx_age_ns = positions_.age_ns(now);
  health_.fault_reason = static_cast<std::uint8_t>(fault_);
  health_.bus_state = bus_->error_state().state;
  if (fault_ != HandFault::kNone) {
    health_.state = DeviceState::kFault;
  } else if (!running || !have_set_) {
    health_.state = running && positions_.stale() ? DeviceState::kStale : DeviceState::kStarting;
  } else if (positions_.stale()) {
    health_.state = DeviceState::kStale;
  } else {
    health_.state = DeviceState::kOperational;
  }
}

}  // namespace gk::hal
