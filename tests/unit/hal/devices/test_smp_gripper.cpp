// SMP gripper driver against a hand-written fake PG70: subscription, referencing first, MOVE_POS,
// MOVE_GRIP with blocked impulse and force, STOP never queued behind a motion, error impulse + ACK,
// retries, staleness with re-subscription.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bus_fixture.hpp"
#include "fake_pg70.hpp"
#include "hal/devices/smp_gripper.hpp"
#include "hal/protocol/smp.hpp"

namespace gk::hal {
namespace {

namespace smp = proto::smp;
using test::BusFixture;
using test::FakePg70;

class GripperTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fx.add_device(fake);
    ASSERT_EQ(gripper.configure(config, fx.fw_bus()), Status::kOk);
    ASSERT_EQ(gripper.add_routes(fx.dispatcher()), Status::kOk);
  }
  std::function<void(TimeNs)> stepper() {
    return [this](TimeNs now) {
      if ((now / ms(1)) % 10 == 0) gripper.step(now);  // 100 Hz
    };
  }
  bool start() {
    return fx.run_until(ms(100), stepper(),
                        [this] { return gripper.health().state == DeviceState::kOperational; });
  }
  bool referenced() {
    if (gripper.reference() != Status::kOk) return false;
    return fx.run_until(ms(1500), stepper(),
                        [this] { return gripper.feedback().referenced && !gripper.feedback().moving; });
  }

  BusFixture fx{"tool"};
  FakePg70 fake{fx, 12};
  SmpGripperConfig config;
  SmpGripper gripper;
};

TEST_F(GripperTest, SubscribesToStateAndRequiresReferencing) {
  ASSERT_TRUE(start());
  ASSERT_FALSE(fake.requests.empty());
  EXPECT_EQ(fake.requests[0].command, smp::cmd::kGetState);
  EXPECT_NEAR(fake.requests[0].value, 0.010, 1e-6);  // 10 ms period
  EXPECT_NEAR(gripper.feedback().opening_m, 0.03, 1e-6);
  EXPECT_FALSE(gripper.feedback().referenced);
  EXPECT_EQ(gripper.move_pos(0.02, 0.05), Status::kFault);
  EXPECT_EQ(gripper.move_grip(20.0), Status::kFault);
  const std::uint32_t reached_before = gripper.feedback().reached_events;
  ASSERT_TRUE(referenced());
  EXPECT_EQ(fake.requests.back().command, smp::cmd::kReference);
  EXPECT_NEAR(gripper.feedback().opening_m, 0.0, 1e-6);
  EXPECT_EQ(gripper.feedback().reached_events, reached_before + 1);
  EXPECT_EQ(gripper.motion_result(), CommandResult::kAccepted);
}

TEST_F(GripperTest, MovePosReachesAndReportsTheImpulse) {
  ASSERT_TRUE(start());
  ASSERT_TRUE(referenced());
  ASSERT_EQ(gripper.move_pos(0.04, 0.05), Status::kOk);
  EXPECT_FALSE(gripper.feedback().reached);  // cleared by the new motion
  ASSERT_TRUE(fx.run_until(ms(1500), stepper(), [this] { return gripper.feedback().reached; }));
  EXPECT_NEAR(gripper.feedback().impulse_position_m, 0.04, 1e-6);
  EXPECT_NEAR(gripper.last_move_time_s(), 0.8, 1e-3);
  fx.run(ms(20), stepper());
  EXPECT_NEAR(gripper.feedback().opening_m, 0.04, 1e-6);
  EXPECT_FALSE(gripper.feedback().moving);

  EXPECT_EQ(gripper.move_pos(0.08, 0.05), Status::kInvalid);  // beyond 69 mm
  EXPECT_EQ(gripper.move_pos(0.02, 0.0), Status::kInvalid);
  EXPECT_EQ(gripper.move_pos(NAN, 0.01), Status::kInvalid);
}

TEST_F(GripperTest, MoveGripBlocksOnTheObjectWithTheCommandedForce) {
  fake.object_width = 0.025;
  ASSERT_TRUE(start());
  ASSERT_TRUE(referenced());
  ASSERT_EQ(gripper.move_pos(0.05, 0.05), Status::kOk);
  ASSERT_TRUE(fx.run_until(ms(1500), stepper(), [this] { return gripper.feedback().reached; }));
  ASSERT_EQ(gripper.move_grip(40.0), Status::kOk);
  EXPECT_DOUBLE_EQ(gripper.commanded_current_a(), 0.8);  // 40 N / 50 N/A
  EXPECT_EQ(gripper.feedback().force_n, 0.0);
  ASSERT_TRUE(fx.run_until(ms(1500), stepper(), [this] { return gripper.feedback().blocked; }));
  EXPECT_NEAR(fake.grip_current, 0.8, 1e-6);
  EXPECT_EQ(gripper.feedback().blocked_events, 1u);
  EXPECT_NEAR(gripper.feedback().impulse_position_m, 0.025, 1e-6);
  EXPECT_NEAR(gripper.feedback().force_n, 40.0, 1e-9);
  ASSERT_EQ(gripper.move_grip(1000.0), Status::kOk);
  EXPECT_DOUBLE_EQ(gripper.commanded_current_a(), 4.0);  // clamped to max_current_a
  EXPECT_EQ(gripper.move_grip(-1.0), Status::kInvalid);
}

TEST_F(GripperTest, StopIsNotQueuedBehindAnUnacknowledgedMotion) {
  ASSERT_TRUE(start());
  ASSERT_TRUE(referenced());
  fake.ack_motion = false;  // the module stays silent about the motion
  ASSERT_EQ(gripper.move_pos(0.06, 0.05), Status::kOk);
  fx.run(ms(20), stepper());
  ASSERT_EQ(gripper.stop(), Status::kOk);
  fx.run(ms(15), stepper());
  int stops = 0;
  for (const auto& r : fake.requests) stops += r.command == smp::cmd::kStop;
  EXPECT_EQ(stops, 1);
  const double pos = gripper.feedback().opening_m;
  fx.run(ms(100), stepper());
  // Stopped within a step and a state period of the request (0.05 m/s x 20 ms), far from 60 mm.
  EXPECT_NEAR(gripper.feedback().opening_m, pos, 1.5e-3);
  EXPECT_LT(gripper.feedback().opening_m, 0.01);
}

TEST_F(GripperTest, ErrorImpulseLatchesUntilAcknowledged) {
  ASSERT_TRUE(start());
  ASSERT_TRUE(referenced());
  fake.raise_error(smp::error::kTooFast);
  fx.run(ms(20), stepper());
  EXPECT_TRUE(gripper.feedback().error);
  EXPECT_EQ(gripper.feedback().error_code, smp::error::kTooFast);
  EXPECT_EQ(gripper.health().state, DeviceState::kFault);
  EXPECT_EQ(gripper.health().error_code, smp::error::kTooFast);
  EXPECT_EQ(gripper.health().fault_reason, static_cast<std::uint8_t>(GripperFault::kModuleError));
  EXPECT_EQ(gripper.move_pos(0.02, 0.05), Status::kFault);
  ASSERT_EQ(gripper.ack(), Status::kOk);
  fx.run(ms(30), stepper());
  EXPECT_FALSE(gripper.feedback().error);
  EXPECT_EQ(gripper.feedback().error_code, 0);
  EXPECT_EQ(gripper.health().state, DeviceState::kOperational);
  EXPECT_EQ(gripper.move_pos(0.02, 0.05), Status::kOk);
}

TEST_F(GripperTest, UnacknowledgedCommandsAreRetried) {
  ASSERT_TRUE(start());
  ASSERT_TRUE(referenced());
  fake.drop_requests = 1;
  ASSERT_EQ(gripper.move_pos(0.01, 0.05), Status::kOk);
  ASSERT_TRUE(fx.run_until(ms(1500), stepper(), [this] { return gripper.feedback().reached; }));
  EXPECT_EQ(gripper.health().timeouts, 1u);
  int moves = 0;
  for (const auto& r : fake.requests) moves += r.command == smp::cmd::kMovePos;
  EXPECT_EQ(moves, 2);
}

TEST_F(GripperTest, RejectedCommandIsReported) {
  ASSERT_TRUE(start());
  // Bypass the driver's referencing guard by faking the state bit: the module itself refuses.
  fake.referenced = true;
  fx.run(ms(20), stepper());
  fake.referenced = false;
  ASSERT_EQ(gripper.move_pos(0.02, 0.05), Status::kOk);
  fx.run(ms(30), stepper());
  EXPECT_EQ(gripper.motion_result(), CommandResult::kRejected);
  EXPECT_EQ(gripper.last_reject_code(), smp::error::kInitialize);
}

TEST_F(GripperTest, StaleStateIsDetectedAndTheSubscriptionRenewed) {
  ASSERT_TRUE(start());
  fake.forget_subscription();
  fx.run(ms(80), stepper());
  EXPECT_TRUE(gripper.feedback().stale);
  EXPECT_EQ(gripper.health().state, DeviceState::kStale);
  fx.run(ms(100), stepper());
  EXPECT_FALSE(gripper.feedback().stale);
  EXPECT_EQ(gripper.health().state, DeviceState::kOperational);
  int subscriptions = 0;
  for (const auto& r : fake.requests) subscriptions += r.command == smp::cmd::kGetState;
  EXPECT_EQ(subscriptions, 2);
}

// A module that restarts forgets its reference and its subscription: the driver latches the reboot
// (no motion until ack()), and referencing again does not count as one.
TEST_F(GripperTest, ModuleRebootIsLatchedUntilAcknowledged) {
  ASSERT_TRUE(start());
  ASSERT_TRUE(referenced());
  ASSERT_EQ(gripper.move_pos(0.02, 0.05), Status::kOk);
  fx.run(ms(600), stepper());
  EXPECT_EQ(gripper.health().state, DeviceState::kOperational);
  fake.referenced = false;
  fake.forget_subscription();
  fx.run(ms(200), stepper());
  EXPECT_FALSE(gripper.feedback().stale);
  EXPECT_FALSE(gripper.feedback().referenced);
  EXPECT_TRUE(gripper.feedback().error);
  EXPECT_EQ(gripper.fault(), GripperFault::kNone);
  EXPECT_EQ(gripper.health().state, DeviceState::kFault);
  EXPECT_EQ(gripper.health().fault_reason, static_cast<std::uint8_t>(GripperFault::kRebooted));
  EXPECT_EQ(gripper.move_grip(20.0), Status::kFault);
  ASSERT_EQ(gripper.ack(), Status::kOk);
  fx.run(ms(30), stepper());
  EXPECT_EQ(gripper.health().state, DeviceState::kOperational);
  ASSERT_TRUE(referenced());
  EXPECT_EQ(gripper.health().state, DeviceState::kOperational);
}

TEST_F(GripperTest, NoStateAtAllIsAFault) {
  fake.drop_requests = 100;
  fx.run(ms(500), stepper());
  EXPECT_EQ(gripper.fault(), GripperFault::kNoState);
  EXPECT_EQ(gripper.health().state, DeviceState::kFault);
  EXPECT_EQ(gripper.reference(), Status::kFault);
}

}  // namespace
}  // namespace gk::hal
