#include "hal/protocol/cia402.hpp"

#include <cmath>

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::cia402 {

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kNone:
      return "none";
    case Mode::kProfilePosition:
      return "profile-position";
    case Mode::kVelocity:
      return "velocity";
    case Mode::kProfileVelocity:
      return "profile-velocity";
    case Mode::kProfileTorque:
      return "profile-torque";
    case Mode::kHoming:
      return "homing";
    case Mode::kInterpolatedPosition:
      return "interpolated-position";
    case Mode::kCyclicSyncPosition:
      return "cyclic-sync-position";
    case Mode::kCyclicSyncVelocity:
      return "cyclic-sync-velocity";
    case Mode::kCyclicSyncTorque:
      return "cyclic-sync-torque";
  }
  return "manufacturer-specific";
}

const char* to_string(Command c) {
  switch (c) {
    case Command::kDisableVoltage:
      return "disable-voltage";
    case Command::kQuickStop:
      return "quick-stop";
    case Command::kShutdown:
      return "shutdown";
    case Command::kSwitchOn:
      return "switch-on";
    case Command::kEnableOperation:
      return "enable-operation";
    case Command::kFaultReset:
      return "fault-reset";
  }
  return "unknown";
}

const char* to_string(State s) {
  switch (s) {
    case State::kNotReadyToSwitchOn:
      return "not-ready-to-switch-on";
    case State::kSwitchOnDisabled:
      return "switch-on-disabled";
    case State::kReadyToSwitchOn:
      return "ready-to-switch-on";
    case State::kSwitchedOn:
      return "switched-on";
    case State::kOperationEnabled:
      return "operation-enabled";
    case State::kQuickStopActive:
      return "quick-stop-active";
    case State::kFaultReactionActive:
      return "fault-reaction-active";
    case State::kFault:
      return "fault";
    case State::kUnknown:
      return "unknown";
  }
  return "unknown";
}

double counts_to_rad(std::int32_t counts) {
  return static_cast<double>(counts) / kCountsPerRadian;
}

Expected<std::int32_t> rad_to_counts(double rad) {
  if (!std::isfinite(rad)) return Status::kInvalid;
  const double counts = rad * kCountsPerRadian;
  if (!fits_round<std::int32_t>(counts)) return Status::kOutOfRange;
  return static_cast<std::int32_t>(std::round(counts));
}

namespace {

Expected<hal::CanFrame> encode_pdo1(canopen::Function fn, std::uint8_t node, std::uint16_t word,
                                    std::int32_t counts) {
  if (!canopen::is_valid_node(node)) return Status::kInvalid;
  hal::CanFrame f = make_frame(canopen::cob_id(fn, node), kPdo1Len);
  put_u16_le(&f.data[0], word);
  put_i32_le(&f.data[2], counts);
  return f;
}

bool is_pdo1(const hal::CanFrame& frame, canopen::CobKind kind) {
  return canopen::classify_cob_id(frame.id).kind == kind && is_data(frame, kPdo1Len);
}

}  // namespace

Expected<hal::CanFrame> encode_rpdo1_counts(std::uint8_t node, std::uint16_t controlword,
                                            std::int32_t target_counts) {
  return encode_pdo1(canopen::Function::kRpdo1, node, controlword, target_counts);
}

Expected<hal::CanFrame> encode_rpdo1(std::uint8_t node, std::uint16_t controlword,
                                     double target_position_rad) {
  const Expected<std::int32_t> counts = rad_to_counts(target_position_rad);
  if (!counts) return counts.status();
  return encode_rpdo1_counts(node, controlword, *counts);
}

Expected<Rpdo1> decode_rpdo1(const hal::CanFrame& frame) {
  if (!is_pdo1(frame, canopen::CobKind::kRpdo1)) return Status::kMalformed;
  Rpdo1 r;
  r.node = canopen::classify_cob_id(frame.id).node;
  r.controlword = get_u16_le(&frame.data[0]);
  r.target_position_rad = counts_to_rad(get_i32_le(&frame.data[2]));
  return r;
}

Expected<hal::CanFrame> encode_tpdo1_counts(std::uint8_t node, std::uint16_t statusword,
                                            std::int32_t counts) {
  return encode_pdo1(canopen::Function::kTpdo1, node, statusword, counts);
}

Expected<hal::CanFrame> encode_tpdo1(std::uint8_t node, std::uint16_t statusword, double position_rad) {
  const Expected<std::int32_t> counts = rad_to_counts(position_rad);
  if (!counts) return counts.status();
  return encode_tpdo1_counts(node, statusword, *counts);
}

Expected<Tpdo1> decode_tpdo1(const hal::CanFrame& frame) {
  if (!is_pdo1(frame, canopen::CobKind::kTpdo1)) return Status::kMalformed;
  Tpdo1 t;
  t.node = canopen::classify_cob_id(frame.id).node;
  t.statusword = get_u16_le(&frame.data[0]);
  t.position_rad = counts_to_rad(get_i32_le(&frame.data[2]));
  return t;
}

Expected<std::int32_t> pdo1_position_counts(const hal::CanFrame& frame) {
  if (!is_pdo1(frame, canopen::CobKind::kRpdo1) && !is_pdo1(frame, canopen::CobKind::kTpdo1)) {
    return Status::kMalformed;
  }
  return get_i32_le(&frame.data[2]);
}

}  // namespace gk::proto::cia402
