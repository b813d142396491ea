// ServoModule: refine-phase gating, twist -> joint velocity, stream ownership, hold and fault.
#include <gtest/gtest.h>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/runtime/params.hpp"
#include "firmware/runtime/servo_module.hpp"
#include "tests/support/alloc_guard.hpp"

namespace gk::fw {
namespace {

constexpr DurationNs kPeriod = ms(4);  // 250 Hz arm group

JointVec home() {
  JointVec q;
  q << 0.0, -1.2, 1.5, -1.9, -1.5708, 0.0;
  return q;
}

hal::Pose to_hal(const Pose& p) {
  hal::Pose h;
  h.position_m = {p.position.x(), p.position.y(), p.position.z()};
  h.orientation_wxyz = {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()};
  return h;
}

struct ServoRig {
  Topics topics;
  ServoModule module;
  ArmKinematics kin;
  Tick tick{ms(1000), kPeriod, 0};
  Pose tcp;

  explicit ServoRig(bool enabled = true) {
    ServoModuleConfig c;
    c.enabled = enabled;
    EXPECT_EQ(module.configure(c, topics), Status::kOk);
    TrajectoryOutput t;
    t.valid = true;
    t.q_target = home();
    t.tcp_target = kin.forward_pose(home());
    tcp = t.tcp_target;
    topics.trajectory.publish(t, tick.now_ns);
  }
  void refine(bool on) {
    SequencerOutput s;
    s.phase = on ? SequencerPhase::kServo : SequencerPhase::kClose;
    s.refine.active = on;
    topics.sequencer.publish(s, tick.now_ns);
  }
  // A measurement captured now: the hand is at the TCP, the target `offset` away.
  void measure(const Vec3& offset) {
    hal::VisionMeasurement v;
    v.capture_time_ns = tick.now_ns;
    v.hand = to_hal(tcp);
    Pose target = tcp;
    target.position += offset;
    v.target = to_hal(target);
    v.quality = 1.0;
    topics.vision.publish(v, tick.now_ns);
  }
  void run() {
    module.run(tick);
    tick.now_ns += kPeriod;
    ++tick.index;
  }
};

TEST(ServoModule, DampedLeastSquaresReproducesTheTwist) {
  const ArmKinematics kin;
  const Mat6 j = kin.jacobian(home());
  Vec6 twist;
  twist << 0.02, -0.01, 0.005, 0.0, 0.05, -0.02;
  const JointVec qd = twist_to_joint_velocity(j, twist, 1e-3);
  EXPECT_LT((j * qd - twist).norm(), 1e-4 * twist.norm() + 1e-6);
  EXPECT_EQ(twist_to_joint_velocity(j, Vec6::Zero(), 0.01), JointVec::Zero());
}

TEST(ServoModule, StreamsJointVelocitiesTowardsTheTargetOnlyWhileRefining) {
  ServoRig rig;
  test::AllocGuard guard;
  // Not refining: nothing on the arm stream (it belongs to nobody), servo idle.
  rig.measure(Vec3(0.01, 0.0, 0.0));
  rig.run();
  EXPECT_EQ(rig.topics.arm_stream.generation(), 0u);
  EXPECT_EQ(rig.topics.servo.latest().state, ServoState::kIdle);

  rig.refine(true);
  rig.measure(Vec3(0.01, 0.0, 0.0));
  rig.run();
  EXPECT_EQ(rig.module.starts(), 1u);
  const ServoState st = rig.topics.servo.latest().state;
  EXPECT_EQ(st, ServoState::kRunning);
  const ArmStream& s = rig.topics.arm_stream.latest();
  ASSERT_TRUE(s.active);
  EXPECT_EQ(s.stamp_ns, rig.tick.now_ns - kPeriod);
  // The joint velocity moves the nominal TCP along +x (the error), at the servo's gain times 10 mm.
  const Vec6 twist = rig.kin.jacobian(home()) * s.qd_rad_s;
  EXPECT_GT(twist(0), 0.01);
  EXPECT_LT(std::abs(twist(1)) + std::abs(twist(2)), 0.05 * twist(0));
  EXPECT_LT(twist.tail<3>().norm(), 1e-3);
  EXPECT_EQ(refine_feedback(rig.topics.servo.latest()).state, RefineState::kRunning);

  // Refine ends: one inactive publish, then the topic is left alone.
  rig.refine(false);
  rig.run();
  EXPECT_FALSE(rig.topics.arm_stream.latest().active);
  const std::uint32_t g = rig.topics.arm_stream.generation();
  rig.run();
  rig.run();
  EXPECT_EQ(rig.topics.arm_stream.generation(), g);
  EXPECT_EQ(rig.topics.servo.latest().state, ServoState::kIdle);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(ServoModule, StaleVisionHoldsWithZeroVelocityThenFaultsAndEndsTheStream) {
  ServoRig rig;
  rig.refine(true);
  rig.measure(Vec3(0.0, 0.02, 0.0));
  rig.run();
  ASSERT_TRUE(rig.topics.arm_stream.latest().active);
  ASSERT_GT(rig.topics.arm_stream.latest().qd_rad_s.norm(), 0.0);
  // No more measurements: after hold_age_s (0.2 s) the stream stays active with zero velocity.
  for (int k = 0; k < 60; ++k) rig.run();  // 0.24 s
  EXPECT_EQ(rig.topics.servo.latest().state, ServoState::kHolding);
  EXPECT_TRUE(rig.topics.arm_stream.latest().active);
  EXPECT_EQ(rig.topics.arm_stream.latest().qd_rad_s, JointVec::Zero());
  EXPECT_EQ(refine_feedback(rig.topics.servo.latest()).state, RefineState::kHolding);
  // After vision_timeout_s (1 s): fault, stream inactive.
  for (int k = 0; k < 200; ++k) rig.run();
  EXPECT_EQ(rig.topics.servo.latest().state, ServoState::kFault);
  EXPECT_EQ(rig.topics.servo.latest().fault, ServoFault::kVisionTimeout);
  EXPECT_FALSE(rig.topics.arm_stream.latest().active);
  EXPECT_EQ(refine_feedback(rig.topics.servo.latest()).state, RefineState::kFailed);
  EXPECT_TRUE(refine_feedback(rig.topics.servo.latest()).vision_lost);
}

TEST(ServoModule, ConvergesOnASmallErrorAndReportsIt) {
  ServoRig rig;
  rig.refine(true);
  for (int k = 0; k < 80; ++k) {
    if (k % 8 == 0) rig.measure(Vec3(0.0005, 0.0, 0.0));  // 0.5 mm, about 30 Hz
    rig.run();
  }
  EXPECT_EQ(rig.topics.servo.latest().state, ServoState::kConverged);
  EXPECT_EQ(refine_feedback(rig.topics.servo.latest()).state, RefineState::kConverged);
}

TEST(ServoModule, DisabledNeverStreams) {
  ServoRig rig(false);
  rig.refine(true);
  for (int k = 0; k < 10; ++k) {
    rig.measure(Vec3(0.01, 0.0, 0.0));
    rig.run();
  }
  EXPECT_EQ(rig.topics.arm_stream.generation(), 0u);
  EXPECT_EQ(rig.module.starts(), 0u);
}

TEST(ServoModule, RefusesABadConfig) {
  Topics topics;
  ServoModule m;
  ServoModuleConfig c;
  c.jacobian_damping = 0.0;
  EXPECT_EQ(m.configure(c, topics), Status::kInvalid);
  c = ServoModuleConfig{};
  c.servo.hold_age_s = 2.0;  // not below the vision timeout
  EXPECT_EQ(m.configure(c, topics), Status::kInvalid);
}

TEST(ServoModule, ParamsRefuseInconsistentServoTimesWithTheFieldNamed) {
  Params p;
  EXPECT_TRUE(validate(p).ok());
  EXPECT_FALSE(p.servo.enabled);  // off by default
  p.servo.hold_age_s = 1.5;       // not below servo.vision_timeout_s (1 s)
  ParamError e = validate(p);
  EXPECT_STREQ(e.field, "servo.hold_age_s");
  p = Params{};
  p.servo.max_measurement_age_s = 2.0;  // 500 ticks at 250 Hz: fine
  EXPECT_TRUE(validate(p).ok());
  p.arm.sync_rate_hz = 500.0;  // 1000 ticks: beyond the servo's odometry ring
  e = validate(p);
  EXPECT_STREQ(e.field, "servo.max_measurement_age_s");
  p = Params{};
  p.servo.gain_far = 0.0;
  EXPECT_STREQ(validate(p).field, "servo.gain_far");
}

}  // namespace
}  // namespace gk::fw
