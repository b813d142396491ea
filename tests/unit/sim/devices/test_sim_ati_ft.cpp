// ATI/Schunk F/T CAN conformance of the emulated sensor (sim/devices/ati_ft_sensor), base 0x01 on bus tool.
#include <gtest/gtest.h>

#include <cmath>

#include "hal/protocol/ati_ft.hpp"
#include "tests/unit/sim/devices/sim_master.hpp"

namespace gk::sim::test {
namespace {

namespace ft = proto::ati_ft;

class FtMaster : public Master {
 public:
  using Master::Master;
  // Reads the calibration the way a driver does: 6 matrix rows, counts per unit, unit codes.
  ft::Calibration read_calibration() {
    ft::Calibration cal;
    for (std::uint8_t row = 0; row < 6; ++row) {
      const std::size_t from = mark();
      send(ft::encode_read_matrix(row));
      step(3);
      int parts = 0;
      for (const hal::CanFrame& f : rx_from(from)) {
        const auto p = ft::decode_matrix_part(f);
        if (!p) continue;
        cal.matrix[row][2u * p->part] = p->values[0];
        cal.matrix[row][2u * p->part + 1] = p->values[1];
        ++parts;
      }
      EXPECT_EQ(parts, 3) << "row " << int(row);
    }
    send(ft::encode_read_counts_per_unit());
    cal.counts_per_unit = *ft::decode_counts_per_unit(
        *wait_for([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kCountsPerUnit; }, 5));
    send(ft::encode_read_unit_codes());
    cal.units = *ft::decode_unit_codes(
        *wait_for([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kUnitCodes; }, 5));
    return cal;
  }
  std::optional<ft::GaugeSample> sample() {
    ft::GaugeAssembler assembler;
    const std::size_t from = mark();
    send(ft::encode_read_gauges());
    step(2);
    for (const hal::CanFrame& f : rx_from(from)) {
      if (assembler.feed(f)) return assembler.sample();
    }
    return std::nullopt;
  }
  std::vector<hal::CanFrame> rx_from(std::size_t from) {
    return matching([](const hal::CanFrame&) { return true; }, from);
  }
};

TEST(SimAtiFt, ReadsTheToolWeightThroughTheCalibration) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  FtMaster m(sim, "tool");
  m.step(2);
  const ft::Calibration cal = m.read_calibration();
  EXPECT_EQ(cal.counts_per_unit.force, 1000u);
  EXPECT_EQ(cal.units.force, static_cast<std::uint8_t>(ft::ForceUnit::kN));
  EXPECT_EQ(cal.matrix, default_ft_calibration().matrix);
  m.step(200);  // let the arm settle on its brakes
  const auto s = m.sample();
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->saturated());
  const auto w = ft::compute_ft(cal, *s, {});
  ASSERT_TRUE(w.has_value());
  const Wrench truth = sim.plant().ft_wrench();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(w->force[i], truth[static_cast<int>(i)], 0.05) << "F" << i;
    EXPECT_NEAR(w->torque[i], truth[static_cast<int>(i) + 3], 0.005) << "T" << i;
  }
  // The known load: the tool's weight, gripper housing and jaws (1.7 kg), hanging straight down.
  const double mass =
      sim.plant().config().gripper.housing_mass_kg + 2 * sim.plant().config().gripper.jaw_mass_kg;
  const double norm =
      std::sqrt(w->force[0] * w->force[0] + w->force[1] * w->force[1] + w->force[2] * w->force[2]);
  EXPECT_NEAR(norm, mass * units::kGravity, 0.3);
  EXPECT_NEAR(w->force[2], mass * units::kGravity, 0.3) << "tool z points down";
}

TEST(SimAtiFt, NoiseAndOffsetAreSeededAndAsConfigured) {
  Scenario s = base_scenario(ToolKind::kGripper);
  s.ft.force_noise_n = 0.5;
  s.ft.torque_noise_n_m = 0.01;
  s.ft.offset = {2.0, -1.0, 0.0, 0.0, 0.0, 0.05};
  Simulator sim(s);
  FtMaster m(sim, "tool");
  m.step(200);
  const Wrench truth = sim.plant().ft_wrench();
  const ft::Calibration cal = default_ft_calibration();
  const int n = 300;
  double sum = 0, sum2 = 0, sum_tz = 0;
  for (int k = 0; k < n; ++k) {
    const auto sample = m.sample();
    ASSERT_TRUE(sample.has_value());
    const auto w = ft::compute_ft(cal, *sample, {});
    ASSERT_TRUE(w.has_value());
    sum += w->force[0];
    sum2 += w->force[0] * w->force[0];
    sum_tz += w->torque[2];
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, truth[0] + 2.0, 0.12);
  EXPECT_NEAR(sd, 0.5, 0.1);
  EXPECT_NEAR(sum_tz / n, truth[5] + 0.05, 0.004);
}

TEST(SimAtiFt, SaturatedGaugesCarryTheMarker) {
  Scenario s = base_scenario(ToolKind::kGripper);
  s.ft.offset = {0.0, 0.0, 3000.0, 0.0, 0.0, 0.0};  // far beyond the 990 N rating
  Simulator sim(s);
  FtMaster m(sim, "tool");
  m.step(2);
  const auto sample = m.sample();
  ASSERT_TRUE(sample.has_value());
  EXPECT_TRUE(sample->saturated());
  EXPECT_EQ(ft::compute_ft(default_ft_calibration(), *sample, {}).status(), Status::kOutOfRange);
  EXPECT_EQ(sim.ft()->saturated_samples(), 1u);
  // Within the rating nothing saturates.
  EXPECT_FALSE(sim.ft()->gauges_for({300, -300, 900, 25, -25, 25}).saturated());
  EXPECT_TRUE(sim.ft()->gauges_for({0, 0, 0, 0, 0, 60}).saturated());
}

TEST(SimAtiFt, AnswersInfoOpcodesAndIgnoresMalformedRequests) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  FtMaster m(sim, "tool");
  m.step(2);
  m.send(ft::encode_read_serial());
  const auto serial =
      m.wait_for([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kSerial; }, 5);
  ASSERT_TRUE(serial.has_value());
  EXPECT_EQ(ft::decode_serial(*serial)->at(0), 'F');
  m.send(ft::encode_read_firmware_version());
  const auto fw =
      m.wait_for([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kFirmwareVersion; }, 5);
  ASSERT_TRUE(fw.has_value());
  EXPECT_EQ(ft::decode_firmware_version(*fw)->major, 2);
  m.send(ft::encode_set_active_calibration(0));
  EXPECT_TRUE(
      m.wait_for([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kActiveCalibration; }, 5)
          .has_value());
  // READ_GAUGES with a payload is no request the sensor knows.
  hal::CanFrame bad = ft::encode_read_gauges();
  bad.len = 3;
  const std::size_t from = m.mark();
  m.send(bad);
  m.step(5);
  EXPECT_EQ(m.count([](const hal::CanFrame& f) { return ft::classify(f, 1) == ft::Kind::kGauges1; }, from),
            0u);
  EXPECT_EQ(sim.ft()->counters().rx_malformed, 1u);
  m.send(ft::encode_reset());
  m.step(3);
  EXPECT_EQ(sim.ft()->counters().tx_frames, 3u) << "serial, firmware, calibration echo; no reset reply";
}

}  // namespace
}  // namespace gk::sim::test
