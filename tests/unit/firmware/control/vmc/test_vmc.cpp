// Virtual model control: stacked Jacobian vs finite differences, J qdot reproduces the commanded RCP
// velocities away from singularities, limits, the hand joint PD, and the whole explorer tick
// (FK -> field -> VMC -> PD) in a kinematic closed loop. Under the allocation guard.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "firmware/control/vmc.hpp"
#include "tests/unit/firmware/control/potential_field/guard_fixture.hpp"

namespace gk::fw {
namespace {

class VmcTest : public pftest::Guarded {};

// A UR5 posture with the hand pointing down in front of the base, fingers bent (away from singularities).
JointVec arm_posture() {
  JointVec q;
  q << 0.3, -1.3, 1.6, -1.9, -1.57, 0.2;
  return q;
}
HandJointVec hand_posture() {
  HandJointVec q;
  q << 0.05, 0.5, 0.6, 0.5,  //
      0.0, 0.6, 0.5, 0.4,    //
      -0.05, 0.5, 0.6, 0.5,  //
      0.9, 0.5, 0.4, 0.5;    // thumb
  return q;
}

std::array<Vec3, kRcpCount> positions(const Vmc& vmc, const JointVec& qa, const HandJointVec& qh) {
  RcpKinematics k;
  vmc.kinematics(qa, qh, &k);
  return k.position;
}

TEST_F(VmcTest, StackedJacobianMatchesFiniteDifferences) {
  const Vmc vmc;
  RcpKinematics k;
  const JointVec qa = arm_posture();
  const HandJointVec qh = hand_posture();
  vmc.kinematics(qa, qh, &k);
  const double h = 1e-7;
  for (int j = 0; j < kVmcJoints; ++j) {
    JointVec ap = qa, am = qa;
    HandJointVec hp = qh, hm = qh;
    if (j < kNumJoints) {
      ap(j) += h;
      am(j) -= h;
    } else {
      hp(j - kNumJoints) += h;
      hm(j - kNumJoints) -= h;
    }
    const auto pp = positions(vmc, ap, hp), pm = positions(vmc, am, hm);
    for (int r = 0; r < kRcpCount; ++r) {
      const auto rs = static_cast<std::size_t>(r);
      const Vec3 fd = (pp[rs] - pm[rs]) / (2 * h);
      EXPECT_LT((k.jacobian.block<3, 1>(3 * r, j) - fd).norm(), 1e-6) << "rcp " << r << " joint " << j;
    }
  }
  // A finger's joints move only its own fingertip.
  const double cross = k.jacobian.block<3, 4>(0, kNumJoints + 4).norm();
  const double tcp_hand = k.jacobian.block<3, kHandJoints>(3 * kRcpTcp, kNumJoints).norm();
  EXPECT_EQ(cross, 0.0);
  EXPECT_EQ(tcp_hand, 0.0);
}

TEST_F(VmcTest, JointVelocitiesReproduceTheCommandedRcpVelocities) {
  const Vmc vmc;
  pftest::Lcg rng;
  const JointVec qa = arm_posture();
  const HandJointVec qh = hand_posture();
  RcpKinematics k;
  vmc.kinematics(qa, qh, &k);
  for (int trial = 0; trial < 10; ++trial) {
    VmcCommand cmd;
    for (int r = 0; r < kRcpCount; ++r) {
      const double s = r == kRcpTcp ? 0.01 : 0.02;
      cmd.rcp_velocity_m_s[static_cast<std::size_t>(r)] =
          Vec3(rng.uniform(-s, s), rng.uniform(-s, s), rng.uniform(-s, s));
    }
    const VmcSolution sol = vmc.solve(k, qa, qh, cmd, 0.003);
    ASSERT_EQ(sol.status, Status::kOk);
    EXPECT_EQ(sol.velocity_scale, 1.0);
    EXPECT_EQ(sol.locked_joints, 0);
    double vnorm = 0.0;
    for (const Vec3& v : cmd.rcp_velocity_m_s) vnorm += v.squaredNorm();
    EXPECT_LT(sol.residual_m_s, 0.01 * std::sqrt(vnorm)) << "trial " << trial;
    // Check against the kinematics itself: a small step along qdot moves the RCPs by v dt.
    const double dt = 1e-4;
    const auto p0 = positions(vmc, qa, qh);
    const auto p1 = positions(vmc, qa + sol.arm_qdot * dt, qh + sol.hand_qdot * dt);
    for (int r = 0; r < kRcpCount; ++r) {
      const auto rs = static_cast<std::size_t>(r);
      const Vec3 moved = (p1[rs] - p0[rs]) / dt;
      EXPECT_LT((moved - cmd.rcp_velocity_m_s[rs]).norm(), 0.02 * cmd.rcp_velocity_m_s[rs].norm() + 1e-5)
          << "trial " << trial << " rcp " << r;
    }
    // The palm orientation is held.
    const VmcJointVec qdot = (VmcJointVec() << sol.arm_qdot, sol.hand_qdot).finished();
    EXPECT_LT((k.jacobian.bottomRows<3>() * qdot).norm(), 1e-3);
  }
}

TEST_F(VmcTest, VelocityLimitsScaleTheSolutionAndLimitsLockJoints) {
  VmcConfig c;
  c.hand_velocity_limit_rad_s = 0.5;
  const Vmc vmc(c);
  RcpKinematics k;
  const JointVec qa = arm_posture();
  HandJointVec qh = hand_posture();
  vmc.kinematics(qa, qh, &k);
  VmcCommand cmd;
  cmd.rcp_velocity_m_s[1] = Vec3(0.5, 0.0, 0.0);  // far too fast for a finger
  VmcSolution sol = vmc.solve(k, qa, qh, cmd, 0.003);
  ASSERT_EQ(sol.status, Status::kOk);
  EXPECT_LT(sol.velocity_scale, 1.0);
  EXPECT_LE(sol.hand_qdot.cwiseAbs().maxCoeff(), 0.5 + 1e-12);
  EXPECT_LE(sol.arm_qdot.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  // Achieved velocity keeps the commanded direction.
  EXPECT_GT(sol.achieved_m_s[1].normalized().dot(Vec3::UnitX()), 0.95);

  // The scaling is per block: the saturating finger does not slow the TCP nor the other fingers.
  cmd.rcp_velocity_m_s[kRcpTcp] = Vec3(0.0, 0.0, -0.02);
  cmd.rcp_velocity_m_s[0] = Vec3(0.0, 0.0, -0.02);
  sol = vmc.solve(k, qa, qh, cmd, 0.003);
  ASSERT_EQ(sol.status, Status::kOk);
  EXPECT_LT(sol.velocity_scale, 1.0);
  EXPECT_LT((sol.achieved_m_s[kRcpTcp] - cmd.rcp_velocity_m_s[kRcpTcp]).norm(), 0.02 * 0.02);
  EXPECT_LT((sol.achieved_m_s[0] - cmd.rcp_velocity_m_s[0]).norm(), 0.05 * 0.02);
  cmd.rcp_velocity_m_s[kRcpTcp] = Vec3::Zero();
  cmd.rcp_velocity_m_s[0] = Vec3::Zero();

  // The middle finger's proximal joint at its upper limit: a flexing command may not push it further.
  qh(4 + 1) = vmc.hand().upper_limits()(4 + 1);
  vmc.kinematics(qa, qh, &k);
  const Vec3 flex = k.jacobian.block<3, 1>(3, kNumJoints + 5).normalized() * 0.02;
  cmd = VmcCommand{};
  cmd.rcp_velocity_m_s[1] = flex;
  sol = vmc.solve(k, qa, qh, cmd, 0.003);
  ASSERT_EQ(sol.status, Status::kOk);
  EXPECT_GE(sol.locked_joints, 1);
  EXPECT_LE(sol.hand_qdot(5), 1e-12);
  EXPECT_LE(sol.passes, kVmcMaxPasses);

  // Non-finite command: kInvalid and zero output.
  cmd.rcp_velocity_m_s[0] = Vec3(NAN, 0, 0);
  sol = vmc.solve(k, qa, qh, cmd, 0.003);
  EXPECT_EQ(sol.status, Status::kInvalid);
  EXPECT_EQ(sol.hand_qdot.norm(), 0.0);
}

TEST_F(VmcTest, HandPdTracksTheIntegratedReferenceWithinTheTorqueLimit) {
  const VmcConfig c;
  const HandKinematics hand;
  HandJointPd pd;
  const HandJointVec q = hand_posture();
  HandJointVec qdot_cmd = HandJointVec::Zero();
  qdot_cmd(1) = 1.0;
  HandJointVec tau = pd.step(c, hand, q, HandJointVec::Zero(), qdot_cmd, 0.003);
  EXPECT_NEAR(pd.reference()(1), q(1) + 0.003, 1e-12);
  EXPECT_NEAR(tau(1), c.kp_n_m_per_rad(1) * 0.003 + c.kd_n_m_s_per_rad(1) * 1.0, 1e-12);
  EXPECT_EQ(tau(0), 0.0);
  // The hand does not follow: the reference stops max_tracking_error ahead, the torque saturates.
  for (int i = 0; i < 1000; ++i) tau = pd.step(c, hand, q, HandJointVec::Zero(), qdot_cmd * 20.0, 0.003);
  EXPECT_NEAR(pd.reference()(1), q(1) + c.max_tracking_error_rad, 1e-12);
  EXPECT_NEAR(tau(1), c.torque_limit_n_m, 1e-12);
  // Non-finite measurement: zero torque, reference re-synced next time.
  HandJointVec bad = q;
  bad(3) = NAN;
  EXPECT_EQ(pd.step(c, hand, bad, HandJointVec::Zero(), qdot_cmd, 0.003).norm(), 0.0);
  (void)pd.step(c, hand, q, HandJointVec::Zero(), HandJointVec::Zero(), 0.003);
  EXPECT_EQ(pd.reference(), q);
}

class ControllerTest : public pftest::Guarded {
 protected:
  ControllerTest() : ctl(std::make_unique<PotentialFieldController>()) {}
  std::unique_ptr<PotentialFieldController> ctl;
};

TEST_F(ControllerTest, ExplorerTickDrivesTheFingertipsIntoTheBoxInAKinematicLoop) {
  PotentialFieldControllerConfig c;
  ASSERT_EQ(ctl->configure(c), Status::kOk);
  JointVec qa = arm_posture();
  HandJointVec qh = hand_posture();
  RcpKinematics k;
  ctl->vmc().kinematics(qa, qh, &k);
  // The exploration box 8 cm beyond the fingertips along the finger direction (palm z).
  const Vec3 finger_dir = k.palm.block<3, 1>(0, 2);
  Vec3 mean_tip = Vec3::Zero();
  for (int f = 0; f < kHandFingers; ++f) mean_tip += k.position[static_cast<std::size_t>(f)] / kHandFingers;
  ExplorationBox box;
  box.centre_m = mean_tip + 0.08 * finger_dir;
  box.size_m = Vec3(0.08, 0.08, 0.08);
  const FieldInitResult init = ctl->start(box);
  ASSERT_EQ(init.status, Status::kOk);

  auto mean_distance = [&](const std::array<Vec3, kRcpCount>& p) {
    double d = 0.0;
    for (int f = 0; f < kHandFingers; ++f)
      d += (p[static_cast<std::size_t>(f)] - box.centre_m).norm() / kHandFingers;
    return d;
  };
  const double d0 = mean_distance(k.position);
  PotentialFieldControllerInputs in;
  Tick t;
  t.period_ns = 3'000'000;
  PotentialFieldControllerOutputs out;
  for (int i = 0; i < 300; ++i) {
    in.arm_q = qa;
    in.hand_q = qh;
    out = ctl->step(t, in);
    ASSERT_EQ(out.status, Status::kOk) << "tick " << i;
    EXPECT_LE(out.hand_torque_n_m.cwiseAbs().maxCoeff(), c.vmc.torque_limit_n_m + 1e-12);
    EXPECT_TRUE(out.arm_q_target.allFinite());
    // Ideal joints: the commanded velocities happen.
    qa = out.arm_q_target;
    qh = qh + out.hand_qdot * t.dt_s();
    t.index++;
    t.now_ns += t.period_ns;
  }
  EXPECT_LT(mean_distance(out.rcp_position_m), d0 - 0.01);
  EXPECT_EQ(out.field.mode, FieldMode::kExplore);

  // A pad contact is mapped to the base frame and reported.
  in.arm_q = qa;
  in.hand_q = qh;
  in.tactile[2].contact = true;
  in.tactile[2].normal_force_n = 0.5;
  out = ctl->step(t, in);
  ASSERT_TRUE(out.contacts[2].valid);
  EXPECT_NEAR((out.contacts[2].point_m - out.rcp_position_m[2]).norm(), c.vmc.hand.fingertip_radius_m, 1e-9);
  EXPECT_EQ(ctl->field().contact_count(), 1u);
  // Too light a touch is not a contact.
  in.tactile[2].normal_force_n = 0.01;
  EXPECT_FALSE(ctl->step(t, in).contacts[2].valid);
  // Bad joint input: kInvalid, zero torque, arm target = the measured posture.
  in.hand_q(0) = NAN;
  out = ctl->step(t, in);
  EXPECT_EQ(out.status, Status::kInvalid);
  EXPECT_EQ(out.hand_torque_n_m.norm(), 0.0);
  EXPECT_EQ(out.arm_q_target, in.arm_q);
}

// Step options: velocity overrides without the field (no contact insertion), and the arm locked out.
TEST_F(ControllerTest, StepOptionsOverrideVelocitiesAndLockTheArm) {
  PotentialFieldControllerConfig c;
  ASSERT_EQ(ctl->configure(c), Status::kOk);
  PotentialFieldControllerInputs in;
  in.arm_q = arm_posture();
  in.hand_q = hand_posture();
  in.tactile[1].contact = true;
  in.tactile[1].normal_force_n = 0.5;
  Tick t;
  t.period_ns = 3'000'000;
  ControllerStepOptions o;
  o.run_field = false;
  for (bool& b : o.override_velocity) b = true;
  o.velocity_m_s[kRcpTcp] = Vec3(0.0, 0.0, 0.02);  // everything moves up with the TCP
  for (int f = 0; f < kHandFingers; ++f) o.velocity_m_s[static_cast<std::size_t>(f)] = Vec3(0.0, 0.0, 0.02);
  PotentialFieldControllerOutputs out = ctl->step(t, in, o);
  ASSERT_EQ(out.status, Status::kOk);
  EXPECT_TRUE(out.contacts[1].valid);           // still estimated for the stream
  EXPECT_EQ(ctl->field().contact_count(), 0u);  // but the field did not run
  EXPECT_GT(out.arm_qdot.norm(), 1e-3);         // the arm carries the TCP
  EXPECT_NEAR(out.vmc.achieved_m_s[kRcpTcp].z(), 0.02, 2e-3);
  o.arm_locked = true;
  out = ctl->step(t, in, o);
  ASSERT_EQ(out.status, Status::kOk);
  EXPECT_EQ(out.arm_qdot.norm(), 0.0);
  EXPECT_NEAR(out.vmc.achieved_m_s[kRcpTcp].norm(), 0.0, 1e-12);  // the hand cannot move the TCP
}

}  // namespace
}  // namespace gk::fw
