// Lockstep HIL bring-up: power-on to a ready cell with the real firmware on the emulated devices. The host
// only resets (no grasp). Checked on both sides of every protocol: the emulated drives are in
// OperationEnabled and the firmware's arm driver says operational; the emulated gripper is referenced and
// the driver sees it; the F/T sensor streams at 1 kHz; the safety supervisor is normal with nothing latched;
// the host receives Status at 30 Hz; 10,000 firmware ticks allocate nothing.
#include <gtest/gtest.h>

#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

TEST(HilBringUp, PowerOnToReadyCell) {
  Rig rig("pick-box", {}, 10.0, /*grasp=*/false);
  double ready_at = -1.0;
  rig.run_until([&] {
    const bool arm = rig.fw().arm_driver().feedback().operational;
    const bool grip = rig.fw().gripper_driver().feedback().referenced;
    const bool ft = rig.fw().ft_driver().health().state == hal::DeviceState::kOperational;
    if (ready_at < 0 && arm && grip && ft && rig.safety() == fw::SafetyState::kNormal) ready_at = rig.t();
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  ASSERT_GT(ready_at, 0.0) << "the cell never became ready";
  EXPECT_LT(ready_at, 2.0);
  std::printf("cell ready at t = %.3f s (reset sent by the host after arm telemetry)\n", ready_at);

  // Device side (the emulated nodes' own state machines).
  for (const auto& d : rig.sim().drives()) {
    EXPECT_EQ(d->state(), proto::cia402::State::kOperationEnabled) << "node " << int(d->node());
    EXPECT_EQ(d->nmt_state(), proto::canopen::NmtState::kOperational) << "node " << int(d->node());
    EXPECT_EQ(d->mode_display(), 8) << "node " << int(d->node());  // cyclic synchronous position
    EXPECT_GT(d->sync_count(), 2000u);
    EXPECT_EQ(d->emcy_count(), 0u);
  }
  ASSERT_NE(rig.sim().gripper(), nullptr);
  EXPECT_TRUE(rig.sim().gripper()->referenced());
  EXPECT_EQ(rig.sim().gripper()->error(), 0);
  EXPECT_GT(rig.sim().ft()->samples(), 9'000u);  // 1 kHz for ~10 s

  // Firmware side.
  const auto& arm = rig.fw().arm_driver();
  EXPECT_TRUE(arm.feedback().operational);
  for (auto s : arm.feedback().drive_state) EXPECT_EQ(s, hal::DriveState::kOperationEnabled);
  EXPECT_EQ(arm.health().state, hal::DeviceState::kOperational);
  EXPECT_EQ(rig.fw().gripper_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_TRUE(rig.fw().gripper_driver().feedback().referenced);
  EXPECT_EQ(rig.fw().ft_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_TRUE(rig.fw().ft_driver().feedback().tared || rig.fw().ft_driver().health().rx_frames > 18'000u);
  EXPECT_GT(rig.fw().ft_driver().health().rx_frames, 18'000u);  // two frames per sample
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
  EXPECT_TRUE(rig.fw().topics().safety.latest().latched.empty());

  // Host side: status at 30 Hz, no fault reports; the arm did not move (nothing was commanded).
  EXPECT_NEAR(static_cast<double>(rig.session->host().counters().statuses), 300.0, 10.0);
  EXPECT_TRUE(r.faults.empty());
  EXPECT_EQ(r.resets, 1u);
  EXPECT_EQ(r.attempts, 0u);
  const auto& q0 = rig.scenario.plant.arm.initial_q;
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(rig.sim().plant().joint_position(j), q0[static_cast<std::size_t>(j)], 2e-3) << j;
}

}  // namespace
}  // namespace gk::hiltest
