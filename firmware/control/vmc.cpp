#include "firmware/control/vmc.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace gk::fw {
namespace {

Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

}  // namespace

ArmKinematicsConfig VmcConfig::default_arm() {
  ArmKinematicsConfig c = ArmKinematicsConfig::ur5();
  c.tool = allegro_flange_to_tcp();
  return c;
}

Vmc::Vmc() {
  (void)configure(VmcConfig{});
}

Vmc::Vmc(const VmcConfig& config) {
  if (configure(config) != Status::kOk) (void)configure(VmcConfig{});
}

Status Vmc::configure(const VmcConfig& c) {
  ArmKinematics arm;
  HandKinematics hand;
  if (arm.configure(c.arm) != Status::kOk || hand.configure(c.hand) != Status::kOk) return Status::kInvalid;
  bool good = c.arm_q_min.allFinite() && c.arm_q_max.allFinite() &&
              (c.arm_q_min.array() <= c.arm_q_max.array()).all() && c.arm_velocity_limit_rad_s.allFinite() &&
              (c.arm_velocity_limit_rad_s.array() > 0.0).all() &&
              std::isfinite(c.hand_velocity_limit_rad_s) && c.hand_velocity_limit_rad_s > 0.0 &&
              finite_nonneg(c.damping) && std::isfinite(c.arm_weight) && c.arm_weight > 0.0 &&
              std::isfinite(c.hand_weight) && c.hand_weight > 0.0 && finite_nonneg(c.orientation_weight) &&
              finite_nonneg(c.limit_margin_rad) && c.kp_n_m_per_rad.allFinite() &&
              (c.kp_n_m_per_rad.array() >= 0.0).all() && c.kd_n_m_s_per_rad.allFinite() &&
              (c.kd_n_m_s_per_rad.array() >= 0.0).all() && std::isfinite(c.torque_limit_n_m) &&
              c.torque_limit_n_m > 0.0 && finite_nonneg(c.max_tracking_error_rad);
  if (!good) return Status::kInvalid;
  config_ = c;
  arm_ = arm;
  hand_ = hand;
  return Status::kOk;
}

void Vmc::kinematics(const JointVec& q_arm, const HandJointVec& q_hand, RcpKinematics* out) const {
  Mat6 ja;
  arm_.forward_and_jacobian(q_arm, &out->tcp, &ja);
  out->palm = out->tcp * config_.hand.tcp_to_palm;
  const Mat3 R = out->palm.block<3, 3>(0, 0);
  const Vec3 p_tcp = out->tcp.block<3, 1>(0, 3);
  const Eigen::Matrix<double, 3, kNumJoints> jv = ja.topRows<3>();
  const Eigen::Matrix<double, 3, kNumJoints> jw = ja.bottomRows<3>();
  out->jacobian.setZero();
  for (int f = 0; f < kHandFingers; ++f) {
    const auto fs = static_cast<std::size_t>(f);
    const FingertipKinematics tk =
        hand_.fingertip(f, q_hand.segment<kHandJointsPerFinger>(kHandJointsPerFinger * f));
    out->tip[fs] = out->palm * tk.frame;
    const Vec3 p = out->tip[fs].block<3, 1>(0, 3);
    out->position[fs] = p;
    out->jacobian.block<3, kNumJoints>(3 * f, 0) = jv - skew(p - p_tcp) * jw;
    out->jacobian.block<3, kHandJointsPerFinger>(3 * f, kNumJoints + kHandJointsPerFinger * f) =
        R * tk.jacobian;
  }
  out->position[kRcpTcp] = p_tcp;
  out->jacobian.block<3, kNumJoints>(3 * kRcpTcp, 0) = jv;
  out->jacobian.block<3, kNumJoints>(3 * kRcpCount, 0) = jw;
}

VmcSolution Vmc::solve(const RcpKinematics& k, const JointVec& q_arm, const HandJointVec& q_hand,
                       const VmcCommand& command, double dt_s) const {
  VmcSolution sol;
  bool finite = q_arm.allFinite() && q_hand.allFinite() && k.jacobian.allFinite() &&
                command.palm_angular_velocity_rad_s.allFinite() && std::isfinite(dt_s);
  for (const Vec3& v : command.rcp_velocity_m_s) finite = finite && v.allFinite();
  if (!finite) return sol;

  const double wo = config_.orientation_weight;
  VmcTaskVec v;
  for (int r = 0; r < kRcpCount; ++r)
    v.segment<3>(3 * r) = command.rcp_velocity_m_s[static_cast<std::size_t>(r)];
  v.segment<3>(3 * kRcpCount) = wo * command.palm_angular_velocity_rad_s;
  VmcJacobian J = k.jacobian;
  J.bottomRows<3>() *= wo;

  VmcJointVec q;
  q << q_arm, q_hand;
  VmcJointVec lo, hi, vlim;
  lo << config_.arm_q_min, hand_.lower_limits();
  hi << config_.arm_q_max, hand_.upper_limits();
  vlim << config_.arm_velocity_limit_rad_s, HandJointVec::Constant(config_.hand_velocity_limit_rad_s);
  VmcJointVec w;
  w << JointVec::Constant(command.arm_locked ? 0.0 : config_.arm_weight),
      HandJointVec::Constant(config_.hand_weight);
  const double dt = dt_s > 0.0 ? dt_s : 0.0;
  const double lambda2 = config_.damping * config_.damping;

  VmcJointVec qdot = VmcJointVec::Zero();
  for (int pass = 0; pass < kVmcMaxPasses; ++pass) {
    const VmcJacobian JW = J * w.asDiagonal();
    Eigen::Matrix<double, kVmcRows, kVmcRows> A = JW * J.transpose();
    A.diagonal().array() += lambda2 > 0.0 ? lambda2 : 1e-12;
    const VmcTaskVec y = A.ldlt().solve(v);
    qdot = JW.transpose() * y;
    sol.passes = static_cast<std::uint8_t>(pass + 1);
    // Lock joints that would leave their limits (or sit in the margin and move outwards).
    bool locked_any = false;
    for (int j = 0; j < kVmcJoints; ++j) {
      if (w(j) == 0.0) continue;
      const double next = q(j) + qdot(j) * dt;
      const bool out_low = qdot(j) < 0.0 && (next < lo(j) || q(j) <= lo(j) + config_.limit_margin_rad);
      const bool out_high = qdot(j) > 0.0 && (next > hi(j) || q(j) >= hi(j) - config_.limit_margin_rad);
      if (out_low || out_high) {
        w(j) = 0.0;
        locked_any = true;
      }
    }
    if (!locked_any) break;
    if (pass + 1 == kVmcMaxPasses) {  // out of passes: drop the remaining outward motion
      for (int j = 0; j < kVmcJoints; ++j)
        if (w(j) == 0.0) qdot(j) = 0.0;
    }
  }
  int locked = 0;
  for (int j = 0; j < kVmcJoints; ++j) locked += w(j) == 0.0 ? 1 : 0;
  sol.locked_joints = static_cast<std::uint8_t>(locked);

  // Velocity limits per block (the arm, each finger): a saturating finger slows only itself.
  double min_scale = 1.0;
  for (int b = 0; b <= kHandFingers; ++b) {
    const int j0 = b == 0 ? 0 : kNumJoints + kHandJointsPerFinger * (b - 1);
    const int n = b == 0 ? kNumJoints : kHandJointsPerFinger;
    double scale = 1.0;
    for (int j = j0; j < j0 + n; ++j) {
      const double a = std::abs(qdot(j));
      if (a > vlim(j)) scale = std::fmin(scale, vlim(j) / a);
    }
    qdot.segment(j0, n) *= scale;
    min_scale = std::fmin(min_scale, scale);
  }
  sol.velocity_scale = min_scale;

  const VmcTaskVec achieved = k.jacobian * qdot;
  double res2 = 0.0;
  for (int r = 0; r < kRcpCount; ++r) {
    sol.achieved_m_s[static_cast<std::size_t>(r)] = achieved.segment<3>(3 * r);
    res2 += (achieved.segment<3>(3 * r) - v.segment<3>(3 * r)).squaredNorm();
  }
  sol.residual_m_s = std::sqrt(res2);
  sol.arm_qdot = qdot.head<kNumJoints>();
  sol.hand_qdot = qdot.tail<kHandJoints>();
  sol.status = qdot.allFinite() ? Status::kOk : Status::kInvalid;
  if (sol.status != Status::kOk) {
    sol.arm_qdot.setZero();
    sol.hand_qdot.setZero();
  }
  return sol;
}

HandJointVec HandJointPd::step(const VmcConfig& c, const HandKinematics& hand, const HandJointVec& q,
                               const HandJointVec& qdot, const HandJointVec& qdot_cmd, double dt_s) {
  if (!q.allFinite() || !qdot.allFinite() || !qdot_cmd.allFinite()) {
    initialised_ = false;
    return HandJointVec::Zero();
  }
  if (!initialised_) {
    q_ref_ = q;
    initialised_ = true;
  }
  const double dt = std::isfinite(dt_s) && dt_s > 0.0 ? dt_s : 0.0;
  const HandJointVec e = HandJointVec::Constant(c.max_tracking_error_rad);
  q_ref_ += qdot_cmd * dt;
  q_ref_ = q_ref_.cwiseMax(q - e).cwiseMin(q + e);
  q_ref_ = hand.clamp_to_limits(q_ref_);
  HandJointVec tau =
      c.kp_n_m_per_rad.cwiseProduct(q_ref_ - q) + c.kd_n_m_s_per_rad.cwiseProduct(qdot_cmd - qdot);
  return tau.cwiseMax(-c.torque_limit_n_m).cwiseMin(c.torque_limit_n_m);
}

Status PotentialFieldController::configure(const PotentialFieldControllerConfig& c) {
  if (!std::isfinite(c.min_contact_force_n) || c.min_contact_force_n < 0.0) return Status::kInvalid;
  Vmc probe;
  if (probe.configure(c.vmc) != Status::kOk) return Status::kInvalid;
  if (field_.configure(c.field) != Status::kOk) return Status::kInvalid;
  (void)vmc_.configure(c.vmc);
  config_ = c;
  pd_.reset();
  return Status::kOk;
}

FieldInitResult PotentialFieldController::start(const ExplorationBox& box) {
  pd_.reset();
  return field_.init_from_box(box);
}

PotentialFieldControllerOutputs PotentialFieldController::step(const Tick& tick,
                                                               const PotentialFieldControllerInputs& in) {
  return step(tick, in, ControllerStepOptions{});
}

PotentialFieldControllerOutputs PotentialFieldController::step(const Tick& tick,
                                                               const PotentialFieldControllerInputs& in,
                                                               const ControllerStepOptions& options) {
  PotentialFieldControllerOutputs out;
  out.arm_q_target = in.arm_q;
  const double dt = tick.period_ns > 0 ? tick.dt_s() : 0.0;
  if (!in.arm_q.allFinite() || !in.hand_q.allFinite() || !in.hand_qdot.allFinite()) {
    out.status = Status::kInvalid;
    pd_.reset();
    return out;
  }
  vmc_.kinematics(in.arm_q, in.hand_q, &kin_);
  out.rcp_position_m = kin_.position;
  out.palm = kin_.palm;

  PotentialFieldInputs fin;
  for (int k = 0; k < kRcpCount; ++k)
    fin.rcp[static_cast<std::size_t>(k)].position_m = kin_.position[static_cast<std::size_t>(k)];
  for (int f = 0; f < kHandFingers; ++f) {
    const auto fs = static_cast<std::size_t>(f);
    const FingertipTactile& t = in.tactile[fs];
    if (!t.usable) continue;  // no information: treated as no contact
    if (!t.contact || !(t.normal_force_n >= config_.min_contact_force_n) || !std::isfinite(t.u_m) ||
        !std::isfinite(t.v_m)) {
      continue;
    }
    const PadContact pc = vmc_.hand().pad_contact(kin_.tip[fs], t.u_m, t.v_m);
    RcpInput& r = fin.rcp[fs];
    r.contact = true;
    r.contact_point_m = pc.point;
    r.contact_normal = pc.normal;
    ContactEstimate& ce = out.contacts[fs];
    ce.valid = true;
    ce.point_m = pc.point;
    ce.normal = pc.normal;
    ce.normal_force_n = t.normal_force_n;
  }
  if (options.run_field) out.field = field_.step(tick, fin);

  VmcCommand cmd;
  cmd.rcp_velocity_m_s = out.field.velocity_m_s;
  for (std::size_t k = 0; k < static_cast<std::size_t>(kRcpCount); ++k) {
    if (options.override_velocity[k]) cmd.rcp_velocity_m_s[k] = options.velocity_m_s[k];
  }
  cmd.arm_locked = options.arm_locked;
  cmd.palm_angular_velocity_rad_s = options.palm_angular_velocity_rad_s;
  out.vmc = vmc_.solve(kin_, in.arm_q, in.hand_q, cmd, dt);
  out.arm_qdot = out.vmc.arm_qdot;
  out.hand_qdot = out.vmc.hand_qdot;
  if (options.override_hand_qdot && options.hand_qdot.allFinite()) out.hand_qdot = options.hand_qdot;
  out.arm_q_target = in.arm_q + out.arm_qdot * dt;
  out.hand_torque_n_m = pd_.step(config_.vmc, vmc_.hand(), in.hand_q, in.hand_qdot, out.hand_qdot, dt);
  out.hand_q_ref = pd_.reference();
  out.status = out.vmc.status;
  return out;
}

}  // namespace gk::fw
