// CiA 402 master against six hand-written fake drives on the in-process bus: bring-up from power-on,
// SDO retries/aborts, the power state machine, CSP tracking with clamping, staleness, EMCY + fault
// reset, quick stop, and a drive rebooting.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "bus_fixture.hpp"
#include "fake_cia402_drive.hpp"
#include "hal/devices/cia402_arm.hpp"

namespace gk::hal {
namespace {

using test::BusFixture;
using test::FakeDrive;
namespace co = proto::canopen;
namespace ds = proto::cia402;

class ArmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (std::uint8_t j = 0; j < kArmJoints; ++j) {
      drives[j] = std::make_unique<FakeDrive>(fx, static_cast<std::uint8_t>(3 + j), 0.1 * j);
      fx.add_device(*drives[j]);
    }
    config.boot_timeout_ns = ms(400);
    ASSERT_EQ(arm.configure(config, fx.fw_bus()), Status::kOk);
    ASSERT_EQ(arm.add_routes(fx.dispatcher()), Status::kOk);
  }
  // The executive's schedule: pump every 1 ms (fixture), arm step every 4 ms.
  std::function<void(TimeNs)> stepper() {
    return [this](TimeNs now) {
      if ((now / ms(1)) % 4 == 0) arm.step(now);
    };
  }
  void boot_all() {
    for (auto& d : drives) d->boot(fx.now());
  }
  bool bring_up() {
    boot_all();
    return fx.run_until(ms(500), stepper(),
                        [this] { return arm.health().state == DeviceState::kOperational; });
  }
  bool enable() {
    if (arm.enable() != Status::kOk) return false;
    return fx.run_until(ms(200), stepper(), [this] { return arm.feedback().operational; });
  }

  BusFixture fx{"arm"};
  std::array<std::unique_ptr<FakeDrive>, kArmJoints> drives;
  // A small step shows the per-cycle clamp within a few cycles; no master heartbeat unless a test asks.
  Cia402ArmConfig config = [] {
    Cia402ArmConfig c;
    c.max_target_step_rad = 0.01;
    c.master_heartbeat_ms = 0;
    return c;
  }();
  Cia402Arm arm;
};

TEST_F(ArmTest, BringUpConfiguresEveryDriveAndStartsIt) {
  ASSERT_TRUE(bring_up()) << to_string(arm.health().state) << " " << to_string(arm.fault());
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const FakeDrive& d = *drives[j];
    EXPECT_EQ(d.od(ds::object::kModesOfOperation, 0), 8u) << j;  // CSP
    EXPECT_EQ(d.od(co::object::kProducerHeartbeatTime, 0), 100u) << j;
    EXPECT_EQ(d.nmt(), co::NmtState::kOperational) << j;
    EXPECT_EQ(d.nmt_starts, 1) << j;
    EXPECT_EQ(arm.node_status(j).phase, ArmNodePhase::kRunning);
    // 0x60C2 is optional: this drive does not have it, the abort was tolerated.
    EXPECT_NE(arm.node_status(j).last_sdo_abort, 0u);
    EXPECT_NEAR(arm.feedback().position_rad[j], 0.1 * static_cast<double>(j), 1e-4);
  }
  EXPECT_FALSE(arm.feedback().operational);  // started but not enabled
  fx.run(ms(12), stepper());
  EXPECT_EQ(arm.feedback().drive_state[0], DriveState::kReadyToSwitchOn);  // disabled = shutdown (0x06)
  EXPECT_GT(drives[0]->syncs, 0);
  EXPECT_EQ(arm.fault(), ArmFault::kNone);
}

TEST_F(ArmTest, EnableWalksTheStateMachineFromStatuswords) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  for (const auto& d : drives) {
    EXPECT_EQ(d->state(), ds::State::kOperationEnabled);
    // 0x06 (shutdown), 0x07 (switch on), 0x0F (enable operation), in that order.
    std::vector<std::uint16_t> want = {0x06, 0x07, 0x0F};
    EXPECT_EQ(d->controlwords, want);
  }
  EXPECT_EQ(arm.health().state, DeviceState::kOperational);
  EXPECT_TRUE(arm.feedback().operational);
  // Enabling held the actual positions: nothing moved.
  for (std::size_t j = 0; j < kArmJoints; ++j)
    EXPECT_NEAR(drives[j]->position(), 0.1 * static_cast<double>(j), 1e-4);
}

TEST_F(ArmTest, CspTargetsAreTrackedClampedPerStepAndToLimits) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  ArmJoints q = arm.feedback().position_rad;
  q[0] += 0.004;  // below the 0.01 rad step
  q[1] += 0.5;    // far: clamped to 0.01 rad per cycle
  q[2] = 10.0;    // beyond the joint limit 3.1
  ASSERT_EQ(arm.set_position_targets(q), Status::kOk);
  fx.run(ms(12), stepper());
  EXPECT_NEAR(drives[0]->position(), 0.004, 1e-4);
  const double moved1 = drives[1]->position() - 0.1;
  EXPECT_GT(moved1, 0.009);
  EXPECT_LT(moved1, 0.031);  // at most 3 cycles x 0.01
  fx.run(ms(2000), [&](TimeNs now) {
    if ((now / ms(1)) % 4 == 0) {
      arm.set_position_targets(q);
      arm.step(now);
    }
  });
  EXPECT_NEAR(drives[1]->position(), 0.6, 1e-4);
  EXPECT_NEAR(drives[2]->position(), 3.1, 1e-4);
  EXPECT_GT(arm.targets_clamped(), 0u);
  EXPECT_NEAR(arm.feedback().position_rad[1], 0.6, 1e-4);

  ArmJoints bad = q;
  bad[3] = std::nan("");
  EXPECT_EQ(arm.set_position_targets(bad), Status::kInvalid);
}

TEST_F(ArmTest, VelocityIsEstimatedFromSuccessiveSamples) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  ArmJoints q = arm.feedback().position_rad;
  fx.run(ms(200), [&](TimeNs now) {
    if ((now / ms(1)) % 4 == 0) {
      q[4] += 0.002;  // 0.002 rad per 4 ms = 0.5 rad/s
      arm.set_position_targets(q);
      arm.step(now);
    }
  });
  // Positions travel in 0.001 degree counts: one count per cycle is 0.0044 rad/s.
  EXPECT_NEAR(arm.feedback().velocity_rad_s[4], 0.5, 5e-3);
  EXPECT_NEAR(arm.feedback().velocity_rad_s[0], 0.0, 1e-6);
}

TEST_F(ArmTest, SilentDrivesGetResetCommunicationThenBootTimeout) {
  drives[2]->answer_reset = false;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    if (j != 2) drives[j]->boot(0);
  }
  fx.run(ms(300), stepper());
  EXPECT_EQ(drives[2]->nmt_resets, 1);  // provoked at half the boot timeout
  EXPECT_TRUE(arm.node_status(2).reset_sent);
  fx.run(ms(200), stepper());
  EXPECT_EQ(arm.node_status(2).phase, ArmNodePhase::kFailed);
  EXPECT_EQ(arm.fault(), ArmFault::kBootTimeout);
  EXPECT_EQ(arm.health().state, DeviceState::kFault);
  EXPECT_EQ(arm.health().error_source, 2);
  EXPECT_EQ(arm.enable(), Status::kFault);
}

TEST_F(ArmTest, ResetCommunicationRecoversADriveThatMissedItsBootUp) {
  // Drives are up already but silent (no heartbeat configured yet): the master provokes a boot-up.
  ASSERT_TRUE(
      fx.run_until(ms(600), stepper(), [this] { return arm.health().state == DeviceState::kOperational; }));
  for (const auto& d : drives) EXPECT_EQ(d->nmt_resets, 1);
}

TEST_F(ArmTest, SdoTimeoutsAreRetried) {
  drives[1]->drop_sdo_requests = 2;
  ASSERT_TRUE(bring_up());
  EXPECT_EQ(arm.node_status(1).sdo_timeouts, 2u);
  EXPECT_EQ(arm.health().timeouts, 2u);
  EXPECT_EQ(arm.fault(), ArmFault::kNone);
}

TEST_F(ArmTest, SdoTimeoutAfterRetriesFailsTheDrive) {
  drives[1]->drop_sdo_requests = 100;
  boot_all();
  fx.run(ms(400), stepper());
  EXPECT_EQ(arm.node_status(1).phase, ArmNodePhase::kFailed);
  EXPECT_EQ(arm.fault(), ArmFault::kSdoTimeout);
  EXPECT_EQ(arm.node_status(1).sdo_timeouts, config.sdo_retries + 1u);
}

TEST_F(ArmTest, SdoAbortOfARequiredObjectFailsTheDrive) {
  drives[4]->abort_index = ds::object::kModesOfOperation;
  boot_all();
  fx.run(ms(200), stepper());
  EXPECT_EQ(arm.node_status(4).phase, ArmNodePhase::kFailed);
  EXPECT_EQ(arm.fault(), ArmFault::kSdoAbort);
  EXPECT_EQ(arm.node_status(4).last_sdo_abort, co::sdo_abort::kNoObject);
  EXPECT_EQ(arm.health().error_code, ds::object::kModesOfOperation);
  EXPECT_EQ(drives[4]->nmt_starts, 0);
}

TEST_F(ArmTest, MissingHeartbeatsAndPdosMakeTheArmStale) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  drives[5]->send_heartbeat = false;
  drives[5]->send_tpdo = false;
  fx.run(ms(30), stepper());
  EXPECT_TRUE(arm.feedback().stale);  // TPDO timeout 20 ms
  EXPECT_FALSE(arm.feedback().operational);
  EXPECT_EQ(arm.health().state, DeviceState::kStale);
  EXPECT_GE(arm.health().stale_events, 1u);
  fx.run(ms(400), stepper());
  EXPECT_GT(arm.health().rx_age_ns, ms(350));  // heartbeat age of the worst drive
  drives[5]->send_heartbeat = true;
  drives[5]->send_tpdo = true;
  fx.run(ms(120), stepper());
  EXPECT_FALSE(arm.feedback().stale);
  EXPECT_EQ(arm.health().state, DeviceState::kOperational);
}

TEST_F(ArmTest, EmcyLatchesAFaultThatOnlyFaultResetClears) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  drives[3]->inject_fault(co::emcy_code::kContinuousOverCurrent);
  fx.run(ms(20), stepper());
  EXPECT_EQ(arm.fault(), ArmFault::kEmcy);
  EXPECT_EQ(arm.health().state, DeviceState::kFault);
  EXPECT_EQ(arm.health().error_code, co::emcy_code::kContinuousOverCurrent);
  EXPECT_EQ(arm.health().error_source, 3);
  EXPECT_EQ(arm.feedback().emcy_code[3], co::emcy_code::kContinuousOverCurrent);
  EXPECT_EQ(arm.feedback().drive_state[3], DriveState::kFault);
  EXPECT_TRUE(arm.feedback().fault);
  EXPECT_FALSE(arm.feedback().operational);
  EXPECT_EQ(arm.enable(), Status::kFault);

  ASSERT_EQ(arm.fault_reset(), Status::kOk);
  fx.run(ms(40), stepper());
  EXPECT_EQ(drives[3]->state(), ds::State::kReadyToSwitchOn);  // reset edge, then disabled (0x06)
  const auto& cws = drives[3]->controlwords;
  // ... 0x00, 0x80 (a rising edge of bit 7), ..., 0x06 (disabled after the reset)
  const auto reset = std::find(cws.begin(), cws.end(), 0x80);
  ASSERT_NE(reset, cws.end());
  ASSERT_NE(reset, cws.begin());
  EXPECT_EQ(*(reset - 1), 0x00);
  EXPECT_EQ(cws.back(), 0x06);
  EXPECT_EQ(arm.fault(), ArmFault::kNone);
  EXPECT_EQ(arm.health().state, DeviceState::kOperational);
  ASSERT_TRUE(enable());
}

TEST_F(ArmTest, QuickStopAndDisable) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  ASSERT_EQ(arm.quick_stop(), Status::kOk);
  fx.run(ms(12), stepper());
  for (const auto& d : drives) EXPECT_EQ(d->state(), ds::State::kQuickStopActive);
  EXPECT_FALSE(arm.feedback().operational);
  ASSERT_EQ(arm.disable(), Status::kOk);
  fx.run(ms(12), stepper());
  // Quick stop active -> 0x06 is not a transition out of it in CiA 402; our fake drive stays, a real
  // one too. enable() leaves it through 0x00 (disable voltage).
  ASSERT_TRUE(enable());
  ASSERT_EQ(arm.disable(), Status::kOk);
  fx.run(ms(12), stepper());
  for (const auto& d : drives) EXPECT_EQ(d->state(), ds::State::kReadyToSwitchOn);
}

TEST_F(ArmTest, DriveRebootLatchesAndIsReconfigured) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  drives[0]->boot(fx.now());  // power glitch: the drive boots again
  fx.run(ms(8), stepper());
  EXPECT_EQ(arm.fault(), ArmFault::kNodeReset);
  EXPECT_EQ(arm.enable(), Status::kFault);
  fx.run(ms(100), stepper());
  EXPECT_EQ(drives[0]->nmt_starts, 2);  // reconfigured and started again
  EXPECT_EQ(arm.node_status(0).phase, ArmNodePhase::kRunning);
  ASSERT_EQ(arm.fault_reset(), Status::kOk);
  ASSERT_TRUE(enable());
}

// The enable request stays from before the reboot; the latch alone must keep the rebooted drive
// de-energised (never beyond Shutdown) until fault_reset(), while the drives still enabled keep holding.
TEST_F(ArmTest, RebootedDriveIsNotEnergisedAgainBeforeTheFaultReset) {
  ASSERT_TRUE(bring_up());
  ASSERT_TRUE(enable());
  drives[2]->boot(fx.now());
  bool energised = false;
  fx.run_until(ms(400), stepper(), [&] {
    const std::uint16_t cw = arm.node_status(2).controlword;
    energised = energised || (arm.node_status(2).phase == ArmNodePhase::kRunning &&
                              (cw == ds::cw::kCmdSwitchOn || cw == ds::cw::kCmdEnableOperation));
    return false;
  });
  EXPECT_EQ(arm.node_status(2).phase, ArmNodePhase::kRunning);
  EXPECT_FALSE(energised);
  EXPECT_EQ(drives[2]->state(), ds::State::kReadyToSwitchOn);
  EXPECT_EQ(drives[0]->state(), ds::State::kOperationEnabled);  // the others hold
  EXPECT_FALSE(arm.feedback().operational);
  ASSERT_EQ(arm.fault_reset(), Status::kOk);
  ASSERT_TRUE(enable());
  for (const auto& d : drives) EXPECT_EQ(d->state(), ds::State::kOperationEnabled);
}

TEST_F(ArmTest, MasterHeartbeatIsProducedAndConfiguredInTheDrives) {
  Cia402ArmConfig c = config;
  c.master_heartbeat_ms = 50;
  ASSERT_EQ(arm.configure(c, fx.fw_bus()), Status::kOk);
  ASSERT_TRUE(bring_up());
  fx.run(ms(200), stepper());
  EXPECT_EQ(drives[0]->od(co::object::kConsumerHeartbeatTime, 1), co::consumer_heartbeat_entry(127, 150));
  int master_heartbeats = 0;
  for (const auto& s : fx.sent_by_firmware()) {
    if (s.frame.id == 0x77F && s.frame.len == 1 && s.frame.data[0] == 0x05) ++master_heartbeats;
  }
  EXPECT_GE(master_heartbeats, 4);  // every 50 ms
}

TEST_F(ArmTest, RejectsBadConfig) {
  Cia402ArmConfig c;
  c.first_node = 123;  // 123..128: beyond 127
  EXPECT_EQ(arm.configure(c, fx.fw_bus()), Status::kInvalid);
  c = Cia402ArmConfig{};
  c.joint_min_rad[0] = 4.0;
  EXPECT_EQ(arm.configure(c, fx.fw_bus()), Status::kInvalid);
}

}  // namespace
}  // namespace gk::hal
