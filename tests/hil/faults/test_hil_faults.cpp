// Lockstep HIL faults: a device falls silent mid-lift (each arm drive, the gripper, the F/T sensor), the tool
// bus goes bus-off, the emergency stop is pressed. The firmware must report the fault on the host link, go
// to its safe state (controlled stop, then hold: no new motion; the gripper keeps its grip, the object
// stays in the jaws) and recover only through a host reset. Every run is 10,000+ ticks with the
// allocation guard armed in every firmware tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>

#include "host/link/vocabulary.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

constexpr double kLiftFaultS = 5.9;  // pick-box with the cell config: lift runs from ~5.68 s to ~6.2 s

bool has_fault(const sim::HilResult& r, fw::FaultCode code, hal::DeviceId device) {
  return std::any_of(r.faults.begin(), r.faults.end(), [&](const sim::HilFault& f) {
    return (f.code >> 8) == static_cast<std::uint16_t>(code) && f.device == device;
  });
}

// What the safe state looks like from the plant, from `t_check` on.
struct SafeStateProbe {
  double q_ref[6] = {};
  double max_joint_drift = 0.0;  // rad, after t_check
  double z_ref = 0.0, max_object_drop = 0.0;
  double max_opening = 0.0, min_opening = 1.0;
  bool armed = false;
  void sample(Rig& rig, const char* object) {
    auto& plant = rig.sim().plant();
    if (!armed) {
      armed = true;
      for (int j = 0; j < 6; ++j) q_ref[j] = plant.joint_position(j);
      z_ref = rig.object_z(object);
    }
    for (int j = 0; j < 6; ++j)
      max_joint_drift = std::max(max_joint_drift, std::fabs(plant.joint_position(j) - q_ref[j]));
    max_object_drop = std::max(max_object_drop, z_ref - rig.object_z(object));
    max_opening = std::max(max_opening, plant.gripper_opening_m());
    min_opening = std::min(min_opening, plant.gripper_opening_m());
  }
};

struct SilentCase {
  const char* name;
  const char* fault;
  hal::DeviceId device;
  std::uint8_t slot;  // supervisor watch slot (FaultReport::detail)
  int node = 0;       // arm: the silent CANopen node
};

void PrintTo(const SilentCase& c, std::ostream* os) {
  *os << c.fault;
}

class HilSilentDevice : public ::testing::TestWithParam<SilentCase> {};

TEST_P(HilSilentDevice, HeartbeatLossMidLiftGivesTheSafeState) {
  const SilentCase c = GetParam();
  const std::string fault = std::string(c.fault) + "@" + std::to_string(kLiftFaultS);
  Rig rig("pick-box", {fault.c_str()});
  const double z0 = rig.object_z("box");
  SafeStateProbe probe;
  fw::JointVec q_target_ref = fw::JointVec::Zero();
  double max_target_change = 0.0, t_report = -1.0;
  std::array<std::uint32_t, 6> tpdos_ref{};
  rig.run_until([&] {
    if (tpdos_ref[0] == 0 && rig.t() >= kLiftFaultS + 0.5) {
      for (std::size_t j = 0; j < 6; ++j) tpdos_ref[j] = rig.fw().arm_driver().node_status(j).tpdo_count;
    }
    if (t_report < 0 && !rig.session->host().faults().empty()) t_report = rig.t();
    // From 0.5 s after the fault (the controlled stop is over) to the end nothing may move.
    if (rig.t() >= kLiftFaultS + 0.5) {
      probe.sample(rig, "box");
      const auto& q = rig.fw().topics().trajectory.latest().q_target;
      if (q_target_ref.isZero()) q_target_ref = q;
      max_target_change = std::max(max_target_change, (q - q_target_ref).cwiseAbs().maxCoeff());
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf(
      "%s: outcome %s (%s), first report %.3f s after the fault, %zu fault(s), object %.4f m up, joint drift "
      "%.2e rad, opening %.4f..%.4f m\n",
      c.name, sim::outcome_name(r).c_str(), r.reason_name.c_str(), t_report - kLiftFaultS, r.faults.size(),
      rig.object_z("box") - z0, probe.max_joint_drift, probe.min_opening, probe.max_opening);
  // The fault, on the host link, naming the device.
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kDeviceStale, c.device)) << c.name;
  ASSERT_FALSE(r.faults.empty());
  EXPECT_EQ(r.faults.front().detail, c.slot);
  EXPECT_GT(t_report, kLiftFaultS);
  EXPECT_LT(t_report - kLiftFaultS,
            0.35);  // within the staleness timeouts (arm 250 ms, gripper 100 ms, F/T 20 ms)
  // Only the silent node went quiet: the firmware still hears every other drive.
  for (std::size_t j = 0; j < 6; ++j) {
    const auto& ns = rig.fw().arm_driver().node_status(j);
    if (ns.node == c.node) {
      EXPECT_EQ(ns.tpdo_count, tpdos_ref[j]) << "node " << int(ns.node);
    } else {
      EXPECT_GT(ns.tpdo_count, tpdos_ref[j] + 500) << "node " << int(ns.node);
    }
  }
  // The grasp ended with a fault; the supervisor holds and stays latched (no reset was sent).
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault) << r.reason_name;
  EXPECT_EQ(rig.safety(), fw::SafetyState::kHolding);
  EXPECT_FALSE(rig.fw().topics().safety.latest().allow_motion);
  // No new motion: targets held, joints still.
  EXPECT_LT(max_target_change, 1e-9);
  EXPECT_LT(probe.max_joint_drift, 2e-3);
  // The gripper kept its grip: jaws on the 55 mm box, the object still up in the air.
  EXPECT_GT(probe.min_opening, 0.050);
  EXPECT_LT(probe.max_opening, 0.058);
  EXPECT_LT(probe.max_object_drop, 0.003);
  EXPECT_GT(rig.object_z("box") - z0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Devices, HilSilentDevice,
                         ::testing::Values(SilentCase{"node3", "silent:arm.3", hal::DeviceId::kArm, 0, 3},
                                           SilentCase{"node4", "silent:arm.4", hal::DeviceId::kArm, 0, 4},
                                           SilentCase{"node5", "silent:arm.5", hal::DeviceId::kArm, 0, 5},
                                           SilentCase{"node6", "silent:arm.6", hal::DeviceId::kArm, 0, 6},
                                           SilentCase{"node7", "silent:arm.7", hal::DeviceId::kArm, 0, 7},
                                           SilentCase{"node8", "silent:arm.8", hal::DeviceId::kArm, 0, 8},
                                           SilentCase{"gripper", "silent:tool.gripper",
                                                      hal::DeviceId::kGripper, 1},
                                           SilentCase{"ft", "silent:tool.ft", hal::DeviceId::kFtSensor, 2}),
                         [](const auto& p) { return std::string(p.param.name); });

// Bus-off of every node on the tool bus during the approach: latched bus-off fault, stop and hold; the bus
// recovers by itself (128 x 11 recessive bits), the host resets, and the same grasp then succeeds.
TEST(HilBusOff, ToolBusOffIsReportedAndRecoveredByAReset) {
  Rig rig("pick-box", {"busoff:tool@2.0"}, 14.0);
  ASSERT_TRUE(rig.run_until([&] { return rig.session->result().finished; }));
  sim::HilResult first = rig.session->result();
  EXPECT_EQ(first.outcome, hal::GraspOutcome::kFault) << first.reason_name;
  EXPECT_TRUE(has_fault(first, fw::FaultCode::kBusOff, hal::DeviceId::kGripper));
  EXPECT_LT(first.faults.front().time_s - 2.0, 0.005);
  // Recovered on the wire already: the firmware's tool port is error-active again, the devices talk.
  rig.run_until([&] { return rig.t() >= 2.5; });
  EXPECT_EQ(rig.safety(), fw::SafetyState::kHolding);
  EXPECT_NE(rig.fw().topics().safety.latest().latched.size(), 0u);
  EXPECT_EQ(rig.fw().gripper_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_EQ(rig.fw().ft_driver().health().state, hal::DeviceState::kOperational);
  // Host: reset, then the grasp again (new id).
  auto& host = rig.session->host();
  host.send(hal::ResetCommand{77});
  rig.run_until([&] { return rig.t() >= 3.2; });
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
  hal::GraspCommand again = rig.session->grasp_command();
  again.id = 500;
  ASSERT_TRUE(host.send(again));
  const std::int64_t sent_status_ns = host.last_status() ? host.last_status()->time_ns : 0;
  bool stable = false;
  rig.run_until([&] {
    const auto& st = host.last_status();
    stable = st && st->command_id == 500 && st->time_ns > sent_status_ns + ms(40) &&
             st->outcome == hal::GraspOutcome::kStable;
    return stable;
  });
  EXPECT_TRUE(stable) << "the grasp after the reset: "
                      << (host.last_status() ? host::link::to_string(host.last_status()->outcome)
                                             : "no status");
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  EXPECT_EQ(r.faults.size(), first.faults.size());  // nothing new latched after the reset
}

// Emergency stop during the lift (released after 1 s): every drive faults (EMCY 0x9000) and brakes, the
// gripper latches its e-stop error but keeps holding; after the release a host reset re-enables everything.
TEST(HilEStop, EStopMidLiftHoldsAndRecoversAfterReleaseAndReset) {
  Rig rig("pick-box", {"estop@5.9:1.0"}, 10.0);
  const double z0 = rig.object_z("box");
  SafeStateProbe probe;
  bool reset_sent = false;
  bool all_faulted = false;
  rig.run_until([&] {
    if (rig.t() >= 6.2 && rig.t() < 6.9) {
      probe.sample(rig, "box");
      bool faulted = true;
      for (const auto& d : rig.sim().drives())
        faulted = faulted && d->state() == proto::cia402::State::kFault;
      all_faulted = all_faulted || faulted;
    }
    if (!reset_sent && rig.t() >= 7.5) {
      rig.session->host().send(hal::ResetCommand{9});
      reset_sent = true;
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf("estop: outcome %s, %zu fault(s), drift %.2e rad, drop %.4f m\n", sim::outcome_name(r).c_str(),
              r.faults.size(), probe.max_joint_drift, probe.max_object_drop);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault);
  EXPECT_TRUE(has_fault(r, fw::FaultCode::kExternal, hal::DeviceId::kArm));
  bool emcy = false;
  for (const auto& f : r.faults) emcy = emcy || (f.device == hal::DeviceId::kArm && f.device_error == 0x9000);
  EXPECT_TRUE(emcy) << "the drives' EMCY 0x9000 (external emergency stop) is carried in the report";
  EXPECT_TRUE(all_faulted);
  EXPECT_LT(probe.max_joint_drift, 5e-3);   // braked and held
  EXPECT_LT(probe.max_object_drop, 0.003);  // the gripper held on
  EXPECT_GT(probe.min_opening, 0.050);
  // Released and reset: drives enabled again, the supervisor normal, the object still in the jaws.
  for (const auto& d : rig.sim().drives())
    EXPECT_EQ(d->state(), proto::cia402::State::kOperationEnabled) << int(d->node());
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
  EXPECT_EQ(rig.sim().gripper()->error(), 0);
  EXPECT_GT(rig.object_z("box") - z0, 0.01);
}

}  // namespace
}  // namespace gk::hiltest
