// Lockstep HIL: devices that reboot (a drive, all six drives, the gripper, the F/T sensor, the hand) and the
// loss of the controller on the arm bus. A rebooted device must come back de-energised and unreferenced, stay
// so while the fault is latched, and be brought back (re-enabled, re-referenced) only after the host's reset.
// With the controller gone from the arm bus, the drives' heartbeat consumer stops them by themselves. Every
// run is 10,000+ ticks with the allocation guard armed in every firmware tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>

#include "hal/protocol/cia402.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

namespace cw = proto::cia402::cw;
using proto::cia402::State;

constexpr double kLiftFaultS = 5.9;  // pick-box with the cell config: the box is in the jaws and rising

bool has_fault(const sim::HilResult& r, fw::FaultCode code, hal::DeviceId device) {
  return std::any_of(r.faults.begin(), r.faults.end(), [&](const sim::HilFault& f) {
    return (f.code >> 8) == static_cast<std::uint16_t>(code) && f.device == device;
  });
}

bool energising(std::uint16_t controlword) {
  return controlword == cw::kCmdSwitchOn || controlword == cw::kCmdEnableOperation;
}

struct RebootCase {
  const char* name;
  const char* fault;             // gripkit run fault spec
  std::array<bool, 6> rebooted;  // joints whose drive it power-cycles
};

void PrintTo(const RebootCase& c, std::ostream* os) {
  *os << c.name;
}

class HilDriveReboot : public ::testing::TestWithParam<RebootCase> {};

// The drives reboot during the lift. Until the host resets: a fault report, no controlword beyond Shutdown
// to a rebooted drive, none of them Operation Enabled, the arm braked and the box still in the jaws. After
// the reset every drive is enabled again and the supervisor is normal.
TEST_P(HilDriveReboot, RebootedDrivesStayDisabledUntilTheReset) {
  const RebootCase c = GetParam();
  constexpr double kResetS = 8.0;
  const std::string fault = std::string(c.fault) + "@" + std::to_string(kLiftFaultS);
  Rig rig("pick-box", {fault.c_str()}, 10.5);
  const double z0 = rig.object_z("box");
  bool reset_sent = false;
  int energised_before_reset = 0, enabled_before_reset = 0, cycles_running = 0;
  std::array<bool, 6> seen_reboot{};
  double z_min_before_reset = 1e9;
  rig.run_until([&] {
    if (rig.t() > kLiftFaultS + 0.001 && !reset_sent) {
      for (std::size_t j = 0; j < 6; ++j) {
        if (!c.rebooted[j]) continue;
        if (rig.sim().drives()[j]->state() == State::kOperationEnabled) ++enabled_before_reset;
        const hal::ArmNodeStatus& ns = rig.fw().arm_driver().node_status(j);
        // From the firmware's view: once it saw the boot-up (the node left kRunning to be reconfigured).
        seen_reboot[j] = seen_reboot[j] || ns.phase != hal::ArmNodePhase::kRunning;
        if (!seen_reboot[j] || ns.phase != hal::ArmNodePhase::kRunning) continue;
        ++cycles_running;
        if (energising(ns.controlword)) ++energised_before_reset;
      }
      z_min_before_reset = std::min(z_min_before_reset, rig.object_z("box"));
    }
    if (!reset_sent && rig.t() >= kResetS) {
      rig.session->host().send(hal::ResetCommand{31});
      reset_sent = true;
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf("%s: outcome %s (%s), %zu fault(s), box %.4f m up before the reset\n", c.name,
              sim::outcome_name(r).c_str(), r.reason_name.c_str(), r.faults.size(), z_min_before_reset - z0);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault) << r.reason_name;
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kExternal, hal::DeviceId::kArm)) << "the reboot is reported";
  EXPECT_EQ(energised_before_reset, 0)
      << "Switch On / Enable Operation sent to a rebooted drive before the reset";
  EXPECT_GT(cycles_running, 1000) << "the rebooted drives were reconfigured and exchanged PDOs again";
  EXPECT_EQ(enabled_before_reset, 0) << "a rebooted drive was Operation Enabled before the reset";
  EXPECT_GT(z_min_before_reset - z0, 0.01) << "the box stays in the jaws, lifted";
  // Reset: every drive enabled again, the supervisor normal.
  for (const auto& d : rig.sim().drives()) EXPECT_EQ(d->state(), State::kOperationEnabled) << int(d->node());
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
  EXPECT_EQ(rig.fw().arm_driver().fault(), hal::ArmFault::kNone);
}

INSTANTIATE_TEST_SUITE_P(
    Drives, HilDriveReboot,
    ::testing::Values(RebootCase{"node5", "reboot:arm.5", {false, false, true, false, false, false}},
                      RebootCase{"all", "reboot:arm", {true, true, true, true, true, true}}),
    [](const auto& p) { return std::string(p.param.name); });

// The controller vanishes from the arm bus (every frame it sends is lost: no SYNC, no RPDO, no master
// heartbeat). The drives' heartbeat consumer (3 x arm.master_heartbeat_ms) gives EMCY 0x8130 and the
// abort-connection reaction: every drive leaves Operation Enabled and brakes, the arm holds.
TEST(HilControllerLoss, DrivesStopByThemselvesWhenTheMasterHeartbeatStops) {
  Rig rig("pick-box", {"silent:arm.firmware@5.9"}, 10.0);
  const fw::Params& p = rig.fw().params();
  ASSERT_GT(p.arm.master_heartbeat_ms, 0) << "the master heartbeat is on by default";
  const double consumer_s = 3.0 * p.arm.master_heartbeat_ms * 1e-3;
  double t_all_stopped = -1.0;
  std::array<double, 6> q_at_stop{};
  double max_drift = 0.0;
  rig.run_until([&] {
    if (rig.t() < kLiftFaultS) return false;
    bool all_stopped = true;
    for (const auto& d : rig.sim().drives())
      all_stopped = all_stopped && d->state() != State::kOperationEnabled;
    if (all_stopped && t_all_stopped < 0) {
      t_all_stopped = rig.t();
      for (int j = 0; j < 6; ++j)
        q_at_stop[static_cast<std::size_t>(j)] = rig.sim().plant().joint_position(j);
    }
    if (t_all_stopped > 0 && rig.t() > t_all_stopped + 0.5) {
      for (int j = 0; j < 6; ++j)
        max_drift = std::max(max_drift, std::fabs(rig.sim().plant().joint_position(j) -
                                                  q_at_stop[static_cast<std::size_t>(j)]));
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf(
      "controller loss: every drive stopped %.3f s after the controller fell silent (consumer time %.3f s), "
      "drift %.2e rad\n",
      t_all_stopped - kLiftFaultS, consumer_s, max_drift);
  ASSERT_GT(t_all_stopped, 0.0) << "the drives kept Operation Enabled without a master";
  EXPECT_LT(t_all_stopped - kLiftFaultS, consumer_s + 0.1);
  for (const auto& d : rig.sim().drives()) EXPECT_NE(d->state(), State::kOperationEnabled) << int(d->node());
  EXPECT_LT(max_drift, 5e-3) << "braked and held";
}

// The gripper module reboots while it holds the box: it comes back unreferenced. The firmware latches
// and reports the reboot, does not reference the module while the fault is latched, and references it
// again after the host's reset (the cell can grasp again).
TEST(HilGripperReboot, RebootedGripperIsReferencedAgainOnlyAfterTheReset) {
  constexpr double kResetS = 7.5;
  const std::string fault = "reboot:tool.gripper@" + std::to_string(kLiftFaultS);
  Rig rig("pick-box", {fault.c_str()}, 10.5);
  bool rebooted = false, reset_sent = false;
  std::uint32_t references_at_reboot = 0, references_before_reset = 0;
  rig.run_until([&] {
    if (!rebooted && rig.t() >= kLiftFaultS) {
      references_at_reboot = rig.fw().gripper_module().references_sent();
      rebooted = true;
    }
    if (rebooted && !reset_sent) references_before_reset = rig.fw().gripper_module().references_sent();
    if (!reset_sent && rig.t() >= kResetS) {
      rig.session->host().send(hal::ResetCommand{41});
      reset_sent = true;
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf("gripper reboot: outcome %s (%s), %zu fault(s), references %u -> %u -> %u\n",
              sim::outcome_name(r).c_str(), r.reason_name.c_str(), r.faults.size(), references_at_reboot,
              references_before_reset, rig.fw().gripper_module().references_sent());
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault) << r.reason_name;
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kExternal, hal::DeviceId::kGripper)) << "the reboot is reported";
  EXPECT_EQ(references_at_reboot, 1u);
  EXPECT_EQ(references_before_reset, references_at_reboot) << "referenced again before the reset";
  EXPECT_EQ(rig.fw().gripper_module().references_sent(), references_at_reboot + 1);
  EXPECT_TRUE(rig.fw().gripper_driver().feedback().referenced);
  EXPECT_EQ(rig.fw().gripper_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
}

// The F/T sensor drops off the tool bus for 0.3 s mid-lift (a sensor restart: it keeps no state the driver
// needs, its calibration is read at bring-up and the bias is the firmware's). The staleness is latched; the
// sensor streams again at once, but the cell waits in its safe state for the host's reset, then runs.
TEST(HilFtRestart, FtSensorBackOnTheBusWaitsForTheReset) {
  constexpr double kResetS = 7.5;
  Rig rig("pick-box", {"silent:tool.ft@5.9-6.2"}, 10.0);
  bool reset_sent = false;
  fw::SafetyState before_reset = fw::SafetyState::kNormal;
  hal::DeviceState ft_before_reset = hal::DeviceState::kStarting;
  rig.run_until([&] {
    if (!reset_sent && rig.t() >= kResetS) {
      before_reset = rig.safety();
      ft_before_reset = rig.fw().ft_driver().health().state;
      rig.session->host().send(hal::ResetCommand{51});
      reset_sent = true;
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault) << r.reason_name;
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kDeviceStale, hal::DeviceId::kFtSensor));
  EXPECT_EQ(ft_before_reset, hal::DeviceState::kOperational) << "streaming again before the reset";
  EXPECT_EQ(before_reset, fw::SafetyState::kHolding) << "but the cell waited for the reset";
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
}

// The hand reboots during exploration: it answers INFO requests but has forgotten its period and servo
// state. The driver latches the reboot (reported), sends nothing to bring it back before the host's
// reset, and brings it up again on the reset; the supervisor then returns to normal.
TEST(HilHandReboot, RebootedHandIsBroughtUpAgainOnlyOnTheReset) {
  constexpr double kRebootS = 2.0, kResetS = 3.5;
  Rig rig("explore-sphere", {"reboot:hand@2.0"}, 10.0, false);
  ASSERT_TRUE(rig.run_until([&] { return rig.fw().topics().safety.latest().allow_motion && rig.t() > 1.0; }));
  ASSERT_EQ(rig.fw().hand_driver().health().state, hal::DeviceState::kOperational);
  bool rebooted = false, reset_sent = false;
  std::uint32_t cycles_at_check = 0, cycles_before_reset = 0;
  hal::HandFault fault_before_reset = hal::HandFault::kNone;
  rig.run_until([&] {
    if (!rebooted && rig.t() >= kRebootS) rebooted = true;
    if (rebooted && cycles_at_check == 0 && rig.t() >= kRebootS + 0.2)
      cycles_at_check = rig.fw().hand_driver().cycles();
    if (!reset_sent && rig.t() >= kResetS) {
      cycles_before_reset = rig.fw().hand_driver().cycles();
      fault_before_reset = rig.fw().hand_driver().fault();
      rig.session->host().send(hal::ResetCommand{61});
      reset_sent = true;
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf("hand reboot: %zu fault(s), position sets %u -> %u before the reset, %u at the end\n",
              r.faults.size(), cycles_at_check, cycles_before_reset, rig.fw().hand_driver().cycles());
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kExternal, hal::DeviceId::kHand)) << "the reboot is reported";
  EXPECT_EQ(fault_before_reset, hal::HandFault::kRebooted);
  EXPECT_EQ(cycles_before_reset, cycles_at_check) << "the hand was brought back before the reset";
  EXPECT_GT(rig.fw().hand_driver().cycles(), cycles_before_reset + 100);
  EXPECT_EQ(rig.fw().hand_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
}

}  // namespace
}  // namespace gk::hiltest
