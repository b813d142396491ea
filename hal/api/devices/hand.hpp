#pragma once
// The multi-fingered hand as firmware sees it (Allegro-class, 4 fingers x 4 joints) with fingertip
// tactile pads. Implemented by hal/devices/allegro_hand. Units: rad, N·m, m, N.
//
// Contract (real-time safe, allocation-free, non-blocking):
//  - set_torques() stores the command; the driver sends the 4 torque frames once all 4 position
//    frames of a cycle arrived (the hand's own 3 ms period paces the loop).
//  - servo_on()/servo_off() send SYSTEM_ON/OFF. Torques are sent only while servo is on; with servo
//    off, stale inputs or a latched fault, the driver sends zero torque.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/api/devices/device_health.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

inline constexpr std::size_t kHandFingers = 4;
inline constexpr std::size_t kHandJointsPerFinger = 4;
inline constexpr std::size_t kHandJoints = kHandFingers * kHandJointsPerFinger;
using HandJoints = std::array<double, kHandJoints>;  // index = finger * 4 + joint

struct TactilePad {
  bool contact = false;
  std::array<double, 2> location_m{};  // contact location on the pad, pad frame
  double normal_force_n = 0.0;
  bool saturated = false;  // force at or beyond the pad's range
  bool fault = false;      // the pad reports itself unusable (contact then reads false)
  bool stale = false;      // no tactile frame within the stale timeout (or never: no pad)
  TimeNs last_update_ns = 0;
};

struct HandFeedback {
  HandJoints position_rad{};
  HandJoints velocity_rad_s{};  // finite difference of successive cycles
  std::array<TactilePad, kHandFingers> tactile{};
  bool servo_on = false;           // status bit 0 (as reported), or commanded when no status yet
  bool comm_timeout = false;       // status bit 3: the hand stopped hearing torque frames
  bool temperature_fault = false;  // status bit 1 or 4
  bool stale = false;              // position frames older than the stale timeout
  std::uint8_t status = 0;         // raw status byte of the last INFO reply
  TimeNs last_update_ns = 0;       // time of the last complete set of 4 position frames
};

class Hand {
 public:
  virtual ~Hand() = default;

  virtual Status servo_on() = 0;
  virtual Status servo_off() = 0;
  // Joint torques, N·m. kInvalid if any value is not finite. Clamped to the configured limit.
  virtual Status set_torques(const HandJoints& tau_n_m) = 0;
  // Clears the latched faults; a hand that rebooted or never answered is brought up again. The
  // firmware calls it on the host's reset only.
  virtual Status fault_reset() = 0;

  virtual const HandFeedback& feedback() const = 0;
  virtual const DeviceHealth& health() const = 0;
};

}  // namespace gk::hal
