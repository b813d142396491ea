#include "sim/devices/allegro_hand.hpp"

#include <algorithm>
#include <cmath>

#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace al = proto::allegro;
namespace tc = proto::tactile;

namespace {

// Next due time of a periodic broadcast: one period on, or re-anchored at `now` after a gap.
TimeNs advance(TimeNs due, DurationNs period, TimeNs now) {
  due += period;
  return due <= now ? now + period : due;
}

}  // namespace

AllegroHand::AllegroHand(hal::CanBus& port, Plant& plant, const AllegroHandConfig& config)
    : EmulatedDevice(port, "hand"), plant_(plant), config_(config), noise_(config.seed) {}

void AllegroHand::power_on(TimeNs now) {
  powered_ = true;
  servo_on_ = false;
  comm_timeout_ = false;
  period_ = {};
  next_position_ = next_temperature_ = next_status_ = now;
  last_torque_ = now;
  torque_.fill(0.0);
  tactile_seq_.fill(0);
  for (int i = 0; i < kJoints; ++i) plant_.set_hand_joint_torque(i, 0.0);
}

std::uint8_t AllegroHand::status() const {
  std::uint8_t s = 0;
  if (servo_on_) s |= al::status_bit::kServoOn;
  if (comm_timeout_) s |= al::status_bit::kCommunicationTimeout;
  return s;
}

DurationNs AllegroHand::timeout() const {
  const std::uint16_t p = period_.position_ms > 0 ? period_.position_ms : config_.nominal_period_ms;
  return ms(static_cast<std::int64_t>(p) * static_cast<std::int64_t>(config_.comm_timeout_periods));
}

void AllegroHand::set_emergency_stop(bool active, TimeNs now) {
  (void)now;
  estop_ = active;
  if (active) servo_on_ = false;
}

void AllegroHand::handle(const hal::CanFrame& f, TimeNs now) {
  if (f.extended || f.error || f.fd) {
    counters_.rx_ignored.inc();
    return;
  }
  if (al::split_id(f.id).device != config_.device) {
    counters_.rx_ignored.inc();
    return;
  }
  const std::uint8_t command = al::split_id(f.id).command;
  switch (al::classify(f)) {
    case al::Kind::kSystemOn:
      if (f.len != 0) break;
      if (estop_) {
        counters_.rx_unexpected.inc();
        return;
      }
      if (!servo_on_) last_torque_ = now;
      servo_on_ = true;
      return;
    case al::Kind::kSystemOff:
      if (f.len != 0) break;
      servo_on_ = false;
      return;
    case al::Kind::kSetPeriod: {
      const Expected<al::Period> p = al::decode_set_period(f);
      if (!p) break;
      const bool position_started = period_.position_ms == 0 && p->position_ms > 0;
      period_ = *p;
      if (position_started) next_position_ = now;
      next_temperature_ = now;
      next_status_ = now;
      return;
    }
    case al::Kind::kSetTorque: {
      const Expected<std::array<std::int16_t, 4>> pwm = al::decode_torque_pwm(f);
      if (!pwm) break;
      const std::uint8_t finger = static_cast<std::uint8_t>(command - al::cmd::kSetTorque1);
      const al::TorqueScaling scaling{config_.torque_scale, config_.pwm_limit};
      for (std::size_t j = 0; j < 4; ++j) {
        const std::int16_t clamped = std::clamp<std::int16_t>(
            (*pwm)[j], static_cast<std::int16_t>(-config_.pwm_limit), config_.pwm_limit);
        torque_[finger * 4u + j] = al::pwm_to_torque(clamped, scaling);
      }
      last_torque_ = now;
      comm_timeout_ = false;
      if (!servo_on_) counters_.rx_unexpected.inc();  // accepted, but without effect while the servo is off
      return;
    }
    case al::Kind::kHandInfoRequest:
      send_info();
      return;
    case al::Kind::kSerialRequest:
      send(al::encode_serial(config_.serial, config_.device));
      return;
    case al::Kind::kPositionRequest:
      send_positions(static_cast<std::uint8_t>(command - al::cmd::kFingerPose1));
      return;
    case al::Kind::kTemperatureRequest:
      send_temperatures(static_cast<std::uint8_t>(command - al::cmd::kTemperature1));
      return;
    case al::Kind::kPosition:
    case al::Kind::kHandInfo:
    case al::Kind::kSerial:
    case al::Kind::kTemperature:
    case al::Kind::kImu:
    case al::Kind::kTactile:
      counters_.rx_ignored.inc();  // what a hand sends, not what it receives
      return;
    case al::Kind::kImuRequest:
    case al::Kind::kSetPose:
    case al::Kind::kConfig:
      counters_.rx_unexpected.inc();  // no IMU, no firmware position control, no re-addressing
      return;
    case al::Kind::kUnknown:
      break;
  }
  counters_.rx_malformed.inc();
}

void AllegroHand::send_positions(std::uint8_t finger) {
  al::FingerPositions p;
  p.device = config_.device;
  p.finger = finger;
  for (std::size_t j = 0; j < 4; ++j) {
    p.rad[j] = plant_.hand_joint_position(static_cast<int>(finger * 4u + j)) +
               noise_.gaussian(config_.position_noise_rad);
  }
  const Expected<hal::CanFrame> f = al::encode_positions(p);
  if (f) send(*f);
}

void AllegroHand::send_tactile(std::uint8_t finger) {
  const TactileReading r = plant_.fingertip_tactile(finger);
  tc::Tip tip;
  tip.device = config_.device;
  tip.finger = finger;
  tip.sequence = tactile_seq_[finger]++;
  double force = r.normal_force_n;
  if (r.contact) force += noise_.gaussian(config_.tactile_force_noise_n);
  tip.normal_force_n = std::max(0.0, force);
  tip.contact = r.contact && tip.normal_force_n > 0.0;
  tip.saturated = tip.normal_force_n > tc::kMaxForceN;
  if (tip.contact) {
    const double radius = r.location.norm();
    if (radius > 1e-9) {
      tip.u_m = radius * std::atan2(r.location.z(), r.location.x());
      tip.v_m = radius * std::asin(std::clamp(-r.location.y() / radius, -1.0, 1.0));
    }
  }
  const Expected<hal::CanFrame> f = tc::encode(tip);
  if (f) send(*f);
}

void AllegroHand::send_temperatures(std::uint8_t finger) {
  al::FingerTemperatures t;
  t.device = config_.device;
  t.finger = finger;
  t.celsius.fill(config_.temperature_c);
  const Expected<hal::CanFrame> f = al::encode_temperatures(t);
  if (f) send(*f);
}

void AllegroHand::send_info() {
  al::HandInfo info;
  info.hw_version = config_.hw_version;
  info.fw_version = config_.fw_version;
  info.chirality = config_.chirality;
  info.temperature_c = config_.temperature_c;
  info.status = status();
  send(al::encode_info(info, config_.device));
}

void AllegroHand::step(const Tick& tick) {
  hal::CanFrame f;
  while (receive(f)) {
    if (!powered_) {
      counters_.rx_ignored.inc();
      continue;
    }
    handle(f, tick.now_ns);
  }
  if (!powered_) return;
  if (servo_on_ && tick.now_ns - last_torque_ > timeout()) comm_timeout_ = true;
  const bool drive = servo_on_ && !comm_timeout_;
  for (int i = 0; i < kJoints; ++i)
    plant_.set_hand_joint_torque(i, drive ? torque_[static_cast<std::size_t>(i)] : 0.0);
}

void AllegroHand::publish(const Tick& tick) {
  if (!powered_) return;
  const TimeNs now = tick.now_ns;
  if (period_.position_ms > 0 && now >= next_position_) {
    for (std::uint8_t fgr = 0; fgr < kFingers; ++fgr) send_positions(fgr);
    if (config_.tactile) {
      for (std::uint8_t fgr = 0; fgr < kFingers; ++fgr) send_tactile(fgr);
    }
    ++broadcasts_;
    next_position_ = advance(next_position_, ms(period_.position_ms), now);
  }
  if (period_.temperature_ms > 0 && now >= next_temperature_) {
    for (std::uint8_t fgr = 0; fgr < kFingers; ++fgr) send_temperatures(fgr);
    next_temperature_ = advance(next_temperature_, ms(period_.temperature_ms), now);
  }
  if (period_.has_status && period_.status_ms > 0 && now >= next_status_) {
    send_info();
    next_status_ = advance(next_status_, ms(period_.status_ms), now);
  }
}

}  // namespace gk::sim
