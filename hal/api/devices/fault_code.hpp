#pragma once
// Fault codes on the host link (FaultReport::code, StatusReport::first_fault_code): the FaultCode in the
// high byte and its index (joint, bus, device slot, external source) in the low byte, so 0x0203 =
// kJointPosition of joint 3. The table of codes and indices is in docs/firmware.md.
// Header-only, constexpr, real-time safe.

#include <cstdint>

namespace gk::hal {

// What tripped the safety supervisor (the high byte of a fault code).
enum class FaultCode : std::uint8_t {
  kNone = 0,
  kDeviceStale,    // index: device slot
  kJointPosition,  // index: joint
  kJointVelocity,
  kJointTorque,
  kFtCollision,  // index 0: force, 1: torque
  kHostWatchdog,
  kEStop,
  kBusPassive,  // index: bus
  kBusOff,
  kInvalidInput,  // index 0: joints, 1: F/T
  kStopTimeout,   // the arm did not report rest within the stop time
  kExternal,      // raised by another module: device fault, F/T overload, unexplained grasp failure
};
inline constexpr std::uint8_t kFaultCodeCount = 13;

constexpr std::uint16_t pack_fault_code(FaultCode code, std::uint8_t index) {
  return static_cast<std::uint16_t>((static_cast<std::uint16_t>(code) << 8) | index);
}
// The high byte of a packed code; it may be >= kFaultCodeCount (a code this host does not know).
constexpr std::uint8_t fault_code_byte(std::uint16_t packed) {
  return static_cast<std::uint8_t>(packed >> 8);
}
constexpr std::uint8_t fault_index(std::uint16_t packed) {
  return static_cast<std::uint8_t>(packed & 0xFFu);
}

}  // namespace gk::hal
