#pragma once
// The parallel gripper as firmware sees it (PG70-class, Schunk Motion Protocol).
// Implemented by hal/devices/smp_gripper. Units: m, m/s, N, A.
//
// Contract (real-time safe, allocation-free, non-blocking):
//  - Commands are requests queued for the driver (one in flight at a time, the newest replaces a
//    queued one). They return kOk when accepted, kInvalid for bad arguments, kFault when the module
//    is not referenced (motion before reference()) or reports an error (ack() first).
//  - Impulses (MOVE_BLOCKED, POS_REACHED) are events: each one increments its counter, so a consumer
//    detects them by comparing counts; `blocked`/`reached` stay set until the next motion command.

#include <cstdint>

#include "hal/api/devices/device_health.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

struct GripperFeedback {
  double opening_m = 0.0;  // jaw opening
  double velocity_m_s = 0.0;
  double current_a = 0.0;            // motor current
  double force_n = 0.0;              // current * force constant (configured), >= 0 closing
  bool referenced = false;           // state bit 0
  bool moving = false;               // state bit 1
  bool error = false;                // state bit 4, or an error frame seen and not yet acknowledged
  bool blocked = false;              // a MOVE_BLOCKED impulse since the last motion command
  bool reached = false;              // a POS_REACHED impulse since the last motion command
  bool stale = false;                // no state frame within the stale timeout
  std::uint8_t state_bits = 0;       // raw SMP state byte
  std::uint8_t error_code = 0;       // SMP error code (0: none)
  std::uint32_t blocked_events = 0;  // count of MOVE_BLOCKED impulses
  std::uint32_t reached_events = 0;  // count of POS_REACHED impulses
  double impulse_position_m = 0.0;   // position carried by the latest impulse
  TimeNs last_update_ns = 0;
};

class Gripper {
 public:
  virtual ~Gripper() = default;

  // Reference run (SMP REFERENCE). Must complete before any motion command is accepted.
  virtual Status reference() = 0;
  // Move to `opening_m` at `speed_m_s` (> 0).
  virtual Status move_pos(double opening_m, double speed_m_s) = 0;
  // Close with a force limit (SMP MOVE_GRIP with current = force / force constant).
  virtual Status move_grip(double force_n) = 0;
  // Stop and hold (SMP STOP). Always accepted, even with an error latched.
  virtual Status stop() = 0;
  // Acknowledge an error (SMP ACK). Always accepted.
  virtual Status ack() = 0;

  virtual const GripperFeedback& feedback() const = 0;
  virtual const DeviceHealth& health() const = 0;
};

}  // namespace gk::hal
