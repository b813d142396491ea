#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "firmware/control/safety_supervisor.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class SafetySupervisorTest : public testing::GuardedTest {};

constexpr DurationNs kPeriod = ms(1);

SafetyConfig three_devices() {
  SafetyConfig c;
  c.devices[0] = {true, DeviceRole::kArmDrive, 0.05};
  c.devices[1] = {true, DeviceRole::kGripper, 0.1};
  c.devices[2] = {true, DeviceRole::kFtSensor, 0.01};
  return c;
}

// A healthy system at 1 kHz: every watched device and the host talk every tick.
struct Rig {
  SafetySupervisor sup;
  SafetyInput in;
  SafetyOutput out;
  Tick tick{seconds(10), kPeriod, 0};
  std::array<bool, kMaxWatchedDevices> silent{};
  bool host_silent = false;
  std::uint32_t reset_id = 0;

  explicit Rig(const SafetyConfig& c = three_devices()) : sup(c) {
    in.joints_valid = true;
    in.ft_valid = true;
    in.arm_at_rest = true;
    in.q << 0.0, -1.2, 1.5, -1.9, -1.57, 0.0;
  }
  void step() {
    for (std::size_t i = 0; i < silent.size(); ++i) {
      if (!silent[i]) in.devices[i] = DeviceHeartbeat{true, tick.now_ns};
    }
    if (!host_silent) in.host = DeviceHeartbeat{true, tick.now_ns};
    out = sup.step(tick, in);
    tick.now_ns += kPeriod;
    ++tick.index;
  }
  void run(int n) {
    for (int k = 0; k < n; ++k) step();
  }
  Status reset() {
    in.reset_request_id = ++reset_id;
    step();
    return out.reset_status;
  }
  // Runs to normal operation.
  void arm() {
    step();
    ASSERT_EQ(reset(), Status::kOk);
    ASSERT_TRUE(out.allow_motion);
  }
};

TEST_F(SafetySupervisorTest, StartsNotReadyAndNeedsAResetOnceEverythingIsHeard) {
  Rig r;
  r.silent.fill(true);
  r.host_silent = true;
  r.step();
  EXPECT_EQ(r.out.state, SafetyState::kNotReady);
  EXPECT_FALSE(r.out.allow_motion);
  EXPECT_TRUE(r.out.stop_request);
  EXPECT_TRUE(r.out.hold_request);
  EXPECT_TRUE(r.out.gripper_keep_grip);
  // Nothing heard yet: a reset is refused, even before any timeout expired.
  EXPECT_EQ(r.reset(), Status::kFault);
  EXPECT_EQ(r.out.latched.size(), 0u);
  r.silent.fill(false);
  r.host_silent = false;
  r.step();
  EXPECT_EQ(r.reset(), Status::kOk);
  EXPECT_EQ(r.out.state, SafetyState::kNormal);
  EXPECT_TRUE(r.out.allow_motion);
  EXPECT_FALSE(r.out.stop_request);
  EXPECT_FALSE(r.out.gripper_keep_grip);
}

TEST_F(SafetySupervisorTest, StaleDeviceLatchesWithIndexAndTimeThenStopsAndHolds) {
  Rig r;
  r.arm();
  r.silent[1] = true;  // gripper goes quiet
  const TimeNs last_heard = r.in.devices[1].last_rx_ns;
  r.in.arm_at_rest = false;  // the arm is moving
  int ticks = 0;
  while (r.out.allow_motion && ticks < 1000) {
    r.step();
    ++ticks;
  }
  ASSERT_FALSE(r.out.allow_motion);
  ASSERT_EQ(r.out.latched.size(), 1u);
  const FaultRecord f = r.out.latched[0];
  EXPECT_EQ(f.code, FaultCode::kDeviceStale);
  EXPECT_EQ(f.index, 1);
  EXPECT_GT(f.time_ns - last_heard, ms(100));
  EXPECT_LE(f.time_ns - last_heard, ms(100) + kPeriod);
  EXPECT_EQ(r.out.state, SafetyState::kStopping);
  EXPECT_TRUE(r.out.stop_request);
  EXPECT_FALSE(r.out.hold_request);
  EXPECT_TRUE(r.out.gripper_keep_grip);  // the gripper keeps its grip on communication loss
  r.run(10);
  EXPECT_EQ(r.out.state, SafetyState::kStopping);
  r.in.arm_at_rest = true;  // the trajectory has braked
  r.step();
  EXPECT_EQ(r.out.state, SafetyState::kHolding);
  EXPECT_TRUE(r.out.hold_request);
  EXPECT_TRUE(r.out.stop_request);
  EXPECT_EQ(r.sup.fault_log().size(), 1u);
}

TEST_F(SafetySupervisorTest, NothingMovesAgainUntilAResetAndResetNeedsTheCauseGone) {
  Rig r;
  r.arm();
  r.in.estop = true;
  r.step();
  EXPECT_FALSE(r.out.allow_motion);
  r.run(5);
  EXPECT_EQ(r.out.state, SafetyState::kHolding);
  EXPECT_EQ(r.reset(), Status::kFault);  // e-stop still pressed
  EXPECT_FALSE(r.out.allow_motion);
  r.in.estop = false;
  r.run(100);
  EXPECT_FALSE(r.out.allow_motion);  // the cause is gone, but no reset yet
  EXPECT_EQ(r.out.latched_codes, 1u << static_cast<unsigned>(FaultCode::kEStop));
  EXPECT_EQ(r.reset(), Status::kOk);
  EXPECT_TRUE(r.out.allow_motion);
  EXPECT_EQ(r.out.latched.size(), 0u);
  EXPECT_EQ(r.sup.fault_log().size(), 1u);  // the log survives a reset
  EXPECT_EQ(r.sup.counters().resets_refused.value(), 1u);
}

TEST_F(SafetySupervisorTest, ResetIsRefusedWhileStillStopping) {
  Rig r;
  r.arm();
  r.in.arm_at_rest = false;
  r.in.external_fault = true;
  r.in.external_index = 4;
  r.step();
  r.in.external_fault = false;
  EXPECT_EQ(r.out.state, SafetyState::kStopping);
  EXPECT_EQ(r.reset(), Status::kWouldBlock);
  EXPECT_EQ(r.out.latched[0].code, FaultCode::kExternal);
  EXPECT_EQ(r.out.latched[0].index, 4);
}

struct WatchCase {
  const char* name;
  void (*provoke)(SafetyInput&);
  FaultCode code;
  int index;
};

TEST_F(SafetySupervisorTest, EveryWatchRaisesItsOwnReasonCode) {
  const WatchCase cases[] = {
      {"joint position", [](SafetyInput& in) { in.q(3) = 6.5; }, FaultCode::kJointPosition, 3},
      {"joint velocity", [](SafetyInput& in) { in.qd(1) = -4.0; }, FaultCode::kJointVelocity, 1},
      {"joint torque", [](SafetyInput& in) { in.torque(5) = 40.0; }, FaultCode::kJointTorque, 5},
      {"ft force", [](SafetyInput& in) { in.ft_force_n = Vec3(0, 0, -150); }, FaultCode::kFtCollision, 0},
      {"ft torque", [](SafetyInput& in) { in.ft_torque_n_m = Vec3(12, 0, 0); }, FaultCode::kFtCollision, 1},
      {"e-stop", [](SafetyInput& in) { in.estop = true; }, FaultCode::kEStop, 0},
      {"bus passive", [](SafetyInput& in) { in.buses[2] = BusState::kPassive; }, FaultCode::kBusPassive, 2},
      {"bus off", [](SafetyInput& in) { in.buses[0] = BusState::kBusOff; }, FaultCode::kBusOff, 0},
      {"nan joints", [](SafetyInput& in) { in.qd(0) = std::numeric_limits<double>::quiet_NaN(); },
       FaultCode::kInvalidInput, 0},
      {"nan ft", [](SafetyInput& in) { in.ft_force_n.x() = std::numeric_limits<double>::infinity(); },
       FaultCode::kInvalidInput, 1},
  };
  for (const WatchCase& c : cases) {
    Rig r;
    r.arm();
    c.provoke(r.in);
    r.run(5);
    ASSERT_EQ(r.out.latched.size(), 1u) << c.name;
    EXPECT_EQ(r.out.latched[0].code, c.code) << c.name;
    EXPECT_EQ(r.out.latched[0].index, c.index) << c.name;
    EXPECT_FALSE(r.out.allow_motion) << c.name;
    EXPECT_EQ(r.reset(), Status::kFault) << c.name;  // still present
  }
}

TEST_F(SafetySupervisorTest, HostWatchdogTrips) {
  Rig r;
  r.arm();
  r.host_silent = true;
  r.run(499);
  EXPECT_TRUE(r.out.allow_motion);
  r.run(3);
  EXPECT_FALSE(r.out.allow_motion);
  EXPECT_EQ(r.out.latched[0].code, FaultCode::kHostWatchdog);
}

TEST_F(SafetySupervisorTest, BusWarningIsOnlyAWarning) {
  Rig r;
  r.arm();
  r.in.buses[3] = BusState::kWarning;
  r.run(10);
  EXPECT_TRUE(r.out.allow_motion);
  EXPECT_EQ(r.out.bus_warnings, 1u << 3);
  EXPECT_EQ(r.out.latched.size(), 0u);
  SafetyConfig c = three_devices();
  c.bus_passive_is_fault = false;
  Rig q(c);
  q.arm();
  q.in.buses[1] = BusState::kPassive;
  q.run(10);
  EXPECT_TRUE(q.out.allow_motion);
  EXPECT_EQ(q.out.bus_warnings, 1u << 1);
}

TEST_F(SafetySupervisorTest, LimitWatchesAreDebounced) {
  Rig r;
  r.arm();
  r.in.qd(2) = 5.0;  // two samples over the limit, debounce is 3
  r.run(2);
  r.in.qd(2) = 0.0;
  r.run(10);
  EXPECT_TRUE(r.out.allow_motion);
  r.in.qd(2) = 5.0;
  r.run(3);
  EXPECT_FALSE(r.out.allow_motion);
}

TEST_F(SafetySupervisorTest, StopTimeoutForcesHoldAndIsLogged) {
  Rig r;
  r.arm();
  r.in.arm_at_rest = false;
  r.in.estop = true;
  r.run(2100);
  EXPECT_EQ(r.out.state, SafetyState::kHolding);
  ASSERT_EQ(r.out.latched.size(), 2u);
  EXPECT_EQ(r.out.latched[1].code, FaultCode::kStopTimeout);
  EXPECT_TRUE(r.out.hold_request);
}

TEST_F(SafetySupervisorTest, LatchedListAndLogHaveFixedCapacity) {
  SafetyConfig c;
  c.host_watchdog_enabled = false;
  for (auto& d : c.devices) d = {true, DeviceRole::kOther, 0.01};
  Rig r(c);
  r.arm();
  // 8 stale devices + 6 position + 6 velocity faults = 20 > 16 latched slots.
  r.silent.fill(true);
  r.in.q = JointVec::Constant(7.0);
  r.in.qd = JointVec::Constant(9.0);
  r.run(50);
  EXPECT_EQ(r.out.latched.size(), kMaxLatchedFaults);
  EXPECT_EQ(r.out.fault_total, 20u);
  EXPECT_EQ(r.sup.counters().latched_overflow.value(), 4u);
  EXPECT_EQ(r.sup.fault_log().size(), 20u);
  // Each (code, index) latches once: more ticks add nothing.
  r.run(50);
  EXPECT_EQ(r.out.fault_total, 20u);
}

TEST_F(SafetySupervisorTest, TenThousandTicksWithFaultsAndResetsDoNotAllocate) {
  Rig r;
  r.arm();
  std::uint64_t allocations = 0;
  int cycles = 0;
  {
    test::AllocGuard guard;
    for (int k = 0; k < 10000; ++k) {
      r.in.estop = (k % 1000) < 20;
      r.step();
      if (!r.out.allow_motion && !r.in.estop && k % 1000 == 500) {
        if (r.reset() == Status::kOk) ++cycles;
      }
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(cycles, 10);
}

}  // namespace
}  // namespace gk::fw
