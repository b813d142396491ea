#pragma once
// Fault codes the firmware reports on the host link (FaultReport::code, StatusReport::first_fault_code):
// the safety supervisor's FaultCode (firmware/control/safety_supervisor.hpp) in the high byte and its
// index in the low byte, so 0x0203 = kJointPosition of joint 3. FaultReport::device names the device,
// FaultReport::device_error carries the device's own code (EMCY, SMP error, F/T status) when the
// fault came from a device (kExternal). Table in docs/firmware.md.

#include <cstdint>

#include "firmware/control/safety_supervisor.hpp"
#include "hal/api/devices/host_messages.hpp"

namespace gk::fw {

// Device slots of the supervisor's watch list and of kExternal's index.
enum class DeviceSlot : std::uint8_t { kArm = 0, kGripper = 1, kFtSensor = 2, kHand = 3, kHostLink = 4 };

// kExternal indices at and above this are not devices but other modules' invariants (the supervisor
// latches per index 0..15).
inline constexpr std::uint8_t kExternalFtSaturated = 8;  // F/T overload (a gauge at its limit)
// A grasp that failed for a reason no latched fault explains (SafetyModule): the gripper's (gripper fault
// or timeout), the vision's (vision lost, refinement failed) or the arm's (trajectory failed, step timeout);
// an affordance execution that failed or lost the object after a disturbance of the arm's or the hand's
// link (kExternalGraspArm, kExternalGraspHand).
inline constexpr std::uint8_t kExternalGraspGripper = 9;
inline constexpr std::uint8_t kExternalGraspVision = 10;
inline constexpr std::uint8_t kExternalGraspArm = 11;
inline constexpr std::uint8_t kExternalGraspHand = 12;

constexpr std::uint16_t fault_code(FaultCode code, std::uint8_t index) {
  return static_cast<std::uint16_t>((static_cast<std::uint16_t>(code) << 8) | index);
}

inline hal::DeviceId device_of_slot(std::uint8_t slot) {
  switch (slot) {
    case 0:
      return hal::DeviceId::kArm;
    case 1:
      return hal::DeviceId::kGripper;
    case 2:
      return hal::DeviceId::kFtSensor;
    case 3:
      return hal::DeviceId::kHand;
    case 4:
      return hal::DeviceId::kHostLink;
    default:
      return hal::DeviceId::kFirmware;
  }
}

// The device a supervisor fault concerns. Buses: 0 arm, 1 hand, 2 tool (gripper + F/T), 3 host.
inline hal::DeviceId device_of(const FaultRecord& r) {
  switch (r.code) {
    case FaultCode::kDeviceStale:
      return device_of_slot(r.index);
    case FaultCode::kJointPosition:
    case FaultCode::kJointVelocity:
    case FaultCode::kJointTorque:
    case FaultCode::kStopTimeout:
      return hal::DeviceId::kArm;
    case FaultCode::kFtCollision:
      return hal::DeviceId::kFtSensor;
    case FaultCode::kHostWatchdog:
      return hal::DeviceId::kHostLink;
    case FaultCode::kBusPassive:
    case FaultCode::kBusOff:
      return r.index == 0   ? hal::DeviceId::kArm
             : r.index == 1 ? hal::DeviceId::kHand
             : r.index == 2 ? hal::DeviceId::kGripper
                            : hal::DeviceId::kHostLink;
    case FaultCode::kInvalidInput:
      return r.index == 0 ? hal::DeviceId::kArm : hal::DeviceId::kFtSensor;
    case FaultCode::kExternal:
      switch (r.index) {
        case kExternalFtSaturated:
          return hal::DeviceId::kFtSensor;
        case kExternalGraspGripper:
          return hal::DeviceId::kGripper;
        case kExternalGraspVision:
          return hal::DeviceId::kHostLink;  // the measurements come over the host link
        case kExternalGraspArm:
          return hal::DeviceId::kArm;
        case kExternalGraspHand:
          return hal::DeviceId::kHand;
        default:
          return device_of_slot(r.index);
      }
    default:
      return hal::DeviceId::kFirmware;
  }
}

}  // namespace gk::fw
