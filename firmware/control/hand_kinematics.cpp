#include "firmware/control/hand_kinematics.hpp"

#include <cmath>

namespace gk::fw {
namespace {

bool finite3(const Vec3& v) {
  return v.allFinite();
}

bool rigid(const Mat4& t) {
  if (!t.allFinite()) return false;
  const Mat3 r = t.block<3, 3>(0, 0);
  if (!(r * r.transpose()).isApprox(Mat3::Identity(), 1e-6)) return false;
  if (std::abs(r.determinant() - 1.0) > 1e-6) return false;
  return t.row(3).isApprox(Eigen::Matrix<double, 1, 4>(0, 0, 0, 1), 1e-12);
}

Mat4 translation(double x, double y, double z) {
  Mat4 t = Mat4::Identity();
  t(0, 3) = x;
  t(1, 3) = y;
  t(2, 3) = z;
  return t;
}

}  // namespace

Mat3 axis_angle_rotation(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

Mat3 rpy_rotation(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

// Allegro Hand v4, right hand. The numbers are the joint origins, axes and limits of the SimLab
// allegro_hand_description_right.urdf (allegro_hand_ros, Wonik Robotics' published kinematics):
// fingers: base offsets +-43.5 mm in y, links 16.4 / 54.0 / 38.4 mm and 26.7 mm last joint -> tip
// centre; thumb: base (-18.2, 19.3, -46.0) mm, links 45.5 (offset -27, 5, 39.9 mm) / 17.7 / 51.4 mm and
// 42.3 mm to the tip centre; fingertip radius 14 mm (v4 rubber tips). The simulated plant uses the same
// published values (sim/plant/allegro_data.hpp); firmware keeps its own copy because it may not include
// sim, and a unit test checks that both copies agree.
HandKinematicsConfig HandKinematicsConfig::allegro_right() {
  HandKinematicsConfig c;
  auto row = [](Vec3 xyz, Vec3 rpy, Vec3 axis, double lo, double hi) {
    HandJointRow r;
    r.origin_xyz = xyz;
    r.origin_rpy = rpy;
    r.axis = axis;
    r.lower_rad = lo;
    r.upper_rad = hi;
    return r;
  };
  const double base_y[3] = {0.0435, 0.0, -0.0435};
  const double base_z[3] = {-0.001542, 0.0007, -0.001542};
  const double base_roll[3] = {-0.08726646255, 0.0, 0.08726646255};
  for (int f = 0; f < 3; ++f) {
    auto& j = c.joints[static_cast<std::size_t>(f)];
    j[0] = row(Vec3(0.0, base_y[f], base_z[f]), Vec3(base_roll[f], 0, 0), Vec3::UnitZ(), -0.47, 0.47);
    j[1] = row(Vec3(0.0, 0.0, 0.0164), Vec3::Zero(), Vec3::UnitY(), -0.196, 1.61);
    j[2] = row(Vec3(0.0, 0.0, 0.054), Vec3::Zero(), Vec3::UnitY(), -0.174, 1.709);
    j[3] = row(Vec3(0.0, 0.0, 0.0384), Vec3::Zero(), Vec3::UnitY(), -0.227, 1.618);
    c.tip_offset_m[static_cast<std::size_t>(f)] = 0.0267;
  }
  auto& t = c.joints[kThumb];
  t[0] = row(Vec3(-0.0182, 0.019333, -0.045987), Vec3(0.0, -1.65806278845, -1.5707963259), -Vec3::UnitX(),
             0.263, 1.396);
  t[1] = row(Vec3(-0.027, 0.005, 0.0399), Vec3::Zero(), Vec3::UnitZ(), -0.105, 1.163);
  t[2] = row(Vec3(0.0, 0.0, 0.0177), Vec3::Zero(), Vec3::UnitY(), -0.189, 1.644);
  t[3] = row(Vec3(0.0, 0.0, 0.0514), Vec3::Zero(), Vec3::UnitY(), -0.162, 1.719);
  c.tip_offset_m[kThumb] = 0.0423;
  c.fingertip_radius_m = 0.014;
  // The plant's hand TCP is on the palm's inner face: palm box centre x -9.3 mm + half depth 20.4 mm.
  c.tcp_to_palm = translation(-0.0111, 0.0, 0.0);
  return c;
}

Mat4 allegro_flange_to_tcp(double ft_thickness_m) {
  // flange -> sensor far face (thickness) -> palm frame (mount face 95 mm below it) -> TCP (+11.1 mm x).
  return translation(0.0111, 0.0, ft_thickness_m + 0.095);
}

HandKinematics::HandKinematics() {
  (void)configure(HandKinematicsConfig::allegro_right());
}

HandKinematics::HandKinematics(const HandKinematicsConfig& config) {
  if (configure(config) != Status::kOk) (void)configure(HandKinematicsConfig::allegro_right());
}

Status HandKinematics::configure(const HandKinematicsConfig& config) {
  if (!(config.fingertip_radius_m > 0.0) || !std::isfinite(config.fingertip_radius_m))
    return Status::kInvalid;
  if (!rigid(config.tcp_to_palm)) return Status::kInvalid;
  for (int f = 0; f < kHandFingers; ++f) {
    const double off = config.tip_offset_m[static_cast<std::size_t>(f)];
    if (!std::isfinite(off) || off < 0.0) return Status::kInvalid;
    for (int j = 0; j < kHandJointsPerFinger; ++j) {
      const HandJointRow& r = config.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)];
      if (!finite3(r.origin_xyz) || !finite3(r.origin_rpy) || !finite3(r.axis)) return Status::kInvalid;
      if (std::abs(r.axis.norm() - 1.0) > 1e-6) return Status::kInvalid;
      if (!std::isfinite(r.lower_rad) || !std::isfinite(r.upper_rad) || r.lower_rad > r.upper_rad) {
        return Status::kInvalid;
      }
    }
  }
  config_ = config;
  for (int f = 0; f < kHandFingers; ++f) {
    for (int j = 0; j < kHandJointsPerFinger; ++j) {
      const HandJointRow& r = config_.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)];
      Mat4 t = Mat4::Identity();
      t.block<3, 3>(0, 0) = rpy_rotation(r.origin_rpy);
      t.block<3, 1>(0, 3) = r.origin_xyz;
      fixed_[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] = t;
    }
  }
  return Status::kOk;
}

FingertipKinematics HandKinematics::fingertip(int finger, const FingerJointVec& q) const {
  FingertipKinematics out;
  if (finger < 0 || finger >= kHandFingers) return out;
  const auto f = static_cast<std::size_t>(finger);
  std::array<Vec3, kHandJointsPerFinger> axis{};
  std::array<Vec3, kHandJointsPerFinger> origin{};
  Mat4 t = Mat4::Identity();
  for (int j = 0; j < kHandJointsPerFinger; ++j) {
    const auto js = static_cast<std::size_t>(j);
    t = t * fixed_[f][js];
    const Vec3& a = config_.joints[f][js].axis;
    axis[js] = t.block<3, 3>(0, 0) * a;
    origin[js] = t.block<3, 1>(0, 3);
    Mat4 r = Mat4::Identity();
    r.block<3, 3>(0, 0) = axis_angle_rotation(a, q(j));
    t = t * r;
  }
  Mat4 tip = Mat4::Identity();
  tip(2, 3) = config_.tip_offset_m[f];
  out.frame = t * tip;
  const Vec3 p = out.frame.block<3, 1>(0, 3);
  for (int j = 0; j < kHandJointsPerFinger; ++j) {
    const auto js = static_cast<std::size_t>(j);
    out.jacobian.col(j) = axis[js].cross(p - origin[js]);
  }
  return out;
}

Mat4 HandKinematics::fingertip_frame(int finger, const FingerJointVec& q) const {
  return fingertip(finger, q).frame;
}

Vec3 HandKinematics::fingertip_position(int finger, const FingerJointVec& q) const {
  return fingertip(finger, q).frame.block<3, 1>(0, 3);
}

void HandKinematics::forward(const HandJointVec& q, HandKinematicsResult* out) const {
  for (int f = 0; f < kHandFingers; ++f) {
    out->tips[static_cast<std::size_t>(f)] =
        fingertip(f, q.segment<kHandJointsPerFinger>(kHandJointsPerFinger * f));
  }
}

PadContact HandKinematics::pad_contact(const Mat4& tip_frame, double u_m, double v_m) const {
  const double r = config_.fingertip_radius_m;
  const double a = u_m / r;  // towards the tip (+z of the distal link)
  const double b = v_m / r;  // lateral (-y of the distal link)
  const Mat3 R = tip_frame.block<3, 3>(0, 0);
  const Vec3 d_local(std::cos(a) * std::cos(b), -std::sin(b), std::sin(a) * std::cos(b));
  const Vec3 d = R * d_local;
  PadContact c;
  c.point = tip_frame.block<3, 1>(0, 3) + r * d;
  c.normal = -d;
  return c;
}

HandJointVec HandKinematics::lower_limits() const {
  HandJointVec v;
  for (int f = 0; f < kHandFingers; ++f)
    for (int j = 0; j < kHandJointsPerFinger; ++j)
      v(kHandJointsPerFinger * f + j) =
          config_.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)].lower_rad;
  return v;
}

HandJointVec HandKinematics::upper_limits() const {
  HandJointVec v;
  for (int f = 0; f < kHandFingers; ++f)
    for (int j = 0; j < kHandJointsPerFinger; ++j)
      v(kHandJointsPerFinger * f + j) =
          config_.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)].upper_rad;
  return v;
}

HandJointVec HandKinematics::clamp_to_limits(const HandJointVec& q) const {
  return q.cwiseMax(lower_limits()).cwiseMin(upper_limits());
}

}  // namespace gk::fw
