#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/control/force_stop.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class ForceStopTest : public testing::GuardedTest {};

// A PG70-like jaw model driven by the intent: the jaws move at the commanded speed; on an object of width w
// they squeeze it with stiffness k until the force reaches the limit (then MOVE_BLOCKED), and at the target
// width they stop (then POS_REACHED).
struct JawSim {
  double opening = 0.069;
  double object_width = -1.0;  // < 0: no object
  double stiffness = 20000.0;  // N/m
  double force_cap = 1e9;      // a soft object saturates here (force never reaches the limit)
  bool stuck = false;          // the jaws do not move at all
  bool emit_blocked = true;
  bool emit_reached = true;
  double virtual_pos = 0.069;
  double force = 0.0;
  double velocity = 0.0;
  bool blocked_sent = false, reached_sent = false;
  std::uint32_t seen_seq = 0;
  bool blocked_impulse = false, reached_impulse = false;

  void step(const GripperIntent& in, double dt) {
    blocked_impulse = reached_impulse = false;
    if (in.seq != seen_seq) {
      seen_seq = in.seq;
      blocked_sent = reached_sent = false;
    }
    const double before = opening;
    if (!stuck && in.kind == GripperIntentKind::kMoveGrip) {
      const double limit_pos =
          object_width >= 0.0 ? object_width - std::min(in.force_limit_n, force_cap) / stiffness : -1.0;
      virtual_pos = std::max(virtual_pos - in.speed_m_s * dt, std::max(in.width_m, limit_pos));
      if (object_width >= 0.0 && virtual_pos < object_width) {
        opening = object_width;
        force = stiffness * (object_width - virtual_pos);
        if (force >= in.force_limit_n * 0.999 && emit_blocked && !blocked_sent) {
          blocked_impulse = blocked_sent = true;
        }
      } else {
        opening = virtual_pos;
        force = 0.0;
        if (opening <= in.width_m + 1e-12 && emit_reached && !reached_sent)
          reached_impulse = reached_sent = true;
      }
    } else if (!stuck && in.kind == GripperIntentKind::kOpen) {
      force = 0.0;
      opening = std::min(opening + in.speed_m_s * dt, in.width_m);
      virtual_pos = opening;
      if (opening >= in.width_m - 1e-12 && emit_reached && !reached_sent)
        reached_impulse = reached_sent = true;
    } else if (in.kind == GripperIntentKind::kStop) {
      force = 0.0;
    }
    velocity = (opening - before) / dt;
  }
};

struct Rig {
  ForceStop fs;
  JawSim jaw;
  ForceStopInput in;
  ForceStopOutput out;
  Tick tick{0, ms(1), 0};
  bool feed_valid = true;
  std::uint32_t next_id = 1;
  std::uint32_t intent_changes = 0;

  explicit Rig(DurationNs period = ms(1), const ForceStopConfig& c = ForceStopConfig{}) : fs(c) {
    tick.period_ns = period;
    step();
  }
  void step() {
    in.opening_m = jaw.opening;
    in.velocity_m_s = jaw.velocity;
    in.force_n = jaw.force;
    in.blocked_impulse = jaw.blocked_impulse;
    in.reached_impulse = jaw.reached_impulse;
    in.valid = feed_valid;
    const std::uint32_t seq = out.intent.seq;
    out = fs.step(tick, in);
    if (out.intent.seq != seq) ++intent_changes;
    jaw.step(out.intent, tick.dt_s());
    tick.now_ns += tick.period_ns;
    ++tick.index;
  }
  void command(ForceStopCommandKind kind, double width = 0.0, double force = 50.0,
               RecheckStage stage = RecheckStage::kAfterLift) {
    in.command = ForceStopCommand{next_id++, kind, width, force, stage};
  }
  // Steps until the outcome is no longer pending; returns elapsed seconds.
  double run(double max_s) {
    const TimeNs t0 = tick.now_ns;
    do {
      step();
    } while (out.outcome == GripOutcome::kPending && to_seconds(tick.now_ns - t0) < max_s);
    return to_seconds(tick.now_ns - t0);
  }
};

TEST_F(ForceStopTest, ClosingOnAnObjectBlocksAtTheForceLimitWithoutAllocating) {
  Rig r;
  r.jaw.object_width = 0.030;
  r.jaw.emit_blocked = false;  // rely on the force watch alone
  r.command(ForceStopCommandKind::kGrasp, 0.0, 60.0);
  std::uint64_t allocations = 0;
  double t = 0.0;
  {
    test::AllocGuard guard;
    t = r.run(5.0);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(r.out.outcome, GripOutcome::kBlocked);
  EXPECT_EQ(r.out.phase, ForceStopPhase::kHolding);
  EXPECT_TRUE(r.out.grasped);
  EXPECT_NEAR(r.out.grasp_width_m, 0.030, 1e-9);
  EXPECT_GE(r.out.grasp_force_n, 0.9 * 60.0);
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kHold);
  EXPECT_DOUBLE_EQ(r.out.intent.force_limit_n, 60.0);
  // 39 mm at 50 mm/s plus the squeeze: under a second.
  EXPECT_GT(t, 0.039 / 0.05);
  EXPECT_LT(t, 1.0);
}

TEST_F(ForceStopTest, MoveGripIntentCarriesForceCurrentAndSpeed) {
  Rig r;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 80.0);
  r.step();
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kMoveGrip);
  EXPECT_DOUBLE_EQ(r.out.intent.force_limit_n, 80.0);
  EXPECT_DOUBLE_EQ(r.out.intent.current_limit_a, 80.0 / r.fs.config().newton_per_amp);
  EXPECT_DOUBLE_EQ(r.out.intent.speed_m_s, r.fs.config().closing_speed_m_s);
  EXPECT_LE(r.out.intent.speed_m_s, 0.082);
}

TEST_F(ForceStopTest, BlockedImpulseStopsOnTheTickItArrives) {
  Rig r;
  r.jaw.object_width = 0.040;
  r.jaw.stiffness = 1e7;  // rigid: the force jumps to the limit and the module reports MOVE_BLOCKED
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  for (int k = 0; k < 5000 && !r.jaw.blocked_impulse; ++k) r.step();
  ASSERT_TRUE(r.jaw.blocked_impulse);
  r.step();
  EXPECT_EQ(r.out.outcome, GripOutcome::kBlocked);
}

// A soft object: the force saturates at 12 N (below 0.9 x 50 N) and the jaws stop moving. The no-progress
// window detects it, debounced by the window length.
TEST_F(ForceStopTest, NoPositionProgressWithContactForceCountsAsBlocked) {
  Rig r;
  r.jaw.object_width = 0.025;
  r.jaw.force_cap = 12.0;
  r.jaw.emit_blocked = false;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  TimeNs contact_ns = -1;
  while (r.out.outcome == GripOutcome::kPending || r.out.outcome == GripOutcome::kNone) {
    r.step();
    if (contact_ns < 0 && r.jaw.force >= 11.99) contact_ns = r.tick.now_ns;
    ASSERT_LT(r.tick.now_ns, seconds(5));
  }
  EXPECT_EQ(r.out.outcome, GripOutcome::kBlocked);
  EXPECT_NEAR(r.out.grasp_width_m, 0.025, 1e-9);
  const double latency = to_seconds(r.tick.now_ns - contact_ns);
  const double window = r.fs.config().progress_window_s;
  EXPECT_GE(latency, 0.0);
  EXPECT_LE(latency, 2 * window + 0.002);  // at most two windows after the jaws stopped
}

TEST_F(ForceStopTest, NoProgressWithoutForceAwayFromClosedIsNotABlock) {
  Rig r;
  r.jaw.stuck = true;  // the module ignores the command: no motion, no force
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  const double t = r.run(10.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kTimeout);
  EXPECT_NEAR(t, r.fs.config().close_timeout_s, 0.01);
  EXPECT_FALSE(r.out.grasped);
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kHold);  // a timeout never releases
}

TEST_F(ForceStopTest, ClosingOnNothingReportsEmpty) {
  Rig r;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  const double t = r.run(5.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kEmpty);
  EXPECT_FALSE(r.out.grasped);
  EXPECT_NEAR(t, 0.069 / 0.05, 0.02);
  // Same without impulses: the position at the end stop decides.
  Rig q;
  q.jaw.emit_reached = false;
  q.jaw.emit_blocked = false;
  q.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  q.run(5.0);
  EXPECT_EQ(q.out.outcome, GripOutcome::kEmpty);
}

TEST_F(ForceStopTest, ReachingATargetWidthWithoutContactIsReached) {
  Rig r;
  r.command(ForceStopCommandKind::kGrasp, 0.020, 50.0);
  r.run(5.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kReached);
  EXPECT_FALSE(r.out.grasped);
}

TEST_F(ForceStopTest, RechecksAfterLiftAndHomeAreStableWhileTheGripPersists) {
  Rig r;
  r.jaw.object_width = 0.030;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  r.run(5.0);
  ASSERT_EQ(r.out.outcome, GripOutcome::kBlocked);
  for (int k = 0; k < 200; ++k) r.step();  // the lift happens here
  r.command(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterLift);
  const double t = r.run(5.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kStable);
  EXPECT_EQ(r.out.after_lift, GripOutcome::kStable);
  EXPECT_EQ(r.out.after_home, GripOutcome::kNone);
  EXPECT_NEAR(t, r.fs.config().recheck_window_s, 0.003);
  r.command(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterHome);
  r.run(5.0);
  EXPECT_EQ(r.out.after_home, GripOutcome::kStable);
  EXPECT_TRUE(r.out.grasped);
  EXPECT_EQ(r.out.phase, ForceStopPhase::kHolding);
}

TEST_F(ForceStopTest, ObjectSlippingOutIsLostAndTheGripperDoesNotOpen) {
  Rig r;
  r.jaw.object_width = 0.030;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  r.run(5.0);
  ASSERT_EQ(r.out.outcome, GripOutcome::kBlocked);
  r.command(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterLift);
  r.step();
  // The object falls out: the jaws snap shut and the force vanishes.
  r.jaw.object_width = -1.0;
  r.jaw.opening = 0.0;
  r.jaw.force = 0.0;
  r.run(5.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kLost);
  EXPECT_EQ(r.out.after_lift, GripOutcome::kLost);
  EXPECT_FALSE(r.out.grasped);
  EXPECT_NE(r.out.intent.kind, GripperIntentKind::kOpen);
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kHold);
}

TEST_F(ForceStopTest, ForceDropAloneIsLost) {
  Rig r;
  r.jaw.object_width = 0.030;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  r.run(5.0);
  r.command(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterHome);
  r.jaw.force_cap = 5.0;  // grip force fades below 0.5 x limit, width unchanged
  r.jaw.virtual_pos = 0.030 - 5.0 / r.jaw.stiffness;
  r.jaw.force = 5.0;
  r.run(5.0);
  EXPECT_EQ(r.out.after_home, GripOutcome::kLost);
}

TEST_F(ForceStopTest, RecheckWithoutAGraspIsLost) {
  Rig r;
  r.command(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterLift);
  r.step();
  EXPECT_EQ(r.out.outcome, GripOutcome::kLost);
  EXPECT_EQ(r.out.after_lift, GripOutcome::kLost);
}

TEST_F(ForceStopTest, StaleInputsWhileClosingLatchAFaultAndKeepTheGrip) {
  Rig r;
  r.jaw.object_width = 0.030;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  for (int k = 0; k < 100; ++k) r.step();
  ASSERT_EQ(r.out.phase, ForceStopPhase::kClosing);
  r.feed_valid = false;
  int ticks = 0;
  while (r.out.phase != ForceStopPhase::kFault && ticks < 1000) {
    r.step();
    ++ticks;
  }
  EXPECT_EQ(r.out.outcome, GripOutcome::kFault);
  EXPECT_EQ(r.out.status, Status::kFault);
  EXPECT_NEAR(ticks * 1e-3, r.fs.config().stale_timeout_s, 0.003);
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kHold);  // keep grip on communication loss
  // Commands other than hold/stop are refused while stale.
  r.command(ForceStopCommandKind::kOpen, 0.05);
  r.step();
  EXPECT_EQ(r.out.status, Status::kFault);
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kHold);
  // Fresh data again: commands are accepted.
  r.feed_valid = true;
  r.step();
  r.command(ForceStopCommandKind::kOpen, 0.05);
  r.step();
  EXPECT_EQ(r.out.status, Status::kOk);
  EXPECT_EQ(r.out.intent.kind, GripperIntentKind::kOpen);
  EXPECT_EQ(r.fs.counters().faults.value(), 1u);
}

TEST_F(ForceStopTest, NonFiniteSamplesAreCountedAndIgnored) {
  Rig r;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  r.step();
  ForceStopInput bad;
  bad.valid = true;
  bad.force_n = std::numeric_limits<double>::quiet_NaN();
  bad.opening_m = 0.05;
  const ForceStopOutput o = r.fs.step(r.tick, bad);
  EXPECT_EQ(r.fs.counters().invalid_samples.value(), 1u);
  EXPECT_EQ(o.phase, ForceStopPhase::kClosing);
  EXPECT_EQ(o.outcome, GripOutcome::kPending);
}

TEST_F(ForceStopTest, MalformedCommandsAreRejected) {
  Rig r;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 1000.0);  // above force_limit_max_n
  r.step();
  EXPECT_EQ(r.out.outcome, GripOutcome::kFault);
  EXPECT_EQ(r.out.status, Status::kInvalid);
  r.command(ForceStopCommandKind::kOpen, 0.2);  // beyond the stroke
  r.step();
  EXPECT_EQ(r.out.status, Status::kInvalid);
  EXPECT_EQ(r.out.phase, ForceStopPhase::kIdle);
  EXPECT_EQ(r.fs.counters().rejected_commands.value(), 2u);
}

TEST_F(ForceStopTest, OpenReachesWidthAndTimesOutWhenStuck) {
  Rig r;
  r.jaw.opening = r.jaw.virtual_pos = 0.01;
  r.command(ForceStopCommandKind::kOpen, 0.05);
  r.run(5.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kReached);
  EXPECT_NEAR(r.jaw.opening, 0.05, 1e-9);
  Rig s;
  s.jaw.opening = 0.01;
  s.jaw.stuck = true;
  s.command(ForceStopCommandKind::kOpen, 0.05);
  s.run(10.0);
  EXPECT_EQ(s.out.outcome, GripOutcome::kTimeout);
  EXPECT_EQ(s.out.intent.kind, GripperIntentKind::kStop);
}

TEST_F(ForceStopTest, WorksAtTheGripperRateOf100Hz) {
  Rig r(ms(10));
  r.jaw.object_width = 0.030;
  r.jaw.emit_blocked = false;
  r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
  r.run(5.0);
  EXPECT_EQ(r.out.outcome, GripOutcome::kBlocked);
  EXPECT_NEAR(r.out.grasp_width_m, 0.030, 1e-9);
}

TEST_F(ForceStopTest, IntentChangesOncePerDecisionAndTenThousandTicksDoNotAllocate) {
  Rig r;
  std::uint64_t allocations = 0;
  int cycles = 0;
  {
    test::AllocGuard guard;
    while (r.tick.index < 12000) {
      r.jaw.object_width = (cycles % 2) ? 0.030 : -1.0;
      r.command(ForceStopCommandKind::kOpen, 0.069);
      r.run(5.0);
      r.command(ForceStopCommandKind::kGrasp, 0.0, 50.0);
      r.run(5.0);
      ++cycles;
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(cycles, 4);
  // Each cycle changes the intent exactly twice: kOpen, kMoveGrip -> kHold... (open, grip, hold).
  EXPECT_LE(r.intent_changes, static_cast<std::uint32_t>(3 * cycles));
  EXPECT_GE(r.intent_changes, static_cast<std::uint32_t>(2 * cycles));
}

}  // namespace
}  // namespace gk::fw
