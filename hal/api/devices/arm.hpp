#pragma once
// The arm as firmware sees it: 6 joints driven in cyclic synchronous position (CSP).
// Implemented by hal/devices/cia402_arm (CANopen CiA 301/402 master). Units: rad, rad/s, seconds.
//
// Contract (all methods real-time safe, allocation-free, non-blocking):
//  - Commands are requests: they latch an intent that the driver carries out over the next steps
//    (walking the CiA 402 state machine takes several SYNC cycles). They return kOk when accepted,
//    kInvalid for bad arguments, kFault when a latched fault forbids them (enable() before fault_reset()).
//  - While a drive is not in Operation Enabled, the driver sends its actual position as target, so
//    enabling never jumps. Callers align their trajectory to feedback().position_rad when
//    feedback().operational becomes true.
//  - feedback() and health() are refreshed by the driver as frames arrive and at each step.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/api/devices/device_health.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

inline constexpr std::size_t kArmJoints = 6;
using ArmJoints = std::array<double, kArmJoints>;

// CiA 402 power state machine, as decoded from the statusword.
enum class DriveState : std::uint8_t {
  kUnknown,  // no statusword yet
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

constexpr const char* to_string(DriveState s) {
  switch (s) {
    case DriveState::kUnknown:
      return "unknown";
    case DriveState::kNotReadyToSwitchOn:
      return "not-ready-to-switch-on";
    case DriveState::kSwitchOnDisabled:
      return "switch-on-disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready-to-switch-on";
    case DriveState::kSwitchedOn:
      return "switched-on";
    case DriveState::kOperationEnabled:
      return "operation-enabled";
    case DriveState::kQuickStopActive:
      return "quick-stop-active";
    case DriveState::kFaultReactionActive:
      return "fault-reaction-active";
    case DriveState::kFault:
      return "fault";
  }
  return "unknown";
}

struct ArmFeedback {
  ArmJoints position_rad{};    // actual position (TPDO1 0x6064), joint frame
  ArmJoints velocity_rad_s{};  // finite difference of successive TPDO samples (drives do not send it)
  std::array<DriveState, kArmJoints> drive_state{};
  std::array<std::uint16_t, kArmJoints> statusword{};
  std::array<std::uint16_t, kArmJoints> emcy_code{};  // last EMCY error code per joint (0: none)
  bool operational = false;                           // every drive NMT operational and in Operation Enabled
  bool stale = false;                                 // some drive's TPDO or heartbeat older than its timeout
  bool fault = false;         // some drive in Fault / Fault Reaction Active, or EMCY received
  TimeNs last_update_ns = 0;  // time of the newest complete set of TPDOs
};

class Arm {
 public:
  virtual ~Arm() = default;

  // Walks every drive to Operation Enabled (0x06 -> 0x07 -> 0x0F). kFault while a fault is latched.
  virtual Status enable() = 0;
  // Shutdown (controlword 0x06): drives leave Operation Enabled and hold Ready to Switch On.
  virtual Status disable() = 0;
  // Quick stop (controlword 0x02): drives decelerate with their quick-stop ramp.
  virtual Status quick_stop() = 0;
  // Fault reset: a rising edge of controlword bit 7 on every faulted drive; clears the latched fault.
  virtual Status fault_reset() = 0;
  // CSP targets for the next SYNC, rad. kInvalid if any value is not finite.
  virtual Status set_position_targets(const ArmJoints& q_rad) = 0;

  virtual const ArmFeedback& feedback() const = 0;
  virtual const DeviceHealth& health() const = 0;
};

}  // namespace gk::hal
