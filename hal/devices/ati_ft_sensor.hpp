#pragma once
// ATI / Schunk F/T sensor driver (hal/protocol/ati_ft.hpp). Shares the tool bus with the SMP gripper:
// routes the 16 ids base << 4 | opcode only.
//
// Bring-up with read_calibration: counts per unit (opcode 7), unit codes (8), then the six matrix rows
// (opcode 2, three reply frames each); every request retried on a timeout, then kFailed
// (FtFault::kNoCalibration). Without it, the calibration in the config is used as is.
// Running: step() (at the F/T rate, 1 kHz) sends one READ_GAUGES request; the two reply frames are
// paired by the protocol's GaugeAssembler. A complete sample gives
//   wrench = C (SG - bias) / counts-per-unit, converted to N and N*m by the unit codes;
// a saturated sample (a gauge at -32768/32767) sets `saturated` and keeps the previous wrench; status
// bits in the critical mask put the device in kFault (FtFault::kSensorStatus) while they last.
// tare(): the bias becomes the mean gauges of the next tare_samples unsaturated samples.
// Stale: no complete sample for stale_timeout.
// Real-time: configure() is configure-time; everything else is allocation-free and bounded.

#include <array>
#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/devices/ft_sensor.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/devices/device_link.hpp"
#include "hal/devices/frame_dispatcher.hpp"
#include "hal/protocol/ati_ft.hpp"

namespace gk::hal {

// Defaults are the firmware parameters' (ft.*, hal/base/param_defaults.hpp).
struct AtiFtConfig {
  std::uint8_t base = param_defaults::ft::base_id;
  DurationNs stale_timeout_ns = ms(param_defaults::ft::stale_timeout_ms);
  std::uint16_t tare_samples = param_defaults::ft::tare_samples;
  bool read_calibration = param_defaults::ft::read_calibration;
  DurationNs calibration_timeout_ns = ms(param_defaults::ft::calibration_timeout_ms);
  std::uint8_t calibration_retries = 2;
  proto::ati_ft::Calibration calibration{};  // used when !read_calibration
};

enum class FtFault : std::uint8_t { kNone = 0, kNoCalibration, kBadCalibration, kSensorStatus };
const char* to_string(FtFault f);

enum class FtPhase : std::uint8_t { kCountsPerUnit, kUnitCodes, kMatrix, kRunning, kFailed };

class AtiFtSensor final : public FtSensor, public FrameSink {
 public:
  Status configure(const AtiFtConfig& config, CanBus& bus);
  Status add_routes(FrameDispatcher& dispatcher) {
    return dispatcher.add_route(proto::ati_ft::can_id(config_.base, 0), 0x7F0, *this);
  }

  void step(TimeNs now_ns);
  void on_frame(const CanFrame& frame, TimeNs now_ns) override;

  Status tare() override;
  const FtFeedback& feedback() const override { return feedback_; }
  const DeviceHealth& health() const override { return health_; }

  FtPhase phase() const { return phase_; }
  FtFault fault() const { return fault_; }
  const proto::ati_ft::Calibration& calibration() const { return cal_; }
  const std::array<std::int16_t, 6>& bias() const { return bias_; }
  const proto::ati_ft::GaugeSample& last_sample() const { return sample_; }
  std::uint32_t samples() const { return samples_; }
  std::uint32_t requests() const { return requests_; }

 private:
  void request(TimeNs now);
  void on_sample(const proto::ati_ft::GaugeSample& s, TimeNs now);
  void refresh(TimeNs now);
  void fail(FtFault f);

  AtiFtConfig config_;
  CanBus* bus_ = nullptr;
  FtPhase phase_ = FtPhase::kCountsPerUnit;
  FtFault fault_ = FtFault::kNone;
  bool started_ = false;
  bool waiting_ = false;
  TimeNs deadline_ns_ = 0;
  std::uint8_t tries_ = 0;
  std::uint8_t row_ = 0;
  std::uint8_t parts_ = 0;  // bit mask of the current row's parts
  proto::ati_ft::Calibration cal_{};
  proto::ati_ft::GaugeAssembler assembler_;
  proto::ati_ft::GaugeSample sample_{};
  std::array<std::int16_t, 6> bias_{};
  std::array<std::int64_t, 6> tare_sum_{};
  std::uint16_t tare_count_ = 0;
  Freshness fresh_;
  bool status_bad_ = false;
  std::uint32_t samples_ = 0;
  std::uint32_t requests_ = 0;
  FtFeedback feedback_;
  DeviceHealth health_;
};

}  // namespace gk::hal
