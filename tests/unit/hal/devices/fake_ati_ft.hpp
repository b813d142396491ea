#pragma once
// A tiny ATI F/T sensor for tests, written from hal/protocol/ati_ft.hpp (not from sim/devices): answers
// READ_GAUGES with its two frames, counts per unit, unit codes and matrix rows; `sample` is what it reads.

#include <array>

#include "bus_fixture.hpp"
#include "hal/protocol/ati_ft.hpp"

namespace gk::test {

namespace ft = proto::ati_ft;
using hal::CanFrame;

class FakeFt final : public FakeDevice {
 public:
  explicit FakeFt(BusFixture& fx) : fx_(fx) {
    // A diagonal calibration: Fx..Fz = 2 x SG0..SG2, Tx..Tz = 0.5 x SG3..SG5 (before counts per unit).
    for (int i = 0; i < 6; ++i) matrix[i][i] = i < 3 ? 2.0f : 0.5f;
  }
  bool answer_calibration = true;
  bool answer_gauges = true;
  ft::GaugeSample sample;
  std::array<std::array<float, 6>, 6> matrix{};
  ft::CountsPerUnit cpu{100, 1000};
  ft::UnitCodes units{static_cast<std::uint8_t>(ft::ForceUnit::kN),
                      static_cast<std::uint8_t>(ft::TorqueUnit::kNmm)};
  int gauge_requests = 0;
  int calibration_requests = 0;

  void on_frame(const CanFrame& f, TimeNs) override {
    switch (ft::classify(f, ft::kDefaultBase)) {
      case ft::Kind::kReadGaugesRequest: {
        ++gauge_requests;
        if (!answer_gauges) return;
        const ft::GaugeFrames g = ft::encode_gauges(sample);
        fx_.device_send(g.first);
        fx_.device_send(g.second);
        return;
      }
      case ft::Kind::kCountsPerUnitRequest:
        ++calibration_requests;
        if (answer_calibration) fx_.device_send(ft::encode_counts_per_unit(cpu));
        return;
      case ft::Kind::kUnitCodesRequest:
        ++calibration_requests;
        if (answer_calibration) fx_.device_send(ft::encode_unit_codes(units));
        return;
      case ft::Kind::kReadMatrixRequest: {
        ++calibration_requests;
        if (!answer_calibration) return;
        const auto row = ft::decode_read_matrix(f).value();
        for (const CanFrame& part : ft::encode_matrix_row(matrix[row]).frames) fx_.device_send(part);
        return;
      }
      default:
        return;
    }
  }

 private:
  BusFixture& fx_;
};

}  // namespace gk::test
