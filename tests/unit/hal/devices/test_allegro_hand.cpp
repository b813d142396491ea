// Allegro hand driver against a hand-written fake hand: init sequence, torque frames only after all
// four position frames, clamping and scaling, servo on/off, staleness, status bits, tactile pads.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bus_fixture.hpp"
#include "fake_allegro_hand.hpp"
#include "hal/devices/allegro_hand.hpp"
#include "hal/protocol/allegro.hpp"
#include "hal/protocol/tactile.hpp"

namespace gk::hal {
namespace {

namespace al = proto::allegro;
namespace tc = proto::tactile;
using test::BusFixture;
using test::FakeHand;

class HandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fx.add_device(fake);
    ASSERT_EQ(hand.configure(config, fx.fw_bus()), Status::kOk);
    ASSERT_EQ(hand.add_routes(fx.dispatcher()), Status::kOk);
  }
  std::function<void(TimeNs)> stepper() {
    return [this](TimeNs now) { hand.step(now); };
  }
  bool start() {
    return fx.run_until(ms(100), stepper(),
                        [this] { return hand.health().state == DeviceState::kOperational; });
  }

  BusFixture fx{"hand"};
  FakeHand fake{fx};
  AllegroHandConfig config;
  AllegroHand hand;
};

TEST_F(HandTest, InitSequenceThenPeriodicPositions) {
  ASSERT_TRUE(start());
  ASSERT_GE(fake.order.size(), 4u);
  EXPECT_EQ(fake.order[0].first, 0x104u);  // SYSTEM_OFF
  EXPECT_EQ(fake.order[1].first, 0x200u);  // INFO
  EXPECT_TRUE(fake.order[1].second);       // as a remote request
  EXPECT_EQ(fake.order[2].first, 0x204u);  // SET_PERIOD
  EXPECT_EQ(fake.order[3].first, 0x100u);  // SYSTEM_ON
  EXPECT_EQ(fake.period_ms, 3);
  EXPECT_TRUE(fake.servo);
  EXPECT_EQ(hand.info().hw_version, 0x0402);
  EXPECT_NEAR(hand.feedback().position_rad[1], 0.2, 1e-3);
  EXPECT_NEAR(hand.feedback().position_rad[3 * 4], 0.3, 1e-3);
  fx.run(ms(300), stepper());
  EXPECT_NEAR(static_cast<double>(hand.cycles()), 100.0, 2.0);  // 333 Hz
  EXPECT_NEAR(hand.feedback().velocity_rad_s[0], 1.0, 0.05);
}

TEST_F(HandTest, TorqueFramesFollowEachCompleteSetScaledAndClamped) {
  ASSERT_TRUE(start());
  HandJoints tau{};
  tau[0] = 0.25;  // 0.25 x 1200 = 300 PWM
  tau[5] = -0.1;  // finger 1 joint 1: -120
  tau[15] = 5.0;  // clamped to the 0.6 limit: 720
  ASSERT_EQ(hand.set_torques(tau), Status::kOk);
  fx.run(ms(30), stepper());
  for (int f = 0; f < 4; ++f) {
    // Every set sent arrived, but the last one may still be on the wire.
    EXPECT_LE(hand.torque_sets_sent() - fake.torques[f].size(), 1u) << f;
    EXPECT_NEAR(static_cast<double>(fake.torques[f].size()), static_cast<double>(fake.position_cycles), 1.0);
  }
  EXPECT_EQ(fake.torques[0].back()[0], 300);
  EXPECT_EQ(fake.torques[1].back()[1], -120);
  EXPECT_EQ(fake.torques[3].back()[3], 720);
  HandJoints bad{};
  bad[2] = NAN;
  EXPECT_EQ(hand.set_torques(bad), Status::kInvalid);
  EXPECT_EQ(fake.torques[0].back()[0], 300);
}

TEST_F(HandTest, NoTorquesUntilAllFourPositionsArrived) {
  fake.skip_finger = 2;
  fx.run(ms(60), stepper());
  EXPECT_EQ(hand.cycles(), 0u);
  EXPECT_EQ(hand.torque_sets_sent(), 0u);
  for (int f = 0; f < 4; ++f) EXPECT_TRUE(fake.torques[f].empty());
  EXPECT_GT(hand.partial_sets(), 5u);
  EXPECT_NE(hand.health().state, DeviceState::kOperational);
  fake.skip_finger = -1;
  fx.run(ms(10), stepper());
  EXPECT_GT(hand.torque_sets_sent(), 0u);
}

TEST_F(HandTest, ServoOffSendsSystemOffAndZeroTorques) {
  ASSERT_TRUE(start());
  HandJoints tau{};
  tau[0] = 0.3;
  hand.set_torques(tau);
  ASSERT_EQ(hand.servo_off(), Status::kOk);
  fx.run(ms(10), stepper());
  EXPECT_FALSE(fake.servo);
  EXPECT_EQ(fake.torques[0].back()[0], 0);  // torque frames keep flowing, at zero
  ASSERT_EQ(hand.servo_on(), Status::kOk);
  fx.run(ms(10), stepper());
  EXPECT_TRUE(fake.servo);
  EXPECT_EQ(fake.torques[0].back()[0], 360);
}

TEST_F(HandTest, StaleWhenPositionsStopAndCommTimeoutReported) {
  ASSERT_TRUE(start());
  fx.run(ms(150), stepper());  // an INFO poll came back with the status byte
  EXPECT_TRUE(hand.feedback().servo_on);
  EXPECT_FALSE(hand.feedback().comm_timeout);
  fake.silent = true;  // positions stop; so do our torque frames, so the hand times out
  fx.run(ms(30), stepper());
  EXPECT_TRUE(hand.feedback().stale);
  EXPECT_EQ(hand.health().state, DeviceState::kStale);
  EXPECT_EQ(hand.health().stale_events, 1u);
  fx.run(ms(200), stepper());
  EXPECT_TRUE(hand.feedback().comm_timeout);
  fake.silent = false;
  fx.run(ms(150), stepper());
  EXPECT_FALSE(hand.feedback().stale);
  EXPECT_FALSE(hand.feedback().comm_timeout);
  EXPECT_EQ(hand.health().state, DeviceState::kOperational);
}

// A hand that restarts answers INFO with servo off and broadcasts nothing (its period is gone): latched as a
// reboot, nothing re-sent until fault_reset(), which brings it up again.
TEST_F(HandTest, RebootIsLatchedAndTheHandBroughtUpOnlyByTheFaultReset) {
  ASSERT_TRUE(start());
  fx.run(ms(150), stepper());
  fake.servo = false;
  fake.period_ms = 0;
  const std::size_t frames_at_reboot = fake.order.size();
  fx.run(ms(300), stepper());
  EXPECT_EQ(hand.fault(), HandFault::kRebooted);
  EXPECT_EQ(hand.health().state, DeviceState::kFault);
  for (std::size_t i = frames_at_reboot; i < fake.order.size(); ++i) {
    CanFrame f;
    f.id = fake.order[i].first;
    f.rtr = fake.order[i].second;
    const auto kind = al::classify(f);
    EXPECT_NE(kind, al::Kind::kSetPeriod) << "SET_PERIOD before the reset";
    EXPECT_NE(kind, al::Kind::kSystemOn) << "SYSTEM_ON before the reset";
  }
  EXPECT_EQ(fake.period_ms, 0);
  ASSERT_EQ(hand.fault_reset(), Status::kOk);
  EXPECT_TRUE(
      fx.run_until(ms(100), stepper(), [this] { return hand.health().state == DeviceState::kOperational; }));
  EXPECT_TRUE(fake.servo);
  EXPECT_EQ(hand.fault(), HandFault::kNone);
}

TEST_F(HandTest, TactilePadsReportContactLocationForceAndGoStale) {
  fake.tip[1].contact = true;
  fake.tip[1].u_m = 0.004;
  fake.tip[1].v_m = -0.002;
  fake.tip[1].normal_force_n = 1.25;
  fake.tip[3].fault = true;
  fake.tip[3].contact = true;
  ASSERT_TRUE(start());
  fx.run(ms(10), stepper());
  const auto& pads = hand.feedback().tactile;
  EXPECT_FALSE(pads[0].contact);
  EXPECT_FALSE(pads[0].stale);
  EXPECT_TRUE(pads[1].contact);
  EXPECT_NEAR(pads[1].location_m[0], 0.004, 1e-4);
  EXPECT_NEAR(pads[1].location_m[1], -0.002, 1e-4);
  EXPECT_NEAR(pads[1].normal_force_n, 1.25, 1e-3);
  EXPECT_TRUE(pads[3].fault);
  EXPECT_FALSE(pads[3].contact);  // a faulty pad never reports contact
  fake.send_tactile = false;
  fx.run(ms(60), stepper());
  EXPECT_TRUE(hand.feedback().tactile[1].stale);
  EXPECT_FALSE(hand.feedback().tactile[1].contact);
  EXPECT_EQ(hand.health().state, DeviceState::kOperational);  // pads are not the hand's liveness
}

TEST_F(HandTest, NoInfoReplyFailsAfterRetries) {
  fake.answer_info = false;
  AllegroHandConfig c = config;
  c.init_timeout_ns = ms(20);
  c.init_retries = 2;
  ASSERT_EQ(hand.configure(c, fx.fw_bus()), Status::kOk);
  fx.run(ms(100), stepper());
  EXPECT_EQ(hand.phase(), HandPhase::kFailed);
  EXPECT_EQ(hand.fault(), HandFault::kNoInfo);
  EXPECT_EQ(hand.health().state, DeviceState::kFault);
  EXPECT_EQ(hand.health().timeouts, 3u);
  EXPECT_EQ(fake.period_ms, 0);  // never configured
  EXPECT_EQ(hand.servo_on(), Status::kFault);
}

TEST_F(HandTest, Version3HardwareUsesItsTorqueScale) {
  fake.hw_version = 0x0302;
  ASSERT_TRUE(start());
  HandJoints tau{};
  tau[0] = 0.25;
  hand.set_torques(tau);
  fx.run(ms(10), stepper());
  EXPECT_EQ(fake.torques[0].back()[0], 200);  // 0.25 x 800
}

}  // namespace
}  // namespace gk::hal
