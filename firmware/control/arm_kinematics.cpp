#include "firmware/control/arm_kinematics.hpp"

#include <cmath>

#include "hal/base/units.hpp"

namespace gk::fw {
namespace {

bool is_rigid(const Mat4& t) {
  if (!t.allFinite()) return false;
  const Mat3 r = t.topLeftCorner<3, 3>();
  if (!(r * r.transpose()).isApprox(Mat3::Identity(), 1e-6)) return false;
  if (r.determinant() < 0.0) return false;
  return std::abs(t(3, 0)) + std::abs(t(3, 1)) + std::abs(t(3, 2)) + std::abs(t(3, 3) - 1.0) < 1e-9;
}

}  // namespace

ArmKinematicsConfig ArmKinematicsConfig::ur5() {
  constexpr double kHalfPi = units::kPi / 2.0;
  ArmKinematicsConfig c;
  c.dh[0] = {0.089159, 0.0, kHalfPi, 0.0};
  c.dh[1] = {0.0, -0.425, 0.0, 0.0};
  c.dh[2] = {0.0, -0.39225, 0.0, 0.0};
  c.dh[3] = {0.10915, 0.0, kHalfPi, 0.0};
  c.dh[4] = {0.09465, 0.0, -kHalfPi, 0.0};
  c.dh[5] = {0.0823, 0.0, 0.0, 0.0};
  return c;
}

Mat4 dh_transform(const DhJoint& j, double q) {
  const double theta = q + j.theta_offset_rad;
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(j.alpha_rad), sa = std::sin(j.alpha_rad);
  Mat4 t;
  t << ct, -st * ca, st * sa, j.a_m * ct,  //
      st, ct * ca, -ct * sa, j.a_m * st,   //
      0.0, sa, ca, j.d_m,                  //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

ArmKinematics::ArmKinematics() : config_(ArmKinematicsConfig::ur5()) {}

ArmKinematics::ArmKinematics(const ArmKinematicsConfig& config) : config_(ArmKinematicsConfig::ur5()) {
  (void)configure(config);
}

Status ArmKinematics::configure(const ArmKinematicsConfig& config) {
  for (const DhJoint& j : config.dh) {
    if (!std::isfinite(j.d_m) || !std::isfinite(j.a_m) || !std::isfinite(j.alpha_rad) ||
        !std::isfinite(j.theta_offset_rad)) {
      return Status::kInvalid;
    }
  }
  if (!is_rigid(config.base) || !is_rigid(config.tool)) return Status::kInvalid;
  config_ = config;
  return Status::kOk;
}

void ArmKinematics::frames(const JointVec& q, std::array<Mat4, kNumJoints + 1>* out, Mat4* tcp) const {
  std::array<Mat4, kNumJoints + 1>& f = *out;
  f[0] = config_.base;
  for (int i = 0; i < kNumJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    f[k + 1] = f[k] * dh_transform(config_.dh[k], q(i));
  }
  if (tcp != nullptr) *tcp = f[kNumJoints] * config_.tool;
}

Mat4 ArmKinematics::forward(const JointVec& q) const {
  Mat4 t = config_.base;
  for (int i = 0; i < kNumJoints; ++i) t = t * dh_transform(config_.dh[static_cast<std::size_t>(i)], q(i));
  return t * config_.tool;
}

void ArmKinematics::forward_and_jacobian(const JointVec& q, Mat4* tcp, Mat6* jacobian) const {
  std::array<Mat4, kNumJoints + 1> f;
  Mat4 t;
  frames(q, &f, &t);
  const Vec3 p = t.topRightCorner<3, 1>();
  for (int i = 0; i < kNumJoints; ++i) {
    const Mat4& fi = f[static_cast<std::size_t>(i)];  // joint i+1 turns about z of frame i
    const Vec3 z = fi.block<3, 1>(0, 2);
    const Vec3 o = fi.topRightCorner<3, 1>();
    jacobian->block<3, 1>(0, i) = z.cross(p - o);
    jacobian->block<3, 1>(3, i) = z;
  }
  if (tcp != nullptr) *tcp = t;
}

Mat6 ArmKinematics::jacobian(const JointVec& q) const {
  Mat6 j;
  forward_and_jacobian(q, nullptr, &j);
  return j;
}

double ArmKinematics::reach_upper_bound_m() const {
  double r = 0.0;
  for (std::size_t i = 1; i < config_.dh.size(); ++i)
    r += std::abs(config_.dh[i].a_m) + std::abs(config_.dh[i].d_m);
  return r + config_.tool.topRightCorner<3, 1>().norm();
}

Vec3 ArmKinematics::shoulder_position() const {
  const Mat4 f1 = config_.base * dh_transform(config_.dh[0], 0.0);
  return f1.topRightCorner<3, 1>();
}

}  // namespace gk::fw
