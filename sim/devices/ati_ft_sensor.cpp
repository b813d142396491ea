#include "sim/devices/ati_ft_sensor.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace ft = proto::ati_ft;

namespace {

// Resolution per gauge count at counts-per-unit 1 (N or N*m per count): 25,000 counts span the rating.
constexpr std::array<double, 6> kResolution = {330.0 / 25000, 330.0 / 25000, 990.0 / 25000,
                                               30.0 / 25000,  30.0 / 25000,  30.0 / 25000};
// Cross coupling of a real strain-gauge transducer (relative, rows = Fx..Tz, columns = SG0..SG5).
constexpr double kCoupling[6][6] = {
    {1.000, 0.031, -0.018, 0.012, -0.025, 0.008}, {-0.022, 1.000, 0.027, -0.015, 0.010, -0.019},
    {0.014, -0.011, 1.000, 0.021, -0.016, 0.024}, {0.009, 0.017, -0.013, 1.000, 0.028, -0.012},
    {-0.026, 0.008, 0.019, -0.021, 1.000, 0.015}, {0.011, -0.023, 0.016, 0.013, -0.009, 1.000},
};
constexpr std::uint32_t kCountsPerUnit = 1000;

}  // namespace

ft::Calibration default_ft_calibration() {
  ft::Calibration cal;
  cal.counts_per_unit = {kCountsPerUnit, kCountsPerUnit};
  cal.units = {static_cast<std::uint8_t>(ft::ForceUnit::kN), static_cast<std::uint8_t>(ft::TorqueUnit::kNm)};
  for (std::size_t r = 0; r < 6; ++r) {
    for (std::size_t c = 0; c < 6; ++c) {
      cal.matrix[r][c] = static_cast<float>(kResolution[r] * kCountsPerUnit * kCoupling[r][c]);
    }
  }
  return cal;
}

AtiFtSensor::AtiFtSensor(hal::CanBus& port, Plant& plant, const AtiFtSensorConfig& config)
    : EmulatedDevice(port, "ft"), plant_(plant), config_(config), noise_(config.seed) {
  calibration_ = default_ft_calibration();
  // FT = C (SG - bias) / cpu  =>  SG - bias = C^-1 diag(cpu) FT. Use the float matrix the driver reads.
  Eigen::Matrix<double, 6, 6> c;
  for (int r = 0; r < 6; ++r) {
    for (int k = 0; k < 6; ++k)
      c(r, k) =
          static_cast<double>(calibration_.matrix[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)]);
  }
  Eigen::Matrix<double, 6, 6> g = c.inverse();
  for (int k = 0; k < 6; ++k) g.col(k) *= static_cast<double>(kCountsPerUnit);
  for (int r = 0; r < 6; ++r) {
    for (int k = 0; k < 6; ++k)
      gauge_matrix_[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)] = g(r, k);
  }
}

void AtiFtSensor::power_on(TimeNs now) {
  (void)now;
  powered_ = true;
}

ft::GaugeSample AtiFtSensor::gauges_for(const std::array<double, 6>& w) const {
  ft::GaugeSample s;
  for (std::size_t r = 0; r < 6; ++r) {
    double g = static_cast<double>(config_.gauge_bias[r]);
    for (std::size_t k = 0; k < 6; ++k) g += gauge_matrix_[r][k] * w[k];
    const double rounded = std::round(g);
    if (rounded >= 32767.0) {
      s.gauges[r] = ft::kSaturatedHigh;
    } else if (rounded <= -32768.0) {
      s.gauges[r] = ft::kSaturatedLow;
    } else {
      s.gauges[r] = static_cast<std::int16_t>(rounded);
    }
  }
  return s;
}

void AtiFtSensor::send_sample() {
  const Wrench measured = plant_.ft_wrench();
  std::array<double, 6> w{};
  for (std::size_t i = 0; i < 6; ++i) {
    const double noise = noise_.gaussian(i < 3 ? config_.force_noise_n : config_.torque_noise_n_m);
    w[i] = measured[static_cast<int>(i)] * (1.0 + config_.gain_error[i]) + config_.offset[i] + noise;
  }
  const ft::GaugeSample s = gauges_for(w);
  ++samples_;
  if (s.saturated()) ++saturated_;
  const ft::GaugeFrames frames = ft::encode_gauges(s, config_.base);
  send(frames.first);
  send(frames.second);
}

void AtiFtSensor::handle(const hal::CanFrame& f) {
  const std::uint8_t base = config_.base;
  switch (ft::classify(f, base)) {
    case ft::Kind::kReadGaugesRequest:
      send_sample();
      return;
    case ft::Kind::kReadMatrixRequest: {
      const Expected<std::uint8_t> row = ft::decode_read_matrix(f, base);
      if (!row || *row > 5) break;
      const ft::MatrixRowFrames frames = ft::encode_matrix_row(calibration_.matrix[*row], base);
      for (const hal::CanFrame& part : frames.frames) send(part);
      return;
    }
    case ft::Kind::kSerialRequest:
      send(ft::encode_serial(config_.serial, base));
      return;
    case ft::Kind::kActiveCalibration: {
      const Expected<std::uint8_t> index = ft::decode_active_calibration(f, base);
      if (!index) break;
      if (*index != 0) {
        counters_.rx_unexpected.inc();  // only calibration 0 exists: no echo
        return;
      }
      send(ft::encode_set_active_calibration(0, base));
      return;
    }
    case ft::Kind::kCountsPerUnitRequest:
      send(ft::encode_counts_per_unit(calibration_.counts_per_unit, base));
      return;
    case ft::Kind::kUnitCodesRequest:
      send(ft::encode_unit_codes(calibration_.units, base));
      return;
    case ft::Kind::kReset:
      return;
    case ft::Kind::kFirmwareVersionRequest:
      send(ft::encode_firmware_version(config_.firmware, base));
      return;
    case ft::Kind::kGauges1:
    case ft::Kind::kGauges2:
    case ft::Kind::kMatrixPart:
    case ft::Kind::kSerial:
    case ft::Kind::kCountsPerUnit:
    case ft::Kind::kUnitCodes:
    case ft::Kind::kFirmwareVersion:
      counters_.rx_ignored.inc();  // replies: what the sensor sends
      return;
    case ft::Kind::kUnknown:
      if ((f.id >> 4) != base || f.extended) {
        counters_.rx_ignored.inc();
        return;
      }
      break;
  }
  counters_.rx_malformed.inc();
}

void AtiFtSensor::step(const Tick& tick) {
  (void)tick;
  hal::CanFrame f;
  while (receive(f)) {
    if (!powered_) {
      counters_.rx_ignored.inc();
      continue;
    }
    handle(f);
  }
}

}  // namespace gk::sim
