#include "hal/protocol/allegro.hpp"

#include <cmath>

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::allegro {

namespace {

constexpr bool in_range(std::uint8_t command, std::uint8_t first) {
  return command >= first && command < first + kNumFingers;
}

// Allegro ids are command << 2 | device with an 8-bit command: 0x000..0x3FF.
constexpr std::uint32_t kMaxAllegroId = 0x3FF;

bool is_std(const hal::CanFrame& f) {
  return !f.extended && !f.error && !f.fd && f.id <= kMaxAllegroId;
}

// A data frame of `len` bytes whose command is first..first+3; gives the finger, or -1.
int finger_of(const hal::CanFrame& f, std::uint8_t first, std::uint8_t len) {
  if (!is_data(f, len) || f.id > kMaxAllegroId) return -1;
  const IdParts p = split_id(f.id);
  if (!in_range(p.command, first)) return -1;
  return p.command - first;
}

Expected<hal::CanFrame> encode_four_i16(std::uint8_t first, std::uint8_t finger, std::uint8_t device,
                                        const std::array<std::int16_t, 4>& v) {
  if (finger >= kNumFingers || device > kMaxDevice) return Status::kInvalid;
  hal::CanFrame f = make_frame(can_id(static_cast<std::uint8_t>(first + finger), device), 8);
  for (std::size_t j = 0; j < 4; ++j) put_i16_le(&f.data[2 * j], v[j]);
  return f;
}

std::array<std::int16_t, 4> four_i16(const hal::CanFrame& f) {
  std::array<std::int16_t, 4> v{};
  for (std::size_t j = 0; j < 4; ++j) v[j] = get_i16_le(&f.data[2 * j]);
  return v;
}

}  // namespace

Kind classify(const hal::CanFrame& frame) {
  if (!is_std(frame)) return Kind::kUnknown;
  const std::uint8_t c = split_id(frame.id).command;
  const bool rtr = frame.rtr;
  if (in_range(c, cmd::kFingerPose1)) return rtr ? Kind::kPositionRequest : Kind::kPosition;
  if (in_range(c, cmd::kTemperature1)) return rtr ? Kind::kTemperatureRequest : Kind::kTemperature;
  if (in_range(c, cmd::kSetTorque1) && !rtr) return Kind::kSetTorque;
  if (in_range(c, cmd::kSetPose1) && !rtr) return Kind::kSetPose;
  if (in_range(c, cmd::kTactile1) && !rtr) return Kind::kTactile;
  switch (c) {
    case cmd::kImuData:
      return rtr ? Kind::kImuRequest : Kind::kImu;
    case cmd::kSystemOn:
      return rtr ? Kind::kUnknown : Kind::kSystemOn;
    case cmd::kSystemOff:
      return rtr ? Kind::kUnknown : Kind::kSystemOff;
    case cmd::kConfig:
      return rtr ? Kind::kUnknown : Kind::kConfig;
    case cmd::kHandInfo:
      return rtr ? Kind::kHandInfoRequest : Kind::kHandInfo;
    case cmd::kSetPeriod:
      return rtr ? Kind::kUnknown : Kind::kSetPeriod;
    case cmd::kSerial:
      return rtr ? Kind::kSerialRequest : Kind::kSerial;
    default:
      return Kind::kUnknown;
  }
}

double counts_to_rad(std::int16_t counts) {
  return static_cast<double>(counts) * kRadiansPerCount;
}
std::int16_t rad_to_counts(double rad) {
  return saturate_round<std::int16_t>(rad / kRadiansPerCount);
}

std::int16_t torque_to_pwm(double torque, const TorqueScaling& s) {
  const std::int16_t limit = s.pwm_limit < 0 ? std::int16_t{0} : s.pwm_limit;
  const std::int16_t pwm = saturate_round<std::int16_t>(torque * s.scale);
  if (pwm > limit) return limit;
  if (pwm < -limit) return static_cast<std::int16_t>(-limit);
  return pwm;
}

double pwm_to_torque(std::int16_t pwm, const TorqueScaling& s) {
  return s.scale != 0.0 ? static_cast<double>(pwm) / s.scale : 0.0;
}

hal::CanFrame encode_system_on(std::uint8_t device) {
  return make_frame(can_id(cmd::kSystemOn, device), 0);
}
hal::CanFrame encode_system_off(std::uint8_t device) {
  return make_frame(can_id(cmd::kSystemOff, device), 0);
}

hal::CanFrame encode_set_period(const Period& period, std::uint8_t device) {
  hal::CanFrame f = make_frame(can_id(cmd::kSetPeriod, device), period.has_status ? 8 : 6);
  put_u16_le(&f.data[0], period.position_ms);
  put_u16_le(&f.data[2], period.imu_ms);
  put_u16_le(&f.data[4], period.temperature_ms);
  if (period.has_status) put_u16_le(&f.data[6], period.status_ms);
  return f;
}

Expected<Period> decode_set_period(const hal::CanFrame& frame) {
  if (classify(frame) != Kind::kSetPeriod || !(is_data(frame, 6) || is_data(frame, 8)))
    return Status::kMalformed;
  Period p;
  p.position_ms = get_u16_le(&frame.data[0]);
  p.imu_ms = get_u16_le(&frame.data[2]);
  p.temperature_ms = get_u16_le(&frame.data[4]);
  p.has_status = frame.len == 8;
  if (p.has_status) p.status_ms = get_u16_le(&frame.data[6]);
  return p;
}

hal::CanFrame encode_info_request(std::uint8_t device) {
  return make_rtr(can_id(cmd::kHandInfo, device));
}

hal::CanFrame encode_info(const HandInfo& info, std::uint8_t device) {
  hal::CanFrame f = make_frame(can_id(cmd::kHandInfo, device), 7);
  put_u16_le(&f.data[0], info.hw_version);
  put_u16_le(&f.data[2], info.fw_version);
  f.data[4] = static_cast<std::uint8_t>(info.chirality);
  f.data[5] = info.temperature_c;
  f.data[6] = info.status;
  return f;
}

Expected<HandInfo> decode_info(const hal::CanFrame& frame) {
  if (classify(frame) != Kind::kHandInfo || !is_data(frame, 7)) return Status::kMalformed;
  if (frame.data[4] > 1) return Status::kMalformed;
  HandInfo i;
  i.hw_version = get_u16_le(&frame.data[0]);
  i.fw_version = get_u16_le(&frame.data[2]);
  i.chirality = static_cast<Chirality>(frame.data[4]);
  i.temperature_c = frame.data[5];
  i.status = frame.data[6];
  return i;
}

hal::CanFrame encode_serial_request(std::uint8_t device) {
  return make_rtr(can_id(cmd::kSerial, device));
}

hal::CanFrame encode_serial(const Serial& serial, std::uint8_t device) {
  hal::CanFrame f = make_frame(can_id(cmd::kSerial, device), 8);
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(serial[i]);
  return f;
}

Expected<Serial> decode_serial(const hal::CanFrame& frame) {
  if (classify(frame) != Kind::kSerial || !is_data(frame, 8)) return Status::kMalformed;
  Serial s{};
  for (std::size_t i = 0; i < 8; ++i) s[i] = static_cast<char>(frame.data[i]);
  return s;
}

Expected<hal::CanFrame> encode_position_request(std::uint8_t finger, std::uint8_t device) {
  if (finger >= kNumFingers || device > kMaxDevice) return Status::kInvalid;
  return make_rtr(can_id(static_cast<std::uint8_t>(cmd::kFingerPose1 + finger), device));
}

Expected<hal::CanFrame> encode_positions(const FingerPositions& p) {
  std::array<std::int16_t, 4> counts{};
  for (std::size_t j = 0; j < 4; ++j) counts[j] = rad_to_counts(p.rad[j]);
  return encode_four_i16(cmd::kFingerPose1, p.finger, p.device, counts);
}

Expected<std::array<std::int16_t, 4>> decode_position_counts(const hal::CanFrame& frame) {
  if (finger_of(frame, cmd::kFingerPose1, 8) < 0) return Status::kMalformed;
  return four_i16(frame);
}

Expected<FingerPositions> decode_positions(const hal::CanFrame& frame) {
  const int finger = finger_of(frame, cmd::kFingerPose1, 8);
  if (finger < 0) return Status::kMalformed;
  FingerPositions p;
  p.device = split_id(frame.id).device;
  p.finger = static_cast<std::uint8_t>(finger);
  const auto counts = four_i16(frame);
  for (std::size_t j = 0; j < 4; ++j) p.rad[j] = counts_to_rad(counts[j]);
  return p;
}

Expected<hal::CanFrame> encode_torque_pwm(std::uint8_t finger, const std::array<std::int16_t, 4>& pwm,
                                          std::uint8_t device) {
  return encode_four_i16(cmd::kSetTorque1, finger, device, pwm);
}

Expected<hal::CanFrame> encode_torques(const FingerTorques& t, const TorqueScaling& s) {
  std::array<std::int16_t, 4> pwm{};
  for (std::size_t j = 0; j < 4; ++j) pwm[j] = torque_to_pwm(t.torque[j], s);
  return encode_four_i16(cmd::kSetTorque1, t.finger, t.device, pwm);
}

Expected<std::array<std::int16_t, 4>> decode_torque_pwm(const hal::CanFrame& frame) {
  if (finger_of(frame, cmd::kSetTorque1, 8) < 0) return Status::kMalformed;
  return four_i16(frame);
}

Expected<FingerTorques> decode_torques(const hal::CanFrame& frame, const TorqueScaling& s) {
  const int finger = finger_of(frame, cmd::kSetTorque1, 8);
  if (finger < 0) return Status::kMalformed;
  FingerTorques t;
  t.device = split_id(frame.id).device;
  t.finger = static_cast<std::uint8_t>(finger);
  const auto pwm = four_i16(frame);
  for (std::size_t j = 0; j < 4; ++j) t.torque[j] = pwm_to_torque(pwm[j], s);
  return t;
}

Expected<hal::CanFrame> encode_temperature_request(std::uint8_t finger, std::uint8_t device) {
  if (finger >= kNumFingers || device > kMaxDevice) return Status::kInvalid;
  return make_rtr(can_id(static_cast<std::uint8_t>(cmd::kTemperature1 + finger), device));
}

Expected<hal::CanFrame> encode_temperatures(const FingerTemperatures& t) {
  if (t.finger >= kNumFingers || t.device > kMaxDevice) return Status::kInvalid;
  hal::CanFrame f = make_frame(can_id(static_cast<std::uint8_t>(cmd::kTemperature1 + t.finger), t.device), 4);
  for (std::size_t j = 0; j < 4; ++j) f.data[j] = t.celsius[j];
  return f;
}

Expected<FingerTemperatures> decode_temperatures(const hal::CanFrame& frame) {
  const int finger = finger_of(frame, cmd::kTemperature1, 4);
  if (finger < 0) return Status::kMalformed;
  FingerTemperatures t;
  t.device = split_id(frame.id).device;
  t.finger = static_cast<std::uint8_t>(finger);
  for (std::size_t j = 0; j < 4; ++j) t.celsius[j] = frame.data[j];
  return t;
}

}  // namespace gk::proto::allegro
