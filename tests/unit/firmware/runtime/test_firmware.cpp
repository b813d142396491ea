// The whole Firmware against hand-written fake devices on three in-process buses (arm: six CiA 402
// drives; tool: SMP gripper + ATI F/T; host: ISO-TP host). Bring-up, the reset gate, a complete grasp
// sequence, a drive fault with its report and recovery, a stale device, and 10,000-tick runs of each
// scenario under the allocation guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/runtime/fault_codes.hpp"
#include "firmware/runtime/firmware.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/hal/devices/bus_fixture.hpp"
#include "tests/unit/hal/devices/fake_allegro_hand.hpp"
#include "tests/unit/hal/devices/fake_ati_ft.hpp"
#include "tests/unit/hal/devices/fake_cia402_drive.hpp"
#include "tests/unit/hal/devices/fake_host.hpp"
#include "tests/unit/hal/devices/fake_pg70.hpp"

namespace gk::fw {
namespace {

using test::BusFixture;

constexpr std::array<double, 6> kHome = {0.0, -1.2, 1.5, -1.9, -1.5708, 0.0};

struct Rig {
  Rig() {
    for (std::uint8_t j = 0; j < 6; ++j) {
      drives[j] = std::make_unique<test::FakeDrive>(arm_bus, static_cast<std::uint8_t>(3 + j), kHome[j]);
      drives[j]->controlwords.reserve(4096);
      drives[j]->sdo_writes.reserve(256);
      arm_bus.add_device(*drives[j]);
    }
    gripper.requests.reserve(1 << 16);
    gripper.object_width = 0.03;
    tool_bus.add_device(gripper);
    tool_bus.add_device(ft);
    host_bus.add_device(host);
    for (BusFixture* b : {&arm_bus, &tool_bus, &host_bus}) b->set_recording(false);
    host.keep = false;
    host.heartbeat_period = ms(100);  // feeds the host watchdog (host.watchdog_ms, 500 ms by default)
    fw = std::make_unique<Firmware>();
  }

  Status configure(const Params& p = Params{}) {
    ParamError err;
    const Status s =
        fw->configure(p, {&arm_bus.fw_bus(), nullptr, &tool_bus.fw_bus(), &host_bus.fw_bus()}, &err);
    if (s != Status::kOk) ADD_FAILURE() << err.field << ": " << err.reason;
    for (auto& d : drives) d->boot(now);
    return s;
  }
  void tick() {
    arm_bus.deliver(now);
    tool_bus.deliver(now);
    host_bus.deliver(now);
    fw->tick(now);
    now += ms(1);
  }
  void run(DurationNs d) {
    const TimeNs end = now + d;
    while (now < end) tick();
  }
  template <typename Pred>
  bool run_until(DurationNs limit, Pred pred) {
    const TimeNs end = now + limit;
    while (now < end) {
      tick();
      if (pred()) return true;
    }
    return false;
  }
  const SafetyOutput& safety() const { return fw->topics().safety.latest(); }
  const SequencerOutput& sequencer() const { return fw->topics().sequencer.latest(); }
  bool reset_and_enable() {
    host.send(hal::ResetCommand{1});
    return run_until(ms(1000), [this] {
      return safety().state == SafetyState::kNormal && fw->arm_driver().feedback().operational;
    });
  }
  // A reachable pinch grasp: the TCP pose at joints near home, approached along the tool axis.
  hal::GraspCommand grasp_command(std::uint32_t id) const {
    ArmKinematics k;
    JointVec q;
    q << 0.25, -1.0, 1.45, -2.02, -1.5708, 0.25;
    const Pose tcp = k.forward_pose(q);
    const Vec3 axis = tcp.orientation.toRotationMatrix().col(2);
    hal::GraspCommand g;
    g.id = id;
    auto put = [](const Pose& p, hal::Pose& out) {
      out.position_m = {p.position.x(), p.position.y(), p.position.z()};
      out.orientation_wxyz = {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()};
    };
    put(tcp, g.grasp);
    Pose pre = tcp;
    pre.position -= 0.08 * axis;
    put(pre, g.pre_grasp);
    g.approach = {axis.x(), axis.y(), axis.z()};
    g.opening_m = 0.06;
    g.force_limit_n = 40.0;
    g.type = hal::GraspType::kParallelJaw;
    return g;
  }

  BusFixture arm_bus{"arm"};
  BusFixture tool_bus{"tool"};
  BusFixture host_bus{"host"};
  std::array<std::unique_ptr<test::FakeDrive>, 6> drives;
  test::FakePg70 gripper{tool_bus, 12};
  test::FakeFt ft{tool_bus};
  test::FakeHost host{host_bus};
  std::unique_ptr<Firmware> fw;
  TimeNs now = 0;
};

TEST(Firmware, RefusesBadParametersAndMissingBuses) {
  Rig rig;
  Params p;
  p.arm.sync_rate_hz = 5000;
  ParamError err;
  BusFixture bus;
  EXPECT_EQ(rig.fw->configure(p, {&bus.fw_bus(), nullptr, &bus.fw_bus(), &bus.fw_bus()}, &err),
            Status::kInvalid);
  EXPECT_STREQ(err.field, "arm.sync_rate_hz");
  EXPECT_FALSE(rig.fw->configured());
  p = Params{};
  EXPECT_EQ(rig.fw->configure(p, {&bus.fw_bus(), nullptr, nullptr, &bus.fw_bus()}, &err), Status::kInvalid);
  EXPECT_STREQ(err.field, "gripper.enabled");
  EXPECT_STREQ(err.reason, "no tool bus given");
  p.hand.enabled = true;
  EXPECT_EQ(rig.fw->configure(p, {&bus.fw_bus(), nullptr, &bus.fw_bus(), &bus.fw_bus()}, &err),
            Status::kInvalid);
  EXPECT_STREQ(err.field, "hand.enabled");
}

TEST(Firmware, ScheduleFollowsTheRateGroups) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1000));
  const Executive& ex = rig.fw->executive();
  EXPECT_EQ(ex.ticks(), 1000u);
  bool saw_arm = false, saw_status = false, saw_gripper = false, saw_safety = false;
  for (std::size_t i = 0; i < ex.module_count(); ++i) {
    const auto& e = ex.entry(i);
    const std::string name = e.module->name();
    if (name == "arm-driver") {
      saw_arm = true;
      EXPECT_EQ(e.runs, 250u);
    }
    if (name == "status") {
      saw_status = true;
      EXPECT_EQ(e.runs, 31u);  // divider 33
    }
    if (name == "gripper-driver") {
      saw_gripper = true;
      EXPECT_EQ(e.runs, 100u);
    }
    if (name == "safety") {
      saw_safety = true;
      EXPECT_EQ(e.runs, 1000u);
    }
  }
  EXPECT_TRUE(saw_arm && saw_status && saw_gripper && saw_safety);
}

TEST(Firmware, BringsUpEveryDeviceAndWaitsForAReset) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  EXPECT_EQ(rig.fw->arm_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_EQ(rig.fw->ft_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_EQ(rig.fw->gripper_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_TRUE(rig.fw->gripper_driver().feedback().referenced);  // auto-reference
  EXPECT_EQ(rig.safety().state, SafetyState::kNotReady);
  EXPECT_FALSE(rig.fw->arm_driver().feedback().operational);  // not enabled before the reset
  for (auto& d : rig.drives) EXPECT_NE(d->state(), test::ds::State::kOperationEnabled);
  EXPECT_NEAR(static_cast<double>(rig.host.statuses), 45.0, 2.0);  // 30 Hz for 1.5 s
  EXPECT_NEAR(static_cast<double>(rig.host.telemetry), 45.0, 2.0);
  EXPECT_EQ(rig.host.last_status.phase, hal::SequencerPhase::kIdle);
  EXPECT_EQ(rig.host.last_status.active_faults, 0);  // everything came up within its staleness timeout
}

TEST(Firmware, ResetEnablesTheArmWithoutMovingIt) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  ASSERT_TRUE(rig.reset_and_enable());
  rig.run(ms(200));
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(rig.drives[j]->state(), test::ds::State::kOperationEnabled);
    EXPECT_NEAR(rig.drives[j]->position(), kHome[j], 1e-4);
  }
  EXPECT_EQ(rig.host.last_status.active_faults, 0);
  EXPECT_EQ(rig.fw->topics().trajectory.latest().phase, TrajectoryPhase::kHolding);
}

TEST(Firmware, CompleteGraspSequenceEndToEnd) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  ASSERT_TRUE(rig.reset_and_enable());
  rig.host.send(rig.grasp_command(42));
  bool closed = false;
  double max_q0 = 0.0;
  const bool done = rig.run_until(seconds(40), [&] {
    max_q0 = std::max(max_q0, rig.drives[0]->position());
    closed = closed || rig.sequencer().phase == SequencerPhase::kLift;
    return rig.sequencer().phase == SequencerPhase::kDone;
  });
  ASSERT_TRUE(done) << to_string(rig.sequencer().phase) << " " << to_string(rig.sequencer().outcome) << " "
                    << static_cast<int>(rig.sequencer().reason);
  EXPECT_TRUE(closed);
  std::printf("grasp done at t = %.3f s, gripper %.4f m, requests %zu\n", to_seconds(rig.now),
              rig.gripper.position, rig.gripper.requests.size());
  int grips = 0;
  for (const auto& r : rig.gripper.requests) grips += r.command == test::smp::cmd::kMoveGrip;
  EXPECT_EQ(grips, 1);
  EXPECT_GT(rig.now, seconds(4));   // pre-grasp, approach, close, lift, verify, home take real motion time
  EXPECT_NEAR(max_q0, 0.25, 0.05);  // the base joint went to the grasp and came back
  EXPECT_EQ(rig.sequencer().outcome, GraspOutcome::kStable) << static_cast<int>(rig.sequencer().reason);
  EXPECT_NEAR(rig.gripper.position, 0.03, 1e-3);  // holding the object
  for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(rig.drives[j]->position(), kHome[j], 1e-3) << j;
  rig.run(ms(100));
  EXPECT_EQ(rig.host.last_status.command_id, 42u);
  EXPECT_EQ(rig.host.last_status.outcome, hal::GraspOutcome::kStable);
  EXPECT_EQ(rig.host.last_status.phase, hal::SequencerPhase::kDone);
}

TEST(Firmware, DriveFaultIsReportedStopsAndRecoversAfterReset) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  ASSERT_TRUE(rig.reset_and_enable());
  const std::uint32_t faults_before = rig.host.faults;
  rig.drives[2]->inject_fault(test::co::emcy_code::kContinuousOverCurrent);
  rig.run(ms(200));
  EXPECT_NE(rig.safety().state, SafetyState::kNormal);
  ASSERT_GT(rig.host.faults, faults_before);
  EXPECT_EQ(rig.host.last_fault.code,
            fault_code(FaultCode::kExternal, static_cast<std::uint8_t>(DeviceSlot::kArm)));
  EXPECT_EQ(rig.host.last_fault.device, hal::DeviceId::kArm);
  EXPECT_EQ(rig.host.last_fault.device_error, test::co::emcy_code::kContinuousOverCurrent);
  EXPECT_EQ(rig.host.last_status.phase, hal::SequencerPhase::kFault);
  // Reset: the drive gets its fault-reset edge, the supervisor its reset, the arm is enabled again.
  rig.host.send(hal::ResetCommand{2});
  ASSERT_TRUE(rig.run_until(ms(2000), [&] {
    return rig.safety().state == SafetyState::kNormal && rig.fw->arm_driver().feedback().operational;
  }));
  EXPECT_EQ(rig.drives[2]->state(), test::ds::State::kOperationEnabled);
}

TEST(Firmware, SilentGripperLatchesAStaleFault) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  ASSERT_TRUE(rig.reset_and_enable());
  rig.gripper.forget_subscription();
  rig.gripper.drop_requests = 1000;
  rig.run(ms(300));
  EXPECT_NE(rig.safety().state, SafetyState::kNormal);
  EXPECT_EQ(rig.host.last_fault.code,
            fault_code(FaultCode::kDeviceStale, static_cast<std::uint8_t>(DeviceSlot::kGripper)));
  EXPECT_EQ(rig.host.last_fault.device, hal::DeviceId::kGripper);
  // A reset is refused while the cause is present.
  rig.host.send(hal::ResetCommand{3});
  rig.run(ms(800));
  EXPECT_NE(rig.safety().state, SafetyState::kNormal);
}

// ---- allocation guard: 10,000 ticks of each scenario after configure ----

TEST(FirmwareAllocations, TheGuardSeesAnAllocation) {  // so that the zeros below mean something
  test::AllocGuard guard;
  auto* p = new int(3);
  const std::uint64_t n = guard.allocations();
  delete p;
  EXPECT_GE(n, 1u);
}

TEST(FirmwareAllocations, SteadyStateBringUpAndHold) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.host.send(hal::ResetCommand{1});                     // too early: refused (bring-up not done)
  rig.host.send(hal::ResetCommand{2}, false, seconds(3));  // queued now (allocates), sent at t = 3 s
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int i = 0; i < 10'000; ++i) rig.tick();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(rig.safety().state, SafetyState::kNormal);  // the reset went through inside the window
  EXPECT_GT(rig.host.statuses, 300u);
}

TEST(FirmwareAllocations, GraspSequence) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  ASSERT_TRUE(rig.reset_and_enable());
  rig.host.send(rig.grasp_command(7));
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int i = 0; i < 10'000; ++i) rig.tick();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_NE(rig.sequencer().phase, SequencerPhase::kIdle);  // the sequence ran inside the window
  EXPECT_EQ(rig.sequencer().command_id, 1u);
}

TEST(FirmwareAllocations, FaultAndReset) {
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(1500));
  ASSERT_TRUE(rig.reset_and_enable());
  rig.drives[4]->inject_fault(test::co::emcy_code::kFollowingError);
  rig.host.send(hal::ResetCommand{5});  // arrives at once, while the fault is fresh: refused or delayed
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int i = 0; i < 10'000; ++i) rig.tick();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(rig.host.faults, 0u);
}

// ---- the hand robot (config/firmware/hand.json): arm + Allegro hand + F/T, no gripper ----

struct HandRig {
  HandRig() {
    for (std::uint8_t j = 0; j < 6; ++j) {
      drives[j] = std::make_unique<test::FakeDrive>(arm_bus, static_cast<std::uint8_t>(3 + j), kHome[j]);
      drives[j]->controlwords.reserve(4096);
      drives[j]->sdo_writes.reserve(256);
      arm_bus.add_device(*drives[j]);
    }
    hand_bus.add_device(hand);
    tool_bus.add_device(ft);
    host_bus.add_device(host);
    for (BusFixture* b : {&arm_bus, &hand_bus, &tool_bus, &host_bus}) b->set_recording(false);
    host.keep = false;
    host.heartbeat_period = ms(100);  // feeds the host watchdog (host.watchdog_ms, 500 ms by default)
    hand.record = false;
    hand.tip[2].contact = true;
    hand.tip[2].u_m = 0.003;
    hand.tip[2].normal_force_n = 0.8;
    params.gripper.enabled = false;
    params.hand.enabled = true;
    fw = std::make_unique<Firmware>();
  }
  Status configure() {
    const Status s = fw->configure(
        params, {&arm_bus.fw_bus(), &hand_bus.fw_bus(), &tool_bus.fw_bus(), &host_bus.fw_bus()});
    for (auto& d : drives) d->boot(now);
    return s;
  }
  void tick() {
    arm_bus.deliver(now);
    hand_bus.deliver(now);
    tool_bus.deliver(now);
    host_bus.deliver(now);
    fw->tick(now);
    now += ms(1);
  }

  BusFixture arm_bus{"arm"};
  BusFixture hand_bus{"hand"};
  BusFixture tool_bus{"tool"};
  BusFixture host_bus{"host"};
  std::array<std::unique_ptr<test::FakeDrive>, 6> drives;
  test::FakeHand hand{hand_bus};
  test::FakeFt ft{tool_bus};
  test::FakeHost host{host_bus};
  Params params;
  std::unique_ptr<Firmware> fw;
  TimeNs now = 0;
};

TEST(FirmwareHand, HandComesUpAndContactsAreStreamedWithoutAllocating) {
  HandRig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.host.send(hal::ResetCommand{1}, false, seconds(2));
  std::uint64_t allocations = 0;
  {
    test::AllocGuard guard;
    for (int i = 0; i < 10'000; ++i) rig.tick();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(rig.fw->hand_driver().health().state, hal::DeviceState::kOperational);
  EXPECT_TRUE(rig.hand.servo);
  EXPECT_GT(rig.hand.torque_frames, 4u * 3000u);  // 4 frames per 3 ms cycle
  // Idle explorer after the reset: the joint PD holds the hand; the fake pad's contact on finger 2 never
  // moves, so it is streamed once and every later sample is merged (stream_spacing_m).
  EXPECT_GE(rig.host.contact_batches, 1u);
  EXPECT_GT(rig.fw->hand_module().contacts_merged(), 1000u);
  EXPECT_EQ(rig.fw->hand_module().phase(), hal::ExplorePhase::kIdle);
  EXPECT_EQ(rig.fw->topics().safety.latest().state, SafetyState::kNormal);
  EXPECT_EQ(rig.fw->gripper(), nullptr);
}

// The per-module tick-cost hook: with a TimeSource every module's runs are measured.
TEST(Firmware, TickCostsAreMeasuredWithAnInjectedTimeSource) {
  struct Clock final : TimeSource {
    TimeNs now_ns() override { return t += 250; }
    TimeNs t = 0;
  } clock;
  Rig rig;
  ASSERT_EQ(rig.configure(), Status::kOk);
  rig.run(ms(100));
  for (std::size_t i = 0; i < rig.fw->executive().module_count(); ++i) {
    EXPECT_EQ(rig.fw->executive().entry(i).cost.count(), 0u);
  }
  rig.fw->set_time_source(&clock);
  rig.run(ms(100));
  const Executive& ex = rig.fw->executive();
  EXPECT_EQ(ex.tick_cost().count(), 100u);
  for (std::size_t i = 0; i < ex.module_count(); ++i) {
    EXPECT_GT(ex.entry(i).cost.count(), 0u) << ex.entry(i).module->name();
    EXPECT_EQ(ex.entry(i).cost.max_ns(), 250) << ex.entry(i).module->name();
  }
}

}  // namespace
}  // namespace gk::fw
