#pragma once
// The wrist force/torque sensor as firmware sees it (ATI/Schunk FTM class on CAN).
// Implemented by hal/devices/ati_ft_sensor. Units: N, N·m, sensor frame.
//
// Contract (real-time safe, allocation-free, non-blocking): the driver requests a sample every step
// (1 kHz) and publishes the wrench once both gauge frames of a sample arrived.

#include <array>
#include <cstdint>

#include "hal/api/devices/device_health.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

struct Wrench {
  std::array<double, 3> force_n{};
  std::array<double, 3> torque_n_m{};
};

struct FtFeedback {
  Wrench wrench;           // calibrated, bias removed
  bool saturated = false;  // some gauge at -32768 or 32767 in the last sample (wrench not updated)
  bool stale = false;      // no complete sample within the stale timeout
  bool tare_in_progress = false;
  bool tared = false;        // a bias has been taken since configure
  std::uint16_t status = 0;  // sensor status word of the last sample (0: fine)
  TimeNs last_update_ns = 0;
};

class FtSensor {
 public:
  virtual ~FtSensor() = default;

  // Takes the bias from the average of the next N samples (N configured); the wrench reads
  // about zero afterwards. kFault while stale.
  virtual Status tare() = 0;

  virtual const FtFeedback& feedback() const = 0;
  virtual const DeviceHealth& health() const = 0;
};

}  // namespace gk::hal
