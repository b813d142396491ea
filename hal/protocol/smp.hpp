#pragma once
// Schunk Motion Protocol (SMP) over CAN, as spoken by PG70-class grippers.
//   0x500 | module  master -> module
//   0x700 | module  module -> master (responses and impulses)
//   0x300 | module  module -> master error/warning (CMD ERROR 0x88)
// Frame data = [D-Len, cmd, params...], D-Len counts cmd + params (so at most 7 in one frame;
// longer messages need SMP fragmentation, which is not supported). Params are IEEE-754
// little-endian floats: positions in mm, velocities mm/s, currents A, times s.
// The API is SI: metres, metres per second, amperes, seconds.
// Never share a bus with CANopen nodes (0x5xx/0x7xx overlap RPDO4/SDO/heartbeat ids).
// Pure, allocation-free, no clocks.

#include <cstdint>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"

namespace gk::proto::smp {

inline constexpr std::uint32_t kToModuleBase = 0x500;
inline constexpr std::uint32_t kFromModuleBase = 0x700;
inline constexpr std::uint32_t kErrorBase = 0x300;
constexpr std::uint32_t to_module_id(std::uint8_t module) {
  return kToModuleBase | module;
}
constexpr std::uint32_t from_module_id(std::uint8_t module) {
  return kFromModuleBase | module;
}
constexpr std::uint32_t error_id(std::uint8_t module) {
  return kErrorBase | module;
}

inline constexpr std::uint8_t kMaxDLen = 7;  // cmd + 6 param bytes in one classic frame

namespace cmd {
inline constexpr std::uint8_t kError = 0x88;              // impulse on 0x300|id: [02 88 err]
inline constexpr std::uint8_t kErrorAcknowledged = 0x8A;  // impulse after a successful ACK (docu304)
inline constexpr std::uint8_t kAck = 0x8B;                // clears an error
inline constexpr std::uint8_t kEmergencyStop = 0x90;      // [unverified]
inline constexpr std::uint8_t kStop = 0x91;
inline constexpr std::uint8_t kReference = 0x92;    // homing
inline constexpr std::uint8_t kMoveBlocked = 0x93;  // impulse: [05 93 pos]
inline constexpr std::uint8_t kPosReached = 0x94;   // impulse: [05 94 pos]
inline constexpr std::uint8_t kGetState = 0x95;
inline constexpr std::uint8_t kMovePos = 0xB0;
inline constexpr std::uint8_t kMoveCur = 0xB3;
inline constexpr std::uint8_t kMoveVel = 0xB5;
inline constexpr std::uint8_t kMoveGrip = 0xB7;
}  // namespace cmd

// "OK" reply parameter bytes.
inline constexpr std::uint8_t kOk0 = 0x4F;  // 'O'
inline constexpr std::uint8_t kOk1 = 0x4B;  // 'K'

// GET_STATE mode bits (only kModePosition fits in one CAN reply frame).
inline constexpr std::uint8_t kModePosition = 0x01;
inline constexpr std::uint8_t kModeVelocity = 0x02;
inline constexpr std::uint8_t kModeCurrent = 0x04;

// State byte bits of the GET_STATE reply [unverified: from the SMP manual, consistent with the
// docu314 trace (0x02 while moving)].
namespace state_bit {
inline constexpr std::uint8_t kReferenced = 0x01;
inline constexpr std::uint8_t kMoving = 0x02;
inline constexpr std::uint8_t kProgramMode = 0x04;
inline constexpr std::uint8_t kWarning = 0x08;
inline constexpr std::uint8_t kError = 0x10;
inline constexpr std::uint8_t kBrake = 0x20;
inline constexpr std::uint8_t kMoveEnd = 0x40;
inline constexpr std::uint8_t kPositionReached = 0x80;
}  // namespace state_bit

// Error codes (SMP; PG70 driver getError()).
namespace error {
inline constexpr std::uint8_t kNone = 0x00;
inline constexpr std::uint8_t kTempLow = 0x70;
inline constexpr std::uint8_t kTempHigh = 0x71;
inline constexpr std::uint8_t kLogicLow = 0x72;
inline constexpr std::uint8_t kLogicHigh = 0x73;
inline constexpr std::uint8_t kMotorVoltageLow = 0x74;
inline constexpr std::uint8_t kMotorVoltageHigh = 0x75;
inline constexpr std::uint8_t kCableBreak = 0x76;
inline constexpr std::uint8_t kMotorTemp = 0x78;
inline constexpr std::uint8_t kWrongRampType = 0xC8;
inline constexpr std::uint8_t kConfigMemory = 0xD2;
inline constexpr std::uint8_t kProgramMemory = 0xD3;
inline constexpr std::uint8_t kInvalidPhrase = 0xD4;
inline constexpr std::uint8_t kSoftLow = 0xD5;
inline constexpr std::uint8_t kSoftHigh = 0xD6;
inline constexpr std::uint8_t kPressure = 0xD7;
inline constexpr std::uint8_t kService = 0xD8;
inline constexpr std::uint8_t kEmergencyStop = 0xD9;
inline constexpr std::uint8_t kTow = 0xDA;
inline constexpr std::uint8_t kVpc3 = 0xDB;
inline constexpr std::uint8_t kFragmentation = 0xDC;
inline constexpr std::uint8_t kCurrent = 0xDE;
inline constexpr std::uint8_t kI2t = 0xDF;
inline constexpr std::uint8_t kInitialize = 0xE0;
inline constexpr std::uint8_t kInternal = 0xE1;
inline constexpr std::uint8_t kHardLow = 0xE2;
inline constexpr std::uint8_t kHardHigh = 0xE3;
inline constexpr std::uint8_t kTooFast = 0xE4;
inline constexpr std::uint8_t kMath = 0xEC;
}  // namespace error
// Name of an error code ("unknown error" when not in the table).
const char* error_name(std::uint8_t code);
constexpr bool is_known_error(std::uint8_t code) {
  return code == 0x00 || (code >= 0x70 && code <= 0x76) || code == 0x78 || code == 0xC8 ||
         (code >= 0xD2 && code <= 0xDC) || (code >= 0xDE && code <= 0xE4) || code == 0xEC;
}

// ---- Master -> module ----
struct Request {
  std::uint8_t module = 0;   // filled by decode
  std::uint8_t command = 0;  // cmd::*
  // MOVE_POS: target position m; MOVE_VEL: velocity m/s; MOVE_CUR / MOVE_GRIP: current A;
  // GET_STATE: period s (0 = once). Unused (0) for REFERENCE, STOP, ACK, EMERGENCY_STOP.
  double value = 0.0;
  std::uint8_t mode = 0;  // GET_STATE mode bits
};
// Builders. kInvalid for a non-finite value or a command without a defined request form.
Expected<hal::CanFrame> encode_request(std::uint8_t module, const Request& request);
inline Expected<hal::CanFrame> reference(std::uint8_t module) {
  return encode_request(module, {0, cmd::kReference});
}
inline Expected<hal::CanFrame> stop(std::uint8_t module) {
  return encode_request(module, {0, cmd::kStop});
}
inline Expected<hal::CanFrame> ack(std::uint8_t module) {
  return encode_request(module, {0, cmd::kAck});
}
inline Expected<hal::CanFrame> move_pos(std::uint8_t module, double position_m) {
  return encode_request(module, {0, cmd::kMovePos, position_m});
}
inline Expected<hal::CanFrame> move_vel(std::uint8_t module, double velocity_m_s) {
  return encode_request(module, {0, cmd::kMoveVel, velocity_m_s});
}
inline Expected<hal::CanFrame> move_cur(std::uint8_t module, double current_a) {
  return encode_request(module, {0, cmd::kMoveCur, current_a});
}
inline Expected<hal::CanFrame> move_grip(std::uint8_t module, double current_a) {
  return encode_request(module, {0, cmd::kMoveGrip, current_a});
}
inline Expected<hal::CanFrame> get_state(std::uint8_t module, double period_s,
                                         std::uint8_t mode = kModePosition) {
  return encode_request(module, {0, cmd::kGetState, period_s, mode});
}
// kMalformed for a wrong id/framing or a parameter length that does not match the command;
// kUnsupported for a well-framed command this codec does not know.
Expected<Request> decode_request(const hal::CanFrame& frame);

// ---- Module -> master ----
enum class ReplyKind : std::uint8_t {
  kOk,                 // [03 cmd 4F 4B]
  kFailed,             // [02 cmd err]: the command failed with `error`
  kMoveTime,           // [05 B0 t]: MOVE_POS accepted, `value` = time to reach (s)
  kState,              // [07 95 pos state err]: `value` = position (m)
  kMoveBlocked,        // impulse [05 93 pos]: `value` = position (m)
  kPosReached,         // impulse [05 94 pos]
  kError,              // impulse [02 88 err] (normally on 0x300|id)
  kErrorAcknowledged,  // impulse [01 8A] after ACK cleared the error
};
struct Reply {
  std::uint8_t module = 0;  // filled by decode
  ReplyKind kind = ReplyKind::kOk;
  std::uint8_t command = 0;  // the command replied to (or the impulse code)
  double value = 0.0;
  std::uint8_t state = 0;  // kState only
  std::uint8_t error = 0;  // kState, kFailed, kError
};
// kInvalid for a non-finite value.
Expected<hal::CanFrame> encode_reply(std::uint8_t module, const Reply& reply);
inline Expected<hal::CanFrame> ok(std::uint8_t module, std::uint8_t command) {
  return encode_reply(module, {0, ReplyKind::kOk, command});
}
inline Expected<hal::CanFrame> failed(std::uint8_t module, std::uint8_t command, std::uint8_t error_code) {
  return encode_reply(module, {0, ReplyKind::kFailed, command, 0.0, 0, error_code});
}
inline Expected<hal::CanFrame> move_time(std::uint8_t module, double seconds) {
  return encode_reply(module, {0, ReplyKind::kMoveTime, cmd::kMovePos, seconds});
}
inline Expected<hal::CanFrame> state(std::uint8_t module, double position_m, std::uint8_t state_bits,
                                     std::uint8_t error_code) {
  return encode_reply(module, {0, ReplyKind::kState, cmd::kGetState, position_m, state_bits, error_code});
}
inline Expected<hal::CanFrame> move_blocked(std::uint8_t module, double position_m) {
  return encode_reply(module, {0, ReplyKind::kMoveBlocked, cmd::kMoveBlocked, position_m});
}
inline Expected<hal::CanFrame> pos_reached(std::uint8_t module, double position_m) {
  return encode_reply(module, {0, ReplyKind::kPosReached, cmd::kPosReached, position_m});
}
inline Expected<hal::CanFrame> error_impulse(std::uint8_t module, std::uint8_t error_code) {
  return encode_reply(module, {0, ReplyKind::kError, cmd::kError, 0.0, 0, error_code});
}
// Decodes frames on 0x700|id and 0x300|id. kMalformed for bad framing, kUnsupported for
// well-framed replies this codec does not know.
Expected<Reply> decode_reply(const hal::CanFrame& frame);

// Wire conversions (float mm <-> double m).
float m_to_mm_f32(double m);
double mm_f32_to_m(float mm);

}  // namespace gk::proto::smp
