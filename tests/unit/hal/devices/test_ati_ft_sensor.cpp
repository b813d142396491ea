// F/T driver against a hand-written fake ATI sensor: calibration read at bring-up, one request per
// step, two-frame assembly, calibration matrix and units, tare, saturation, status faults, staleness.
#include <gtest/gtest.h>

#include <cmath>

#include "bus_fixture.hpp"
#include "fake_ati_ft.hpp"
#include "hal/devices/ati_ft_sensor.hpp"

namespace gk::hal {
namespace {

namespace ft = proto::ati_ft;
using test::BusFixture;
using test::FakeFt;

class FtTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fx.add_device(fake);
    ASSERT_EQ(sensor.configure(config, fx.fw_bus()), Status::kOk);
    ASSERT_EQ(sensor.add_routes(fx.dispatcher()), Status::kOk);
  }
  std::function<void(TimeNs)> stepper() {
    return [this](TimeNs now) { sensor.step(now); };
  }
  bool start() {
    return fx.run_until(ms(100), stepper(),
                        [this] { return sensor.health().state == DeviceState::kOperational; });
  }

  BusFixture fx{"tool"};
  FakeFt fake{fx};
  AtiFtConfig config;
  AtiFtSensor sensor;
};

TEST_F(FtTest, ReadsCalibrationThenConvertsGaugesToAWrench) {
  fake.sample.gauges = {100, -200, 300, 1000, -2000, 4000};
  ASSERT_TRUE(start());
  EXPECT_EQ(sensor.calibration().counts_per_unit.force, 100u);
  EXPECT_FLOAT_EQ(sensor.calibration().matrix[4][4], 0.5f);
  fx.run(ms(5), stepper());
  const Wrench& w = sensor.feedback().wrench;
  EXPECT_NEAR(w.force_n[0], 2.0, 1e-9);  // 2 x 100 / 100
  EXPECT_NEAR(w.force_n[1], -4.0, 1e-9);
  EXPECT_NEAR(w.force_n[2], 6.0, 1e-9);
  EXPECT_NEAR(w.torque_n_m[0], 0.0005, 1e-12);  // 0.5 x 1000 / 1000 N*mm
  EXPECT_NEAR(w.torque_n_m[2], 0.002, 1e-12);
  EXPECT_FALSE(sensor.feedback().saturated);
  EXPECT_GT(sensor.feedback().last_update_ns, 0);
}

TEST_F(FtTest, OneRequestPerStepAndOneSamplePerRequest) {
  ASSERT_TRUE(start());
  const std::uint32_t r0 = sensor.requests();
  const std::uint32_t s0 = sensor.samples();
  fx.run(ms(100), stepper());
  EXPECT_EQ(sensor.requests() - r0, 100u);
  EXPECT_NEAR(static_cast<double>(sensor.samples() - s0), 100.0, 1.0);
}

TEST_F(FtTest, TareRemovesTheBias) {
  fake.sample.gauges = {50, 60, 70, 80, 90, 100};
  ASSERT_TRUE(start());
  ASSERT_EQ(sensor.tare(), Status::kOk);
  EXPECT_TRUE(sensor.feedback().tare_in_progress);
  fx.run(ms(40), stepper());
  EXPECT_FALSE(sensor.feedback().tare_in_progress);
  EXPECT_TRUE(sensor.feedback().tared);
  EXPECT_EQ(sensor.bias()[2], 70);
  EXPECT_NEAR(sensor.feedback().wrench.force_n[2], 0.0, 1e-12);
  fake.sample.gauges[2] = 170;  // +100 counts -> +2 N
  fx.run(ms(3), stepper());
  EXPECT_NEAR(sensor.feedback().wrench.force_n[2], 2.0, 1e-9);
}

TEST_F(FtTest, SaturatedSamplesKeepTheLastWrench) {
  fake.sample.gauges = {100, 0, 0, 0, 0, 0};
  ASSERT_TRUE(start());
  fx.run(ms(3), stepper());
  fake.sample.gauges = {ft::kSaturatedHigh, 0, 0, 0, 0, 0};
  fx.run(ms(3), stepper());
  EXPECT_TRUE(sensor.feedback().saturated);
  EXPECT_NEAR(sensor.feedback().wrench.force_n[0], 2.0, 1e-9);
  EXPECT_EQ(sensor.health().state, DeviceState::kOperational);  // overload is not a comm fault
  fake.sample.gauges = {200, 0, 0, 0, 0, 0};
  fx.run(ms(3), stepper());
  EXPECT_FALSE(sensor.feedback().saturated);
  EXPECT_NEAR(sensor.feedback().wrench.force_n[0], 4.0, 1e-9);
}

TEST_F(FtTest, CriticalStatusBitsAreAFaultWhileTheyLast) {
  ASSERT_TRUE(start());
  fake.sample.status = ft::status_bit::kSupplyLow | ft::status_bit::kAnyError;
  fx.run(ms(3), stepper());
  EXPECT_EQ(sensor.health().state, DeviceState::kFault);
  EXPECT_EQ(sensor.health().fault_reason, static_cast<std::uint8_t>(FtFault::kSensorStatus));
  EXPECT_EQ(sensor.feedback().status, fake.sample.status);
  fake.sample.status = 0;
  fx.run(ms(3), stepper());
  EXPECT_EQ(sensor.health().state, DeviceState::kOperational);
  EXPECT_EQ(sensor.health().fault_events, 1u);
}

TEST_F(FtTest, StaleWhenRepliesStop) {
  ASSERT_TRUE(start());
  fake.answer_gauges = false;
  fx.run(ms(15), stepper());
  EXPECT_TRUE(sensor.feedback().stale);
  EXPECT_EQ(sensor.health().state, DeviceState::kStale);
  EXPECT_EQ(sensor.tare(), Status::kFault);
  fake.answer_gauges = true;
  fx.run(ms(3), stepper());
  EXPECT_FALSE(sensor.feedback().stale);
}

TEST_F(FtTest, MissingCalibrationRepliesFailAfterRetries) {
  fake.answer_calibration = false;
  fx.run(ms(1000), stepper());
  EXPECT_EQ(sensor.phase(), FtPhase::kFailed);
  EXPECT_EQ(sensor.fault(), FtFault::kNoCalibration);
  EXPECT_EQ(fake.calibration_requests, 3);
  EXPECT_EQ(sensor.health().state, DeviceState::kFault);
  EXPECT_EQ(fake.gauge_requests, 0);
}

TEST_F(FtTest, ConfiguredCalibrationSkipsTheReads) {
  AtiFtConfig c;
  c.read_calibration = false;
  for (int i = 0; i < 6; ++i) c.calibration.matrix[i][i] = 1.0f;
  c.calibration.counts_per_unit = {10, 10};
  c.calibration.units = {static_cast<std::uint8_t>(ft::ForceUnit::kN),
                         static_cast<std::uint8_t>(ft::TorqueUnit::kNm)};
  ASSERT_EQ(sensor.configure(c, fx.fw_bus()), Status::kOk);
  fake.sample.gauges = {10, 20, 30, 40, 50, 60};
  ASSERT_TRUE(start());
  fx.run(ms(3), stepper());
  EXPECT_EQ(fake.calibration_requests, 0);
  EXPECT_NEAR(sensor.feedback().wrench.torque_n_m[2], 6.0, 1e-9);
  c.calibration.counts_per_unit.force = 0;
  EXPECT_EQ(sensor.configure(c, fx.fw_bus()), Status::kInvalid);
}

}  // namespace
}  // namespace gk::hal
