#pragma once
// CANopen CiA 402 drive profile: controlword commands, statusword state decode, modes of
// operation, object indices and the two PDOs of the arm bus:
//   RPDO1 0x200 + node: controlword u16 LE + target position i32 LE      (master -> drive)
//   TPDO1 0x180 + node: statusword u16 LE + position actual i32 LE       (drive -> master)
// Position unit on the wire: 0.001 degree per count; the API is in radians.
// Only codecs and constants: the drive-side state machine (sim/devices) and the master-side
// sequencing (hal/devices) are written independently and check each other.
// Pure, allocation-free, no clocks; callable at any rate.

#include <cstdint>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"
#include "hal/protocol/cia301.hpp"

namespace gk::proto::cia402 {

// ---- Object indices ----
namespace object {
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kQuickStopOptionCode = 0x605A;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;         // i8, see Mode
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;  // i8
inline constexpr std::uint16_t kPositionActual = 0x6064;           // i32, counts
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;     // u32, counts
inline constexpr std::uint16_t kVelocityActual = 0x606C;           // i32
inline constexpr std::uint16_t kTargetPosition = 0x607A;           // i32, counts
inline constexpr std::uint16_t kSoftwarePositionLimit = 0x607D;    // sub1 min, sub2 max (i32)
inline constexpr std::uint16_t kProfileVelocity = 0x6081;          // u32
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;      // u32
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;      // u32
inline constexpr std::uint16_t kHomingMethod = 0x6098;             // i8
inline constexpr std::uint16_t kHomingSpeeds = 0x6099;             // sub1 fast, sub2 slow
inline constexpr std::uint16_t kInterpolationDataRecord = 0x60C1;  // sub1 (IP set-point)
inline constexpr std::uint16_t kInterpolationTimePeriod = 0x60C2;  // sub1 value u8, sub2 exponent i8
inline constexpr std::uint16_t kSupportedDriveModes = 0x6502;      // u32 bit mask
}  // namespace object

// ---- Modes of operation (0x6060 / 0x6061) ----
enum class Mode : std::int8_t {
  kNone = 0,
  kProfilePosition = 1,
  kVelocity = 2,
  kProfileVelocity = 3,
  kProfileTorque = 4,
  kHoming = 6,
  kInterpolatedPosition = 7,
  kCyclicSyncPosition = 8,
  kCyclicSyncVelocity = 9,
  kCyclicSyncTorque = 10,
};
constexpr bool is_standard_mode(std::int8_t v) {
  return (v >= 0 && v <= 10 && v != 5);
}
const char* to_string(Mode m);

// ---- Controlword (0x6040) ----
namespace cw {
inline constexpr std::uint16_t kSwitchOn = 1u << 0;
inline constexpr std::uint16_t kEnableVoltage = 1u << 1;
inline constexpr std::uint16_t kQuickStop = 1u << 2;  // active low: 0 = quick stop
inline constexpr std::uint16_t kEnableOperation = 1u << 3;
inline constexpr std::uint16_t kNewSetPoint = 1u << 4;           // PP: rising edge takes the target
inline constexpr std::uint16_t kChangeSetImmediately = 1u << 5;  // PP
inline constexpr std::uint16_t kRelative = 1u << 6;              // PP: target is relative
inline constexpr std::uint16_t kFaultReset = 1u << 7;            // rising edge resets a fault
inline constexpr std::uint16_t kHalt = 1u << 8;
// Canonical command words (CiA 402 table "device control commands").
inline constexpr std::uint16_t kCmdShutdown = 0x0006;
inline constexpr std::uint16_t kCmdSwitchOn = 0x0007;
inline constexpr std::uint16_t kCmdDisableOperation = 0x0007;
inline constexpr std::uint16_t kCmdEnableOperation = 0x000F;  // also "switch on + enable operation"
inline constexpr std::uint16_t kCmdDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCmdQuickStop = 0x0002;
inline constexpr std::uint16_t kCmdFaultReset = 0x0080;
}  // namespace cw

// The device-control command a controlword expresses (bits 0..3 and 7).
enum class Command : std::uint8_t {
  kDisableVoltage,   // bit1 = 0                       (mask 0x82 == 0x00)
  kQuickStop,        // bit1 = 1, bit2 = 0             (mask 0x86 == 0x02)
  kShutdown,         // bits 2,1 = 1, bit0 = 0         (mask 0x87 == 0x06)
  kSwitchOn,         // bits 2,1,0 = 1, bit3 = 0       (mask 0x8F == 0x07; = disable operation)
  kEnableOperation,  // bits 3..0 = 1                  (mask 0x8F == 0x0F)
  kFaultReset,       // bit7 = 1 (the drive acts on its rising edge; edge detection is the caller's)
};
constexpr Command decode_command(std::uint16_t controlword) {
  if (controlword & cw::kFaultReset) return Command::kFaultReset;
  if ((controlword & cw::kEnableVoltage) == 0) return Command::kDisableVoltage;
  if ((controlword & cw::kQuickStop) == 0) return Command::kQuickStop;
  if ((controlword & cw::kSwitchOn) == 0) return Command::kShutdown;
  if ((controlword & cw::kEnableOperation) == 0) return Command::kSwitchOn;
  return Command::kEnableOperation;
}
// The canonical controlword of a command, with op-mode bits 4..6 and halt (bit 8) from `extra`.
constexpr std::uint16_t controlword(Command c, std::uint16_t extra = 0) {
  std::uint16_t base = 0;
  switch (c) {
    case Command::kDisableVoltage:
      base = cw::kCmdDisableVoltage;
      break;
    case Command::kQuickStop:
      base = cw::kCmdQuickStop;
      break;
    case Command::kShutdown:
      base = cw::kCmdShutdown;
      break;
    case Command::kSwitchOn:
      base = cw::kCmdSwitchOn;
      break;
    case Command::kEnableOperation:
      base = cw::kCmdEnableOperation;
      break;
    case Command::kFaultReset:
      base = cw::kCmdFaultReset;
      break;
  }
  return static_cast<std::uint16_t>(
      base | (extra & (cw::kNewSetPoint | cw::kChangeSetImmediately | cw::kRelative | cw::kHalt)));
}
const char* to_string(Command c);

// ---- Statusword (0x6041) ----
namespace sw {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  // active low: 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
inline constexpr std::uint16_t kInternalLimit = 1u << 11;
inline constexpr std::uint16_t kOpMode12 = 1u << 12;  // PP: set-point acknowledge; CSP: drive follows target
inline constexpr std::uint16_t kOpMode13 = 1u << 13;  // PP/CSP: following error
inline constexpr std::uint16_t kSetPointAcknowledge = kOpMode12;
inline constexpr std::uint16_t kFollowsTarget = kOpMode12;
inline constexpr std::uint16_t kFollowingError = kOpMode13;
}  // namespace sw

// The eight CiA 402 power states, plus kUnknown for bit patterns matching none of them.
enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};
// Decode with the standard masks on the low byte:
//   NotReady 0x4F==0x00, SwitchOnDisabled 0x4F==0x40, ReadyToSwitchOn 0x6F==0x21, SwitchedOn 0x6F==0x23,
//   OperationEnabled 0x6F==0x27, QuickStopActive 0x6F==0x07, FaultReactionActive 0x4F==0x0F, Fault
//   0x4F==0x08.
constexpr State decode_state(std::uint16_t statusword) {
  const std::uint16_t m4f = statusword & 0x4F;
  const std::uint16_t m6f = statusword & 0x6F;
  if (m4f == 0x00) return State::kNotReadyToSwitchOn;
  if (m4f == 0x40) return State::kSwitchOnDisabled;
  if (m6f == 0x21) return State::kReadyToSwitchOn;
  if (m6f == 0x23) return State::kSwitchedOn;
  if (m6f == 0x27) return State::kOperationEnabled;
  if (m6f == 0x07) return State::kQuickStopActive;
  if (m4f == 0x0F) return State::kFaultReactionActive;
  if (m4f == 0x08) return State::kFault;
  return State::kUnknown;
}
// The state bits (0,1,2,3,5,6) a drive reports in `s`; OR in voltage-enabled, remote, target reached...
// kUnknown gives 0.
constexpr std::uint16_t statusword_bits(State s) {
  switch (s) {
    case State::kNotReadyToSwitchOn:
      return 0x0000;
    case State::kSwitchOnDisabled:
      return 0x0040;
    case State::kReadyToSwitchOn:
      return 0x0021;
    case State::kSwitchedOn:
      return 0x0023;
    case State::kOperationEnabled:
      return 0x0027;
    case State::kQuickStopActive:
      return 0x0007;
    case State::kFaultReactionActive:
      return 0x000F;
    case State::kFault:
      return 0x0008;
    case State::kUnknown:
      return 0x0000;
  }
  return 0x0000;
}
const char* to_string(State s);

// Named view of a statusword.
struct StatusFlags {
  State state = State::kUnknown;
  bool voltage_enabled = false;
  bool warning = false;
  bool remote = false;
  bool target_reached = false;
  bool internal_limit = false;
  bool op_mode_12 = false;
  bool op_mode_13 = false;
};
constexpr StatusFlags decode_status(std::uint16_t statusword) {
  StatusFlags f;
  f.state = decode_state(statusword);
  f.voltage_enabled = (statusword & sw::kVoltageEnabled) != 0;
  f.warning = (statusword & sw::kWarning) != 0;
  f.remote = (statusword & sw::kRemote) != 0;
  f.target_reached = (statusword & sw::kTargetReached) != 0;
  f.internal_limit = (statusword & sw::kInternalLimit) != 0;
  f.op_mode_12 = (statusword & sw::kOpMode12) != 0;
  f.op_mode_13 = (statusword & sw::kOpMode13) != 0;
  return f;
}

// ---- Position scaling: 0.001 degree per count ----
inline constexpr double kDegreesPerCount = 0.001;
inline constexpr double kCountsPerRadian = 57295.779513082320876798;  // 1000 * 180 / pi
double counts_to_rad(std::int32_t counts);
// Rounds to the nearest count. kInvalid for NaN/inf, kOutOfRange beyond int32.
Expected<std::int32_t> rad_to_counts(double rad);

// ---- PDOs ----
// Default mapping entries of RPDO1 (0x1600) and TPDO1 (0x1A00).
inline constexpr std::uint32_t kMapControlword = canopen::pdo_map_entry(object::kControlword, 0, 16);
inline constexpr std::uint32_t kMapTargetPosition = canopen::pdo_map_entry(object::kTargetPosition, 0, 32);
inline constexpr std::uint32_t kMapStatusword = canopen::pdo_map_entry(object::kStatusword, 0, 16);
inline constexpr std::uint32_t kMapPositionActual = canopen::pdo_map_entry(object::kPositionActual, 0, 32);
inline constexpr std::uint8_t kPdo1Len = 6;

// RPDO1 (master -> drive), COB-ID 0x200 + node, DLC 6.
struct Rpdo1 {
  std::uint8_t node = 0;  // filled by decode
  std::uint16_t controlword = 0;
  double target_position_rad = 0.0;
};
// kInvalid on bad node or non-finite target, kOutOfRange if the target exceeds int32 counts.
Expected<hal::CanFrame> encode_rpdo1(std::uint8_t node, std::uint16_t controlword,
                                     double target_position_rad);
// Same with the target already in counts (exact; for tests and replays).
Expected<hal::CanFrame> encode_rpdo1_counts(std::uint8_t node, std::uint16_t controlword,
                                            std::int32_t target_counts);
Expected<Rpdo1> decode_rpdo1(const hal::CanFrame& frame);

// TPDO1 (drive -> master), COB-ID 0x180 + node, DLC 6.
struct Tpdo1 {
  std::uint8_t node = 0;  // filled by decode
  std::uint16_t statusword = 0;
  double position_rad = 0.0;
};
Expected<hal::CanFrame> encode_tpdo1(std::uint8_t node, std::uint16_t statusword, double position_rad);
Expected<hal::CanFrame> encode_tpdo1_counts(std::uint8_t node, std::uint16_t statusword, std::int32_t counts);
Expected<Tpdo1> decode_tpdo1(const hal::CanFrame& frame);
// Raw counts of a PDO1 frame's position field (bytes 2..5); kMalformed if not a 6-byte PDO1.
Expected<std::int32_t> pdo1_position_counts(const hal::CanFrame& frame);

}  // namespace gk::proto::cia402
