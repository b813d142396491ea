// Visual servo on a kinematic closed loop with an injected arm calibration error: the "measured" hand pose
// comes from the true kinematics (seen through a slightly wrong camera frame), the commanded twist is turned
// into joint motion with the wrong nominal model. Under the allocation guard.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/control/ik_dls.hpp"
#include "firmware/control/visual_servo.hpp"
#include "tests/unit/firmware/control/guarded_test.hpp"

namespace gk::fw {
namespace {

class VisualServoTest : public testing::GuardedTest {};

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr DurationNs kPeriodNs = ms(1);             // 1 kHz arm loop
constexpr DurationNs kVisionPeriodNs = 33'333'333;  // 30 Hz camera

struct Lcg {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) / 9007199254740992.0;
  }
  double gauss(double sigma) {  // sum of 4 uniforms, unit variance scaled
    double a = 0.0;
    for (int i = 0; i < 4; ++i) a += uniform(-1.0, 1.0);
    return a * sigma * std::sqrt(3.0 / 4.0);
  }
};

ArmKinematicsConfig true_model() {
  ArmKinematicsConfig c = ArmKinematicsConfig::ur5();
  const double offsets[kNumJoints] = {0.6 * kDeg,  -0.5 * kDeg, 0.7 * kDeg,
                                      -0.4 * kDeg, 0.5 * kDeg,  0.3 * kDeg};
  for (int i = 0; i < kNumJoints; ++i) c.dh[static_cast<std::size_t>(i)].theta_offset_rad = offsets[i];
  c.dh[1].a_m -= 0.006;
  c.dh[2].a_m += 0.005;
  c.dh[3].d_m += 0.003;
  return c;
}

Pose grasp_pose() {
  Pose p;
  p.position = Vec3(0.45, 0.15, 0.12);
  p.orientation = Quat(Eigen::AngleAxis<double>(kPi, Vec3::UnitX()));  // tool pointing down
  return p;
}

Pose offset(const Pose& p, const Vec3& dp, const Vec3& rotvec) {
  Pose o;
  o.position = p.position + dp;
  o.orientation =
      (Quat(Eigen::AngleAxis<double>(rotvec.norm(), rotvec.normalized())) * p.orientation).normalized();
  return o;
}

// Camera frame slightly wrong (extrinsic error): every measured pose is mapped through it.
Pose through_camera(const Pose& p) {
  const Quat r(Eigen::AngleAxis<double>(1.0 * kDeg, Vec3(0.3, -0.5, 0.8).normalized()));
  Pose o;
  o.position = r * p.position + Vec3(0.01, -0.008, 0.005);
  o.orientation = (r * p.orientation).normalized();
  return o;
}

struct LoopOptions {
  double drop_fraction = 0.0;
  DurationNs latency_ns = ms(5);
  double duration_s = 3.0;
  double stop_vision_after_s = 1e9;  // no measurements after this time
  double noise_m = 0.0003;
  double noise_rad = 0.1 * kDeg;
};

struct LoopResult {
  bool converged = false;
  double converge_s = 0.0;
  double final_position_error_m = 0.0;  // true TCP vs true grasp pose
  double final_angle_error_rad = 0.0;
  double open_loop_error_m = 0.0;  // nominal IK to the grasp pose, true FK error
  double start_error_m = 0.0;
  double max_speed_m_s = 0.0;
  std::uint32_t accepted = 0;
  std::uint32_t rejected = 0;
};

class KinematicLoop {
 public:
  KinematicLoop() : truth_(true_model()) {}

  LoopResult run(VisualServo& servo, const LoopOptions& opt) {
    LoopResult r;
    const Pose grasp = grasp_pose();
    IkConfig ikc;
    ikc.restarts = 2;
    const IkDls ik(ikc);
    JointVec seed;
    seed << 0.3, -1.4, 1.7, -1.9, -1.57, 0.2;
    const IkResult open_loop = ik.solve(grasp, seed);
    EXPECT_EQ(open_loop.status, Status::kOk);
    r.open_loop_error_m = (truth_.forward_pose(open_loop.q).position - grasp.position).norm();
    // Start from the nominal IK of a pre-grasp 4 cm away and 8 deg off.
    const IkResult pre = ik.solve(offset(grasp, Vec3(0.03, -0.02, 0.02), Vec3(0.0, 0.08, 0.1)), open_loop.q);
    EXPECT_EQ(pre.status, Status::kOk);
    q_ = pre.q;
    r.start_error_m = (truth_.forward_pose(q_).position - grasp.position).norm();

    Lcg rng;
    const ArmKinematics& nominal = ik.kinematics();
    const int ticks = static_cast<int>(opt.duration_s / to_seconds(kPeriodNs));
    servo.start(0);
    TimeNs next_capture = 0;
    for (int k = 0; k < ticks; ++k) {
      const TimeNs now = static_cast<TimeNs>(k) * kPeriodNs;
      history_[static_cast<std::size_t>(k) % history_.size()] = truth_.forward_pose(q_);
      VisualServoInput in;
      // A capture taken at next_capture is delivered once latency_ns has passed.
      if (now >= next_capture + opt.latency_ns && to_seconds(next_capture) < opt.stop_vision_after_s) {
        const int cap_k = static_cast<int>(next_capture / kPeriodNs);
        if (rng.uniform(0.0, 1.0) >= opt.drop_fraction) {
          const Pose hand_true = history_[static_cast<std::size_t>(cap_k) % history_.size()];
          in.has_measurement = true;
          in.measurement.capture_time_ns = static_cast<TimeNs>(cap_k) * kPeriodNs;
          in.measurement.hand = noisy(through_camera(hand_true), rng, opt);
          in.measurement.target = noisy(through_camera(grasp), rng, opt);
          in.measurement.quality = 0.9;
        }
        next_capture += kVisionPeriodNs;
      }
      in.tcp_nominal = nominal.forward_pose(q_);
      const Tick tick{now, kPeriodNs, static_cast<std::uint64_t>(k)};
      const VisualServoOutput& out = servo.step(tick, in);
      if (out.state == ServoState::kConverged && !r.converged) {
        r.converged = true;
        r.converge_s = to_seconds(now);
      }
      // The arm follows the twist through the nominal Jacobian (damped least squares).
      Vec6 twist;
      twist << out.linear_m_s, out.angular_rad_s;
      const Mat6 j = nominal.jacobian(q_);
      const Mat6 jjt = j * j.transpose() + 1e-6 * Mat6::Identity();
      const JointVec dq = j.transpose() * jjt.ldlt().solve(twist);
      const Pose before = truth_.forward_pose(q_);
      q_ += dq * to_seconds(kPeriodNs);
      const double speed =
          (truth_.forward_pose(q_).position - before.position).norm() / to_seconds(kPeriodNs);
      if (speed > r.max_speed_m_s) r.max_speed_m_s = speed;
    }
    const Pose final_true = truth_.forward_pose(q_);
    r.final_position_error_m = (final_true.position - grasp.position).norm();
    r.final_angle_error_rad = orientation_distance(final_true.orientation, grasp.orientation);
    r.accepted = servo.output().accepted;
    r.rejected = servo.output().rejected;
    return r;
  }

  const JointVec& q() const { return q_; }

 private:
  static Pose noisy(const Pose& p, Lcg& rng, const LoopOptions& opt) {
    const Vec3 dp(rng.gauss(opt.noise_m), rng.gauss(opt.noise_m), rng.gauss(opt.noise_m));
    const Vec3 dr(rng.gauss(opt.noise_rad), rng.gauss(opt.noise_rad), rng.gauss(opt.noise_rad));
    return dr.norm() > 0.0 ? offset(p, dp, dr) : offset(p, dp, Vec3(1e-15, 0, 0));
  }

  ArmKinematics truth_;
  JointVec q_ = JointVec::Zero();
  std::array<Pose, 256> history_{};  // true TCP pose per tick (ring)
};

TEST_F(VisualServoTest, ConfigureRejectsBadValues) {
  VisualServo servo;
  VisualServoConfig c;
  c.hold_age_s = 2.0;  // must be below vision_timeout_s
  EXPECT_EQ(servo.configure(c), Status::kInvalid);
  c = VisualServoConfig{};
  c.max_linear_m_s = std::nan("");
  EXPECT_EQ(servo.configure(c), Status::kInvalid);
  c = VisualServoConfig{};
  c.converge_ticks = 0;
  EXPECT_EQ(servo.configure(c), Status::kInvalid);
  EXPECT_EQ(servo.configure(VisualServoConfig{}), Status::kOk);
}

TEST_F(VisualServoTest, AdaptiveGainIsHighFarAndGentleNearTheGoal) {
  const VisualServoConfig c;
  EXPECT_NEAR(adaptive_gain(c, 0.0), c.gain_at_goal, 1e-12);
  EXPECT_NEAR(adaptive_gain(c, 10.0), c.gain_far, 1e-9);
  EXPECT_LT(adaptive_gain(c, 0.003), adaptive_gain(c, 0.03));
  // Slope at zero is gain_slope (towards the far gain).
  EXPECT_NEAR((adaptive_gain(c, 1e-7) - adaptive_gain(c, 0.0)) / 1e-7, c.gain_slope, 1e-3);
}

TEST_F(VisualServoTest, SaturatesLinearAndAngularVelocity) {
  VisualServoConfig c;
  c.max_linear_m_s = 0.05;
  c.max_angular_rad_s = 0.2;
  VisualServo servo(c);
  servo.start(0);
  VisualServoInput in;
  in.has_measurement = true;
  in.measurement.capture_time_ns = 0;
  in.measurement.quality = 1.0;
  in.measurement.target = offset(Pose{}, Vec3(0.3, 0.4, 0.0), Vec3(0.0, 0.0, 1.0));
  const VisualServoOutput& out = servo.step(Tick{0, kPeriodNs, 0}, in);
  EXPECT_EQ(out.state, ServoState::kRunning);
  EXPECT_NEAR(out.linear_m_s.norm(), 0.05, 1e-12);
  EXPECT_NEAR(out.angular_rad_s.norm(), 0.2, 1e-12);
  EXPECT_NEAR(out.linear_m_s.x() / out.linear_m_s.y(), 0.75, 1e-9);  // direction kept
  EXPECT_NEAR(out.tcp_target.position.norm(), 0.05 * 1e-3, 1e-12);
}

TEST_F(VisualServoTest, CalibrationErrorCorrectedWithin3s) {
  VisualServo servo;
  KinematicLoop loop;
  const LoopResult r = loop.run(servo, LoopOptions{});
  EXPECT_GT(r.open_loop_error_m, 0.005);  // the injected error is real: open loop misses by more than 5 mm
  EXPECT_GT(r.start_error_m, 0.03);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.converge_s, 3.0);
  EXPECT_LE(r.final_position_error_m, 0.003);
  EXPECT_LE(r.final_angle_error_rad, 2.0 * kDeg);
  EXPECT_LE(r.max_speed_m_s, 0.10 * 1.1);  // saturation (plus model error)
  std::printf(
      "open_loop_error_m=%.4f start_error_m=%.4f servo_error_m=%.4f servo_error_rad=%.4f converge_s=%.3f\n",
      r.open_loop_error_m, r.start_error_m, r.final_position_error_m, r.final_angle_error_rad, r.converge_s);
}

TEST_F(VisualServoTest, SurvivesDroppedMeasurementsAndLatency) {
  VisualServo servo;
  KinematicLoop loop;
  LoopOptions opt;
  opt.drop_fraction = 0.10;
  opt.latency_ns = ms(50);
  const LoopResult r = loop.run(servo, opt);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.converge_s, 3.0);
  EXPECT_LE(r.final_position_error_m, 0.003);
  EXPECT_LE(r.final_angle_error_rad, 2.0 * kDeg);
  EXPECT_GT(r.accepted, 30u);
  std::printf(
      "latency 50 ms, 10%% dropped: servo_error_m=%.4f servo_error_rad=%.4f converge_s=%.3f accepted=%u\n",
      r.final_position_error_m, r.final_angle_error_rad, r.converge_s, r.accepted);
}

TEST_F(VisualServoTest, StaleVisionHoldsThenFaults) {
  VisualServoConfig c;
  c.converge_position_m = 1e-6;  // keep it running
  VisualServo servo(c);
  KinematicLoop loop;
  LoopOptions opt;
  opt.stop_vision_after_s = 0.3;
  opt.duration_s = 0.3 + c.hold_age_s + 0.05;
  (void)loop.run(servo, opt);
  EXPECT_EQ(servo.output().state, ServoState::kHolding);
  EXPECT_EQ(servo.output().linear_m_s.norm(), 0.0);
  EXPECT_EQ(servo.output().angular_rad_s.norm(), 0.0);
  // Keep stepping without measurements: no motion, then the timeout fault.
  VisualServoInput in;
  TimeNs now = from_seconds(opt.duration_s);
  bool faulted = false;
  double fault_age = 0.0;
  for (int k = 0; k < 2000 && !faulted; ++k, now += kPeriodNs) {
    const VisualServoOutput& out = servo.step(Tick{now, kPeriodNs, 0}, in);
    EXPECT_EQ(out.linear_m_s.norm(), 0.0);
    if (out.state == ServoState::kFault) {
      faulted = true;
      fault_age = out.measurement_age_s;
      EXPECT_EQ(out.fault, ServoFault::kVisionTimeout);
    } else {
      EXPECT_EQ(out.state, ServoState::kHolding);
    }
  }
  EXPECT_TRUE(faulted);
  EXPECT_NEAR(fault_age, c.vision_timeout_s, 0.002 + 1.0 / 30.0 + 0.005);
  // Latched: a fresh measurement does not restart motion.
  in.has_measurement = true;
  in.measurement.capture_time_ns = now;
  in.measurement.quality = 1.0;
  in.measurement.target.position = Vec3(0.1, 0, 0);
  EXPECT_EQ(servo.step(Tick{now, kPeriodNs, 0}, in).state, ServoState::kFault);
  EXPECT_EQ(servo.output().linear_m_s.norm(), 0.0);
}

TEST_F(VisualServoTest, RejectsOldFutureLowQualityAndInvalidMeasurements) {
  VisualServo servo;
  servo.start(0);
  const TimeNs now = ms(400);
  for (int k = 0; k <= 400; ++k) (void)servo.step(Tick{ms(k), kPeriodNs, 0}, VisualServoInput{});
  VisualServoInput in;
  in.has_measurement = true;
  in.measurement.quality = 1.0;
  in.measurement.target.position = Vec3(0.01, 0, 0);
  in.measurement.capture_time_ns = now - ms(300);  // older than max_measurement_age_s
  (void)servo.step(Tick{now + ms(1), kPeriodNs, 0}, in);
  in.measurement.capture_time_ns = now + ms(50);  // future
  (void)servo.step(Tick{now + ms(2), kPeriodNs, 0}, in);
  in.measurement.capture_time_ns = now;
  in.measurement.quality = 0.05;  // poor
  (void)servo.step(Tick{now + ms(3), kPeriodNs, 0}, in);
  in.measurement.quality = 1.0;
  in.measurement.hand.orientation = Quat(2.0, 0.0, 0.0, 0.0);  // not unit
  (void)servo.step(Tick{now + ms(4), kPeriodNs, 0}, in);
  EXPECT_EQ(servo.output().rejected, 4u);
  EXPECT_EQ(servo.output().accepted, 0u);
  EXPECT_FALSE(servo.output().have_measurement);
  in.measurement.hand = Pose{};
  (void)servo.step(Tick{now + ms(5), kPeriodNs, 0}, in);
  EXPECT_EQ(servo.output().accepted, 1u);
  EXPECT_EQ(servo.output().state, ServoState::kRunning);
  EXPECT_GT(servo.output().linear_m_s.x(), 0.0);
  // The same capture again is not newer: rejected.
  (void)servo.step(Tick{now + ms(6), kPeriodNs, 0}, in);
  EXPECT_EQ(servo.output().rejected, 5u);
}

TEST_F(VisualServoTest, ExtrapolatesTheErrorByCommandedMotionSinceCapture) {
  VisualServoConfig c;
  c.gain_at_goal = c.gain_far = 1.0;
  VisualServo servo(c);
  servo.start(0);
  VisualServoInput none;
  // Measurement captured at t=0 (error 5 cm in x), delivered at 40 ms.
  for (int k = 0; k < 40; ++k) (void)servo.step(Tick{ms(k), kPeriodNs, 0}, none);
  VisualServoInput in;
  in.has_measurement = true;
  in.measurement.quality = 1.0;
  in.measurement.capture_time_ns = ms(40);
  in.measurement.target.position = Vec3(0.05, 0, 0);
  (void)servo.step(Tick{ms(40), kPeriodNs, 0}, in);
  double commanded = 0.0;
  for (int k = 41; k < 100; ++k) {
    commanded += servo.output().linear_m_s.x() * 1e-3;
    (void)servo.step(Tick{ms(k), kPeriodNs, 0}, none);
  }
  EXPECT_NEAR(servo.output().error_position_m.x(), 0.05 - commanded, 1e-9);
  EXPECT_LT(servo.output().error_position_m.x(), 0.05 * std::exp(-0.058) + 1e-4);
}

}  // namespace
}  // namespace gk::fw
