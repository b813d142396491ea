#include "hal/protocol/smp.hpp"

#include <cmath>
#include <limits>

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::smp {

const char* error_name(std::uint8_t code) {
  switch (code) {
    case error::kNone:
      return "no error";
    case error::kTempLow:
      return "temperature low";
    case error::kTempHigh:
      return "temperature high";
    case error::kLogicLow:
      return "logic voltage low";
    case error::kLogicHigh:
      return "logic voltage high";
    case error::kMotorVoltageLow:
      return "motor voltage low";
    case error::kMotorVoltageHigh:
      return "motor voltage high";
    case error::kCableBreak:
      return "cable break";
    case error::kMotorTemp:
      return "motor temperature";
    case error::kWrongRampType:
      return "wrong ramp type";
    case error::kConfigMemory:
      return "configuration memory";
    case error::kProgramMemory:
      return "program memory";
    case error::kInvalidPhrase:
      return "invalid phrase";
    case error::kSoftLow:
      return "soft limit low";
    case error::kSoftHigh:
      return "soft limit high";
    case error::kPressure:
      return "pressure";
    case error::kService:
      return "service required";
    case error::kEmergencyStop:
      return "emergency stop";
    case error::kTow:
      return "tow (following error)";
    case error::kVpc3:
      return "VPC3";
    case error::kFragmentation:
      return "fragmentation";
    case error::kCurrent:
      return "current";
    case error::kI2t:
      return "I2T";
    case error::kInitialize:
      return "initialize";
    case error::kInternal:
      return "internal";
    case error::kHardLow:
      return "hard limit low";
    case error::kHardHigh:
      return "hard limit high";
    case error::kTooFast:
      return "too fast";
    case error::kMath:
      return "math";
    default:
      return "unknown error";
  }
}

float m_to_mm_f32(double m) {
  return static_cast<float>(m * 1e3);
}
double mm_f32_to_m(float mm) {
  return static_cast<double>(mm) * 1e-3;
}

namespace {

// [D-Len, cmd, params] into a frame of length D-Len + 1.
hal::CanFrame frame_of(std::uint32_t id, std::uint8_t command, std::uint8_t param_len) {
  hal::CanFrame f = make_frame(id, static_cast<std::uint8_t>(param_len + 2));
  f.data[0] = static_cast<std::uint8_t>(param_len + 1);
  f.data[1] = command;
  return f;
}

// Representable as a finite float (values that would overflow to infinity are rejected).
bool finite_float(double v) {
  return std::isfinite(v) && std::fabs(v) <= static_cast<double>(std::numeric_limits<float>::max());
}

struct Framed {
  std::uint8_t module = 0;
  std::uint32_t base = 0;
  std::uint8_t command = 0;
  std::uint8_t param_len = 0;  // D-Len - 1
  const std::uint8_t* params = nullptr;
};

// Frame checks common to both directions: standard data frame, D-Len 1..7 within the frame
// (trailing padding bytes are tolerated).
bool parse(const hal::CanFrame& f, Framed& out) {
  if (f.extended || f.rtr || f.error || f.fd || f.id > hal::kSffMask || f.len < 2 || f.len > 8) return false;
  const std::uint8_t dlen = f.data[0];
  if (dlen < 1 || dlen > kMaxDLen || dlen + 1 > f.len) return false;
  out.module = static_cast<std::uint8_t>(f.id & 0xFF);
  out.base = f.id & 0x700;
  out.command = f.data[1];
  out.param_len = static_cast<std::uint8_t>(dlen - 1);
  out.params = &f.data[2];
  return true;
}

}  // namespace

Expected<hal::CanFrame> encode_request(std::uint8_t module, const Request& r) {
  const std::uint32_t id = to_module_id(module);
  switch (r.command) {
    case cmd::kReference:
    case cmd::kStop:
    case cmd::kAck:
    case cmd::kEmergencyStop:
      return frame_of(id, r.command, 0);
    case cmd::kMovePos:
    case cmd::kMoveVel: {
      const double mm = r.value * 1e3;
      if (!finite_float(mm)) return Status::kInvalid;
      hal::CanFrame f = frame_of(id, r.command, 4);
      put_f32_le(&f.data[2], static_cast<float>(mm));
      return f;
    }
    case cmd::kMoveCur:
    case cmd::kMoveGrip: {
      if (!finite_float(r.value)) return Status::kInvalid;
      hal::CanFrame f = frame_of(id, r.command, 4);
      put_f32_le(&f.data[2], static_cast<float>(r.value));
      return f;
    }
    case cmd::kGetState: {
      if (!finite_float(r.value) || r.value < 0.0) return Status::kInvalid;
      hal::CanFrame f = frame_of(id, r.command, 5);
      put_f32_le(&f.data[2], static_cast<float>(r.value));
      f.data[6] = r.mode;
      return f;
    }
    default:
      return Status::kInvalid;
  }
}

Expected<Request> decode_request(const hal::CanFrame& frame) {
  Framed m;
  if (!parse(frame, m) || m.base != kToModuleBase) return Status::kMalformed;
  Request r;
  r.module = m.module;
  r.command = m.command;
  switch (m.command) {
    case cmd::kReference:
    case cmd::kStop:
    case cmd::kAck:
    case cmd::kEmergencyStop:
      if (m.param_len != 0) return Status::kMalformed;
      return r;
    case cmd::kMovePos:
    case cmd::kMoveVel:
      // Only the single-float form fits a frame (optional vel/acc/cur/jerk need fragmentation).
      if (m.param_len != 4) return Status::kMalformed;
      r.value = mm_f32_to_m(get_f32_le(m.params));
      return r;
    case cmd::kMoveCur:
    case cmd::kMoveGrip:
      if (m.param_len != 4) return Status::kMalformed;
      r.value = static_cast<double>(get_f32_le(m.params));
      return r;
    case cmd::kGetState:
      if (m.param_len != 5) return Status::kMalformed;
      r.value = static_cast<double>(get_f32_le(m.params));
      r.mode = m.params[4];
      return r;
    default:
      return Status::kUnsupported;
  }
}

Expected<hal::CanFrame> encode_reply(std::uint8_t module, const Reply& r) {
  const std::uint32_t id = from_module_id(module);
  switch (r.kind) {
    case ReplyKind::kOk: {
      hal::CanFrame f = frame_of(id, r.command, 2);
      f.data[2] = kOk0;
      f.data[3] = kOk1;
      return f;
    }
    case ReplyKind::kFailed: {
      hal::CanFrame f = frame_of(id, r.command, 1);
      f.data[2] = r.error;
      return f;
    }
    case ReplyKind::kMoveTime: {
      if (!finite_float(r.value)) return Status::kInvalid;
      hal::CanFrame f = frame_of(id, cmd::kMovePos, 4);
      put_f32_le(&f.data[2], static_cast<float>(r.value));
      return f;
    }
    case ReplyKind::kState: {
      const double mm = r.value * 1e3;
      if (!finite_float(mm)) return Status::kInvalid;
      hal::CanFrame f = frame_of(id, cmd::kGetState, 6);
      put_f32_le(&f.data[2], static_cast<float>(mm));
      f.data[6] = r.state;
      f.data[7] = r.error;
      return f;
    }
    case ReplyKind::kMoveBlocked:
    case ReplyKind::kPosReached: {
      const double mm = r.value * 1e3;
      if (!finite_float(mm)) return Status::kInvalid;
      const std::uint8_t c = r.kind == ReplyKind::kMoveBlocked ? cmd::kMoveBlocked : cmd::kPosReached;
      hal::CanFrame f = frame_of(id, c, 4);
      put_f32_le(&f.data[2], static_cast<float>(mm));
      return f;
    }
    case ReplyKind::kError: {
      hal::CanFrame f = frame_of(error_id(module), cmd::kError, 1);
      f.data[2] = r.error;
      return f;
    }
    case ReplyKind::kErrorAcknowledged:
      return frame_of(id, cmd::kErrorAcknowledged, 0);
  }
  return Status::kInvalid;
}

Expected<Reply> decode_reply(const hal::CanFrame& frame) {
  Framed m;
  if (!parse(frame, m) || (m.base != kFromModuleBase && m.base != kErrorBase)) return Status::kMalformed;
  Reply r;
  r.module = m.module;
  r.command = m.command;
  // The error impulse has the same shape as a failed reply; its command code tells them apart.
  if (m.command == cmd::kError) {
    if (m.param_len != 1) return Status::kMalformed;
    r.kind = ReplyKind::kError;
    r.error = m.params[0];
    return r;
  }
  if (m.base == kErrorBase) return Status::kUnsupported;
  if (m.param_len == 2 && m.params[0] == kOk0 && m.params[1] == kOk1) {
    r.kind = ReplyKind::kOk;
    return r;
  }
  if (m.param_len == 1) {
    r.kind = ReplyKind::kFailed;
    r.error = m.params[0];
    return r;
  }
  switch (m.command) {
    case cmd::kMovePos:
      if (m.param_len != 4) return Status::kMalformed;
      r.kind = ReplyKind::kMoveTime;
      r.value = static_cast<double>(get_f32_le(m.params));
      return r;
    case cmd::kGetState:
      if (m.param_len != 6) return Status::kMalformed;
      r.kind = ReplyKind::kState;
      r.value = mm_f32_to_m(get_f32_le(m.params));
      r.state = m.params[4];
      r.error = m.params[5];
      return r;
    case cmd::kMoveBlocked:
    case cmd::kPosReached:
      if (m.param_len != 4) return Status::kMalformed;
      r.kind = m.command == cmd::kMoveBlocked ? ReplyKind::kMoveBlocked : ReplyKind::kPosReached;
      r.value = mm_f32_to_m(get_f32_le(m.params));
      return r;
    case cmd::kErrorAcknowledged:
      if (m.param_len != 0) return Status::kMalformed;
      r.kind = ReplyKind::kErrorAcknowledged;
      return r;
    default:
      return Status::kUnsupported;
  }
}

}  // namespace gk::proto::smp
