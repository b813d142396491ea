#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "firmware/control/collision_detector.hpp"
#include "firmware/control/force_stop.hpp"
#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/control/safety_supervisor.hpp"
#include "firmware/control/trajectory.hpp"
#include "firmware/control/visual_servo.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class GraspSequencerTest : public testing::GuardedTest {};

constexpr DurationNs kPeriod = ms(1);
constexpr double kToolLength = 0.15;  // flange -> TCP between the jaws

ArmKinematicsConfig kinematics_with_tool() {
  ArmKinematicsConfig k = ArmKinematicsConfig::ur5();
  k.tool(2, 3) = kToolLength;
  return k;
}

JointVec grasp_joints() {
  JointVec q;
  q << 0.3, -1.3, 1.9, -2.17, -1.5708, 0.0;  // tool pointing down, in front of the robot
  return q;
}

// Jaw model (as in the force-stop tests, reduced): moves at the commanded speed, squeezes an object of width
// w.
struct Jaws {
  double opening = 0.02;
  double object_width = 0.03;  // < 0: nothing between the jaws
  double virtual_pos = 0.02;
  double force = 0.0;
  double velocity = 0.0;
  bool stuck = false;  // ignores every command
  void step(const GripperIntent& in, double dt) {
    const double before = opening;
    if (stuck) {
      velocity = 0.0;
      return;
    }
    if (in.kind == GripperIntentKind::kMoveGrip) {
      const double limit = object_width >= 0.0 ? object_width - in.force_limit_n / 20000.0 : 0.0;
      virtual_pos = std::max(virtual_pos - in.speed_m_s * dt, std::max(in.width_m, limit));
      if (object_width >= 0.0 && virtual_pos < object_width) {
        opening = object_width;
        force = 20000.0 * (object_width - virtual_pos);
      } else {
        opening = virtual_pos;
        force = 0.0;
      }
    } else if (in.kind == GripperIntentKind::kOpen) {
      force = 0.0;
      opening = std::min(opening + in.speed_m_s * dt, in.width_m);
      virtual_pos = opening;
    }
    velocity = (opening - before) / dt;
  }
};

// One control cell: the modules wired the way a runtime shell would, and a plant: perfect joint tracking, a
// rigid surface under the TCP (optional) seen by the F/T sensor, and the jaws.
struct Cell {
  SafetySupervisor safety;
  GraspSequencer seq;
  Trajectory traj;
  ForceStop gripper;
  CollisionDetector collision;
  Jaws jaws;
  Tick tick{0, kPeriod, 0};
  JointVec q_measured = SequencerConfig{}.home_joints;
  bool surface = false;
  double surface_z = 0.0;
  Vec3 ft_bias = Vec3(0.5, -0.3, -9.0);
  bool trajectory_stalled = false;  // the drives stop following (the generator is not stepped)
  bool allow_override = true;       // when false, forces safety allow_motion off (a fault elsewhere)
  bool estop = false;
  bool arm_link_disturbed = false;
  std::uint32_t reset_id = 0;

  SafetyOutput s_out;
  SequencerOutput q_out;
  TrajectoryOutput t_out;
  ForceStopOutput g_out;
  CollisionOutput c_out;
  SequencerInput s_in;
  GraspCommand pending{};
  RefineFeedback refine{};
  // Optional visual servo in the loop (as ServoModule wires it): the camera sees the TRUE TCP, which sits
  // calib_offset from the nominal one (an arm calibration error); measurements at ~30 Hz while vision_on.
  VisualServo* servo = nullptr;
  Vec3 calib_offset = Vec3::Zero();
  bool vision_on = true;
  ArmStream stream{};
  std::uint8_t servo_stage = 0;

  static SafetyConfig safety_config() {
    SafetyConfig c;
    c.host_watchdog_enabled = false;
    c.require_reset_at_start = false;
    return c;
  }
  static TrajectoryConfig trajectory_config() {
    TrajectoryConfig c;
    c.ik.kinematics = kinematics_with_tool();
    return c;
  }
  static SequencerConfig sequencer_config(bool visual_servo = false) {
    SequencerConfig c;
    c.ik.kinematics = kinematics_with_tool();
    c.visual_servo_enabled = visual_servo;
    return c;
  }

  explicit Cell(const SequencerConfig& sc = sequencer_config())
      : safety(safety_config()), seq(sc), traj(trajectory_config()) {
    for (int k = 0; k < 5; ++k) step();
  }

  Pose tcp() const { return t_out.tcp_target; }

  void step() {
    // Sensors from the plant.
    SafetyInput si;
    si.q = q_measured;
    si.joints_valid = true;
    si.arm_at_rest = t_out.phase == TrajectoryPhase::kHolding;
    si.ft_force_n = c_out.force_n;
    si.ft_torque_n_m = c_out.torque_n_m;
    si.ft_valid = c_out.tared;
    si.estop = estop;
    si.reset_request_id = reset_id;
    s_out = safety.step(tick, si);

    s_in.command = pending;
    s_in.safety_allow_motion = s_out.allow_motion && allow_override;
    s_in.trajectory = t_out;
    s_in.gripper = g_out;
    s_in.collision = c_out;
    s_in.refine = refine;
    s_in.arm_link_disturbed = arm_link_disturbed;
    q_out = seq.step(tick, s_in);
    if (servo) run_servo();

    if (!trajectory_stalled) {
      TrajectoryInput ti;
      ti.request = q_out.arm;
      ti.q_measured = q_measured;
      ti.q_measured_valid = true;
      ti.stop = s_out.stop_request;
      ti.stream = stream;
      t_out = traj.step(tick, ti);
    }

    ForceStopInput gi;
    gi.command = q_out.gripper;
    gi.opening_m = jaws.opening;
    gi.velocity_m_s = jaws.velocity;
    gi.force_n = jaws.force;
    gi.valid = true;
    g_out = gripper.step(tick, gi);

    CollisionInput ci;
    Vec3 f = ft_bias;
    if (surface && t_out.valid && tcp().position.z() < surface_z)
      f.z() += 5000.0 * (surface_z - tcp().position.z());
    ci.force_n = f;
    ci.torque_n_m = Vec3::Zero();
    ci.valid = true;
    ci.armed = q_out.collision.armed;
    ci.tare_request_id = q_out.collision.tare_request_id;
    ci.clear = q_out.collision.clear;
    c_out = collision.step(tick, ci);

    // Plant.
    if (t_out.valid) q_measured = t_out.q_target;
    jaws.step(g_out.intent, tick.dt_s());
    tick.now_ns += kPeriod;
    ++tick.index;
  }

  Vec3 true_tcp() const { return t_out.tcp_target.position + calib_offset; }

  void run_servo() {
    const bool on = q_out.refine.active;
    if (on && (servo->output().state == ServoState::kIdle || q_out.refine.stage != servo_stage)) {
      servo->start(tick.now_ns);
      servo_stage = q_out.refine.stage;
    }
    if (!on && servo->output().state != ServoState::kIdle) servo->stop();
    VisualServoInput vi;
    vi.tcp_nominal = t_out.tcp_target;
    if (on && vision_on && tick.index % 33 == 0) {
      vi.has_measurement = true;
      vi.measurement.capture_time_ns = tick.now_ns;
      vi.measurement.hand = t_out.tcp_target;
      vi.measurement.hand.position = true_tcp();
      vi.measurement.target = q_out.refine.target;
      vi.measurement.target.position += q_out.refine.target_offset_m;
      vi.measurement.quality = 1.0;
    }
    const VisualServoOutput& so = servo->step(tick, vi);
    refine = RefineFeedback{};
    switch (so.state) {
      case ServoState::kIdle:
        refine.state = RefineState::kIdle;
        break;
      case ServoState::kRunning:
        refine.state = RefineState::kRunning;
        break;
      case ServoState::kHolding:
        refine.state = RefineState::kHolding;
        break;
      case ServoState::kConverged:
        refine.state = RefineState::kConverged;
        break;
      case ServoState::kFault:
        refine.state = RefineState::kFailed;
        break;
    }
    refine.vision_lost = so.state == ServoState::kFault && so.fault == ServoFault::kVisionTimeout;
    stream.stamp_ns = tick.now_ns;
    stream.active = on && so.state != ServoState::kFault && so.state != ServoState::kIdle;
    stream.qd_rad_s.setZero();
    if (stream.active) {
      // Twist -> joint velocity, damped least squares on the nominal Jacobian.
      const Mat6 j = traj.ik().kinematics().jacobian(t_out.q_target);
      Vec6 twist;
      twist << so.linear_m_s, so.angular_rad_s;
      stream.qd_rad_s = j.transpose() * (j * j.transpose() + 1e-4 * Mat6::Identity()).ldlt().solve(twist);
    }
  }

  // Runs until the sequence ends (or max ticks); returns ticks run.
  int run(int max_ticks) {
    int k = 0;
    for (; k < max_ticks; ++k) {
      step();
      if (q_out.phase == SequencerPhase::kDone || q_out.outcome == GraspOutcome::kRejected) break;
    }
    return k;
  }
  int run_until_phase(SequencerPhase p, int max_ticks) {
    int k = 0;
    for (; k < max_ticks && q_out.phase != p; ++k) step();
    return k;
  }

  GraspCommand command(std::uint32_t id, GraspType type = GraspType::kPinch) const {
    const ArmKinematics kin(kinematics_with_tool());
    GraspCommand c;
    c.id = id;
    c.grasp = kin.forward_pose(grasp_joints());
    c.approach_dir = c.grasp.orientation.toRotationMatrix().col(2);  // along the tool axis
    c.pre_grasp = c.grasp;
    c.pre_grasp.position -= 0.10 * c.approach_dir;
    c.opening_width_m = 0.05;
    c.force_limit_n = 40.0;
    c.type = type;
    return c;
  }
};

TEST_F(GraspSequencerTest, PinchGraspSucceedsEndToEndWithoutAllocating) {
  Cell cell;
  const GraspCommand cmd = cell.command(1);
  ASSERT_LT(cmd.approach_dir.z(), -0.99);  // straight down
  cell.pending = cmd;
  std::uint64_t allocations = 0;
  int ticks = 0;
  SequencerPhase visited[16];
  int n_visited = 0;
  SequencerPhase last = SequencerPhase::kIdle;
  {
    test::AllocGuard guard;
    for (; ticks < 60000; ++ticks) {
      cell.step();
      if (cell.q_out.phase != last && n_visited < 16) visited[n_visited++] = last = cell.q_out.phase;
      if (cell.q_out.phase == SequencerPhase::kDone) break;
    }
    // Keep the whole cell ticking at least 10,000 ticks under the guard.
    for (int k = 0; k < 2000 || ticks + k < 10000; ++k) cell.step();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kStable)
      << static_cast<int>(cell.q_out.reason) << " in " << to_string(cell.q_out.failed_phase);
  const SequencerPhase expected[] = {
      SequencerPhase::kPreGrasp, SequencerPhase::kApproach, SequencerPhase::kClose,    SequencerPhase::kLift,
      SequencerPhase::kVerify,   SequencerPhase::kHome,     SequencerPhase::kReverify, SequencerPhase::kDone};
  ASSERT_EQ(n_visited, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(visited[i], expected[i]) << i;
  EXPECT_TRUE(cell.g_out.grasped);
  EXPECT_EQ(cell.g_out.after_lift, GripOutcome::kStable);
  EXPECT_EQ(cell.g_out.after_home, GripOutcome::kStable);
  EXPECT_NEAR(cell.g_out.grasp_width_m, 0.03, 1e-9);
  EXPECT_LT((cell.q_measured - cell.seq.config().home_joints).norm(), 1e-9);
  EXPECT_EQ(cell.g_out.intent.kind, GripperIntentKind::kHold);
}

TEST_F(GraspSequencerTest, ClosingOnNothingEndsEmptyAndSafe) {
  Cell cell;
  cell.jaws.object_width = -1.0;
  cell.pending = cell.command(2);
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kEmpty);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kNoObject);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kClose);
  EXPECT_EQ(cell.q_out.arm.kind, ArmMotionKind::kStop);
  EXPECT_EQ(cell.q_out.gripper.kind, ForceStopCommandKind::kHold);
}

TEST_F(GraspSequencerTest, ObjectLostDuringLiftIsReportedAtVerify) {
  Cell cell;
  cell.pending = cell.command(3);
  cell.run_until_phase(SequencerPhase::kLift, 60000);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kLift);
  cell.jaws.object_width = -1.0;  // it slips out: the jaws snap shut and the force is gone
  cell.jaws.opening = cell.jaws.virtual_pos = 0.0;
  cell.jaws.force = 0.0;
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kLost);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kVerify);
  EXPECT_EQ(cell.g_out.after_lift, GripOutcome::kLost);
  EXPECT_NE(cell.g_out.intent.kind, GripperIntentKind::kOpen);
}

TEST_F(GraspSequencerTest, UnexpectedContactDuringPinchApproachIsACollision) {
  Cell cell;
  const GraspCommand cmd = cell.command(4);
  cell.surface = true;
  cell.surface_z = cmd.grasp.position.z() + 0.04;  // something in the way, 4 cm above the grasp point
  cell.pending = cmd;
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kCollision);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kUnexpectedContact);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kApproach);
  for (int k = 0; k < 500; ++k) cell.step();
  EXPECT_EQ(cell.t_out.phase, TrajectoryPhase::kHolding);
  // Stopped within a few mm of the contact: 8 N at 5 kN/m is 1.6 mm, plus 1 ms of detection latency and
  // braking at the full 1 m/s^2 from 75 mm/s (2.8 mm).
  const double penetration = cell.surface_z - cell.tcp().position.z();
  EXPECT_GT(penetration, 0.0);
  EXPECT_LT(penetration, 0.006);
  EXPECT_FALSE(cell.q_out.collision.armed);
}

// The same contact while the arm's feedback link was disturbed (lost frames jerk the drives): not trusted as
// a contact; the approach fails as a trajectory failure, a fault.
TEST_F(GraspSequencerTest, ContactWhileTheArmLinkIsDisturbedIsATrajectoryFailure) {
  Cell cell;
  const GraspCommand cmd = cell.command(4);
  cell.surface = true;
  cell.surface_z = cmd.grasp.position.z() + 0.04;
  cell.arm_link_disturbed = true;
  cell.pending = cmd;
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kFault);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kTrajectoryFailed);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kApproach);
}

TEST_F(GraspSequencerTest, PowerGraspApproachesUntilContactBacksOffAndCloses) {
  Cell cell;
  const GraspCommand cmd = cell.command(5, GraspType::kPower);
  cell.surface = true;
  cell.surface_z = cmd.grasp.position.z() - 0.01;  // contact 1 cm beyond the nominal grasp point
  cell.pending = cmd;
  cell.run_until_phase(SequencerPhase::kClose, 60000);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kClose);
  // Backed off 5 mm from the contact point (1.6 mm into the surface at detection): 3.4 mm above it.
  const double z = cell.tcp().position.z();
  EXPECT_NEAR(z, cell.surface_z + 0.005 - 8.0 / 5000.0, 0.001);
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kStable) << static_cast<int>(cell.q_out.reason);
}

TEST_F(GraspSequencerTest, RejectsPosesOutsideTheWorkspace) {
  Cell cell;
  GraspCommand cmd = cell.command(6);
  cmd.grasp.position = Vec3(1.2, 0.0, 0.2);
  cmd.pre_grasp.position = Vec3(1.2, 0.0, 0.3);
  cell.pending = cmd;
  cell.step();
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kRejected);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kOutsideWorkspace);
  EXPECT_EQ(cell.q_out.phase, SequencerPhase::kIdle);
  EXPECT_EQ(cell.q_out.arm.kind, ArmMotionKind::kNone);
}

TEST_F(GraspSequencerTest, RejectsPosesUnreachableWithinJointLimits) {
  SequencerConfig sc = Cell::sequencer_config();
  sc.ik.q_min(0) = -0.2;  // the base may not turn to the grasp at q1 = 0.3
  sc.ik.q_max(0) = 0.2;
  Cell cell(sc);
  cell.pending = cell.command(7);
  cell.step();
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kRejected);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kJointLimits);
}

TEST_F(GraspSequencerTest, RejectsMalformedCommands) {
  struct Case {
    const char* name;
    void (*spoil)(GraspCommand&);
    GraspReason reason;
  };
  const Case cases[] = {
      {"nan", [](GraspCommand& c) { c.grasp.position.x() = std::numeric_limits<double>::quiet_NaN(); },
       GraspReason::kInvalidCommand},
      {"zero force", [](GraspCommand& c) { c.force_limit_n = 0.0; }, GraspReason::kInvalidCommand},
      {"too wide", [](GraspCommand& c) { c.opening_width_m = 0.08; }, GraspReason::kInvalidCommand},
      {"bad quaternion", [](GraspCommand& c) { c.grasp.orientation.coeffs() *= 2.0; },
       GraspReason::kInvalidCommand},
      {"sideways approach", [](GraspCommand& c) { c.approach_dir = Vec3(1.0, 0.0, 0.0); },
       GraspReason::kApproachMismatch},
  };
  std::uint32_t id = 10;
  for (const Case& k : cases) {
    Cell cell;
    GraspCommand cmd = cell.command(++id);
    k.spoil(cmd);
    cell.pending = cmd;
    cell.step();
    EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kRejected) << k.name;
    EXPECT_EQ(cell.q_out.reason, k.reason) << k.name;
  }
}

TEST_F(GraspSequencerTest, SafetyFaultAfterTheGraspStopsTheArmAndKeepsTheGrip) {
  Cell cell;
  cell.pending = cell.command(20);
  cell.run_until_phase(SequencerPhase::kLift, 60000);
  for (int k = 0; k < 200; ++k) cell.step();  // lifting
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kLift);
  cell.allow_override = false;
  cell.step();
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kFault);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kSafetyFault);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kLift);
  EXPECT_EQ(cell.q_out.arm.kind, ArmMotionKind::kStop);
  EXPECT_EQ(cell.q_out.gripper.kind, ForceStopCommandKind::kHold);
  for (int k = 0; k < 1000; ++k) cell.step();
  EXPECT_EQ(cell.t_out.phase, TrajectoryPhase::kHolding);
  EXPECT_TRUE(cell.g_out.grasped);  // still holding the object
  EXPECT_EQ(cell.g_out.intent.kind, GripperIntentKind::kHold);
  // A new command while motion is not allowed is rejected.
  cell.pending = cell.command(21);
  cell.step();
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kRejected);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kSafetyNotReady);
}

// The real supervisor in the loop: an e-stop while carrying the object home brakes the arm, holds it, keeps
// the grip, and nothing moves until the e-stop is released and a reset is accepted.
TEST_F(GraspSequencerTest, EStopWhileCarryingBrakesHoldsKeepsGripAndNeedsAReset) {
  Cell cell;
  cell.pending = cell.command(25);
  cell.run_until_phase(SequencerPhase::kHome, 60000);
  for (int k = 0; k < 300; ++k) cell.step();
  ASSERT_EQ(cell.t_out.phase, TrajectoryPhase::kMoving);
  cell.estop = true;
  cell.step();
  EXPECT_EQ(cell.s_out.state, SafetyState::kStopping);
  cell.step();
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kFault);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kSafetyFault);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kHome);
  int ticks = 0;
  while (cell.s_out.state != SafetyState::kHolding && ticks < 5000) {
    cell.step();
    ++ticks;
  }
  EXPECT_EQ(cell.s_out.state, SafetyState::kHolding);
  EXPECT_LT(ticks, 2000);  // a controlled stop, well inside max_stop_time_s
  EXPECT_EQ(cell.t_out.phase, TrajectoryPhase::kHolding);
  EXPECT_TRUE(cell.g_out.grasped);
  EXPECT_EQ(cell.g_out.intent.kind, GripperIntentKind::kHold);
  EXPECT_TRUE(cell.s_out.gripper_keep_grip);
  const JointVec held = cell.q_measured;
  cell.reset_id = 1;
  cell.step();
  EXPECT_EQ(cell.s_out.reset_status, Status::kFault);  // e-stop still pressed
  cell.estop = false;
  cell.pending = cell.command(26);
  for (int k = 0; k < 100; ++k) cell.step();
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kRejected);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kSafetyNotReady);
  EXPECT_EQ(cell.q_measured, held);  // nothing moved
  cell.reset_id = 2;
  cell.step();
  EXPECT_EQ(cell.s_out.reset_status, Status::kOk);
  EXPECT_TRUE(cell.s_out.allow_motion);
}

TEST_F(GraspSequencerTest, StuckGripperTimesOutInClose) {
  Cell cell;
  cell.pending = cell.command(35);
  cell.run_until_phase(SequencerPhase::kClose, 60000);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kClose);
  cell.jaws.stuck = true;
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kTimeout);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kGripperTimeout);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kClose);
  EXPECT_EQ(cell.q_out.gripper.kind, ForceStopCommandKind::kHold);
}

TEST_F(GraspSequencerTest, EveryStepHasATimeout) {
  Cell cell;
  cell.pending = cell.command(30);
  cell.step();
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kPreGrasp);
  cell.trajectory_stalled = true;  // the arm never reports done
  const int ticks = cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kTimeout);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kStepTimeout);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kPreGrasp);
  EXPECT_NEAR(ticks * 1e-3, cell.seq.config().pre_grasp_timeout_s, 0.01);
}

TEST_F(GraspSequencerTest, BusyCommandIsRefusedWithoutDisturbingTheRunningOne) {
  Cell cell;
  cell.pending = cell.command(40);
  for (int k = 0; k < 100; ++k) cell.step();
  cell.pending = cell.command(41);
  cell.step();
  EXPECT_EQ(cell.q_out.command_id, 40u);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kRunning);
  EXPECT_EQ(cell.q_out.rejected_id, 41u);
  EXPECT_EQ(cell.q_out.rejected_reason, GraspReason::kBusy);
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kStable);
  EXPECT_EQ(cell.q_out.command_id, 40u);
}

TEST_F(GraspSequencerTest, AbortStopsAndHolds) {
  Cell cell;
  cell.pending = cell.command(50);
  for (int k = 0; k < 300; ++k) cell.step();
  cell.s_in.abort = true;
  cell.step();
  cell.s_in.abort = false;
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kAborted);
  EXPECT_EQ(cell.q_out.arm.kind, ArmMotionKind::kStop);
  for (int k = 0; k < 2000; ++k) cell.step();
  EXPECT_EQ(cell.t_out.phase, TrajectoryPhase::kHolding);
}

TEST_F(GraspSequencerTest, VisualServoHookIsOffByDefaultAndWaitsForTheServoWhenOn) {
  EXPECT_FALSE(SequencerConfig{}.visual_servo_enabled);
  Cell cell(Cell::sequencer_config(true));
  cell.pending = cell.command(60);
  cell.run_until_phase(SequencerPhase::kServo, 60000);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  EXPECT_TRUE(cell.q_out.refine.active);
  EXPECT_LT((cell.q_out.refine.target.position - cell.command(60).grasp.position).norm(), 1e-12);
  // The approach stopped refine_standoff_m short of the grasp pose, back along the approach.
  const GraspCommand c60 = cell.command(60);
  EXPECT_LT((cell.tcp().position - (c60.grasp.position - 0.06 * c60.approach_dir)).norm(), 1e-4);
  EXPECT_EQ(cell.q_out.refine.stage, 1);
  EXPECT_LT((cell.q_out.refine.target_offset_m + 0.06 * c60.approach_dir).norm(), 1e-12);
  cell.refine.state = RefineState::kRunning;
  for (int k = 0; k < 100; ++k) cell.step();
  EXPECT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  cell.refine.state = RefineState::kConverged;  // stage 1 (standoff) converged: stage 2 to the grasp pose
  cell.step();
  EXPECT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  EXPECT_EQ(cell.q_out.refine.stage, 2);
  EXPECT_EQ(cell.q_out.refine.target_offset_m, Vec3::Zero());
  cell.refine.state = RefineState::kRunning;
  cell.step();
  cell.refine.state = RefineState::kConverged;
  cell.step();
  EXPECT_EQ(cell.q_out.phase, SequencerPhase::kClose);
  EXPECT_FALSE(cell.q_out.refine.active);
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kStable);

  Cell failing(Cell::sequencer_config(true));
  failing.pending = failing.command(61);
  failing.run_until_phase(SequencerPhase::kServo, 60000);
  failing.refine.state = RefineState::kFailed;
  failing.step();
  EXPECT_EQ(failing.q_out.outcome, GraspOutcome::kFault);
  EXPECT_EQ(failing.q_out.reason, GraspReason::kRefineFailed);
  EXPECT_FALSE(failing.q_out.refine.active);
}

TEST_F(GraspSequencerTest, RefineWithTheServoRemovesACalibrationErrorBeforeClosing) {
  VisualServo servo;
  Cell cell(Cell::sequencer_config(true));
  cell.servo = &servo;
  cell.calib_offset = Vec3(0.012, -0.006, 0.004);  // 14 mm: the true TCP is off the nominal one
  const GraspCommand cmd = cell.command(70);
  cell.pending = cmd;
  cell.run_until_phase(SequencerPhase::kServo, 60000);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  // The approach ended on the nominal grasp pose, so the true error is the calibration error.
  EXPECT_GT((cell.true_tcp() - cmd.grasp.position).norm(), 0.010);
  const TimeNs t0 = cell.tick.now_ns;
  bool streamed = false;
  while (cell.q_out.phase == SequencerPhase::kServo && cell.tick.now_ns - t0 < ms(5000)) {
    cell.step();
    streamed = streamed || cell.t_out.phase == TrajectoryPhase::kStreaming;
  }
  EXPECT_TRUE(streamed);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kClose) << static_cast<int>(cell.q_out.reason);
  EXPECT_LT(to_seconds(cell.tick.now_ns - t0), 3.0);
  EXPECT_LT((cell.true_tcp() - cmd.grasp.position).norm(), 0.003);
  EXPECT_FALSE(cell.q_out.refine.active);
  EXPECT_FALSE(cell.stream.active);
  cell.run(60000);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kStable) << static_cast<int>(cell.q_out.reason);
}

TEST_F(GraspSequencerTest, StaleVisionHoldsStillThenFailsAsVisionLost) {
  VisualServo servo;
  Cell cell(Cell::sequencer_config(true));
  cell.servo = &servo;
  cell.calib_offset = Vec3(0.015, 0.0, 0.0);
  cell.pending = cell.command(71);
  cell.run_until_phase(SequencerPhase::kServo, 60000);
  for (int k = 0; k < 150; ++k) cell.step();  // servoing
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  cell.vision_on = false;  // occluded from here
  const TimeNs t_lost = cell.tick.now_ns;
  // Hold after hold_age_s (0.2 s): the stream commands zero, the arm decelerates, then the target is still.
  while (cell.tick.now_ns - t_lost < ms(300)) cell.step();
  EXPECT_EQ(cell.refine.state, RefineState::kHolding);
  EXPECT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  const JointVec held = cell.t_out.q_target;
  double moved = 0.0;
  while (cell.q_out.phase == SequencerPhase::kServo && cell.tick.now_ns - t_lost < ms(3000)) {
    cell.step();
    if (cell.q_out.phase == SequencerPhase::kServo)
      moved = std::max(moved, (cell.t_out.q_target - held).norm());
  }
  EXPECT_EQ(moved, 0.0);  // no motion on stale data
  // The servo's vision timeout (1 s) faults the refinement: vision lost, arm stopped, grip not closed.
  EXPECT_EQ(cell.q_out.phase, SequencerPhase::kDone);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kFault);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kVisionLost);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kServo);
  EXPECT_NEAR(to_seconds(cell.tick.now_ns - t_lost), 1.0, 0.05);
  EXPECT_EQ(cell.q_out.arm.kind, ArmMotionKind::kStop);
  for (int k = 0; k < 500; ++k) cell.step();
  EXPECT_EQ(cell.t_out.phase, TrajectoryPhase::kHolding);
}

TEST_F(GraspSequencerTest, RefineThatNeverConvergesTimesOut) {
  SequencerConfig sc = Cell::sequencer_config(true);
  sc.refine_timeout_s = 0.5;
  Cell cell(sc);
  cell.pending = cell.command(72);
  cell.run_until_phase(SequencerPhase::kServo, 60000);
  ASSERT_EQ(cell.q_out.phase, SequencerPhase::kServo);
  cell.refine.state = RefineState::kHolding;  // a servo that keeps waiting
  const int ticks = cell.run(2000);
  EXPECT_NEAR(ticks, 500, 5);
  EXPECT_EQ(cell.q_out.outcome, GraspOutcome::kTimeout);
  EXPECT_EQ(cell.q_out.reason, GraspReason::kStepTimeout);
  EXPECT_EQ(cell.q_out.failed_phase, SequencerPhase::kServo);
}

}  // namespace
}  // namespace gk::fw
