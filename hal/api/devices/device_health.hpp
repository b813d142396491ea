#pragma once
// Health summary every device exposes to the safety supervisor.
// Plain value, filled by the driver at each of its steps; reading it is real-time safe.

#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

// Where a device is in its life: the supervisor treats anything but kOperational as "not usable".
enum class DeviceState : std::uint8_t {
  kAbsent,       // not configured (no bus / disabled in parameters)
  kStarting,     // bring-up in progress (boot-up wait, SDO configuration, init sequence)
  kOperational,  // configured and data flowing
  kStale,        // was operational, inputs older than the stale timeout
  kFault,        // the device or the driver latched an error (EMCY, error frame, bring-up failed)
};

constexpr const char* to_string(DeviceState s) {
  switch (s) {
    case DeviceState::kAbsent:
      return "absent";
    case DeviceState::kStarting:
      return "starting";
    case DeviceState::kOperational:
      return "operational";
    case DeviceState::kStale:
      return "stale";
    case DeviceState::kFault:
      return "fault";
  }
  return "unknown";
}

struct DeviceHealth {
  DeviceState state = DeviceState::kAbsent;
  TimeNs last_rx_ns = 0;           // firmware time of the last valid frame (0: never)
  DurationNs rx_age_ns = 0;        // age of the device's liveness input at the driver's last step: for the
                                   // arm the worst drive's older of heartbeat and TPDO, else the last frame
  std::uint32_t rx_frames = 0;     // valid frames consumed
  std::uint32_t rx_rejected = 0;   // frames for this device that did not decode
  std::uint32_t tx_frames = 0;     // frames accepted by the bus
  std::uint32_t tx_failed = 0;     // send() refused (full, bus-off)
  std::uint32_t timeouts = 0;      // request/response timeouts (SDO, command ack)
  std::uint32_t stale_events = 0;  // transitions into stale
  std::uint32_t fault_events = 0;  // device-reported errors (EMCY, SMP error, status fault bits)
  std::uint16_t error_code = 0;    // last device error code (EMCY code, SMP error byte, F/T status)
  std::uint8_t error_source = 0;   // which node/finger/unit reported it (driver-specific index)
  std::uint8_t fault_reason = 0;   // the driver's own latched reason (driver-specific enum, 0: none)
  BusErrorState bus_state = BusErrorState::kErrorActive;  // the bus this device is on

  constexpr bool usable() const { return state == DeviceState::kOperational; }
};

}  // namespace gk::hal
