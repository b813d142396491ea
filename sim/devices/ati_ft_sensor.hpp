#pragma once
// An emulated ATI/Schunk F/T sensor with a CAN interface (the device side of hal/protocol/ati_ft),
// base 0x01 -> ids 0x010..0x01F. It measures the plant's wrist wrench (ft_wrench(), N and N*m in the
// measurement frame).
//
//  - READ_GAUGES (opcode 0, DLC 0) -> two replies: opcode 0 [status, SG0, SG2, SG4], opcode 1
//    [SG1, SG3, SG5]. The gauges are the inverse of the reported calibration: SG = bias +
//    C^-1 * diag(counts per unit) * (W + noise) / unit factor, so a driver computing
//    C * (SG - bias) / counts-per-unit gets the wrench back (plus noise and the sensor's offset).
//    A gauge beyond the int16 range is sent as the saturation marker (32767 / -32768).
//  - READ_MATRIX row (opcode 2, DLC 1) -> opcodes 2, 3, 4 with the row's six floats; row > 5 ignored.
//  - SERIAL (5), ACTIVE_CALIBRATION (6: echo of the index; only 0 exists), COUNTS_PER_UNIT (7),
//    UNIT_CODES (8: N and N*m), FIRMWARE_VERSION (15) answered; RESET (12) has no reply.
//  - Noise: seeded Gaussian, per axis, in N and N*m. `offset` models the unloaded reading the
//    firmware tares away. `gain_error` makes the real response differ from the reported matrix
//    (calibration error: the driver computes (1 + gain_error) * W).
// Replies of other nodes on these ids are ignored; malformed requests are counted and ignored.

#include <array>
#include <cstdint>

#include "hal/protocol/ati_ft.hpp"
#include "sim/devices/emulated_device.hpp"
#include "sim/devices/noise.hpp"

namespace gk::sim {

class Plant;

struct AtiFtSensorConfig {
  std::uint8_t base = proto::ati_ft::kDefaultBase;
  double force_noise_n = 0.0;                // standard deviation per force axis
  double torque_noise_n_m = 0.0;             // standard deviation per torque axis
  std::array<double, 6> offset{};            // added to the wrench (N, N*m): the unloaded reading
  std::array<double, 6> gain_error{};        // relative error of the real response per axis
  std::array<std::int16_t, 6> gauge_bias{};  // electrical zero of the gauges (counts)
  proto::ati_ft::SerialNumber serial = {'F', 'T', '2', '4', '0', '9', '2', ' '};
  proto::ati_ft::FirmwareVersion firmware{2, 1, 7};
  std::uint64_t seed = 0;
};

// The calibration the emulated sensor reports: a cross-coupled 6x6 matrix (rated range about
// +-330 N in x/y, +-990 N in z, +-30 N*m at 25,000 counts), counts per unit 1000/1000, N and N*m.
proto::ati_ft::Calibration default_ft_calibration();

class AtiFtSensor final : public EmulatedDevice {
 public:
  AtiFtSensor(hal::CanBus& port, Plant& plant, const AtiFtSensorConfig& config = {});

  void power_on(TimeNs now) override;
  void step(const Tick& tick) override;
  void publish(const Tick&) override {}

  const proto::ati_ft::Calibration& calibration() const { return calibration_; }
  // The gauge sample for a wrench (N, N*m), without noise (tests).
  proto::ati_ft::GaugeSample gauges_for(const std::array<double, 6>& wrench) const;
  std::uint64_t samples() const { return samples_; }
  std::uint64_t saturated_samples() const { return saturated_; }
  const AtiFtSensorConfig& config() const { return config_; }

 private:
  void handle(const hal::CanFrame& f);
  void send_sample();

  Plant& plant_;
  AtiFtSensorConfig config_;
  NoiseSource noise_;
  proto::ati_ft::Calibration calibration_;
  std::array<std::array<double, 6>, 6> gauge_matrix_{};  // C^-1 * diag(counts per unit), per N / N*m
  bool powered_ = false;
  std::uint64_t samples_ = 0;
  std::uint64_t saturated_ = 0;
};

}  // namespace gk::sim
