#pragma once
// Forward kinematics and fingertip Jacobians of an Allegro-class hand: 4 fingers x 4 revolute joints,
// the thumb (finger 3) with a different base and link lengths.
//
// Each joint j of a finger contributes  T_j = Trans(origin_xyz) * Rot_rpy(origin_rpy) * Rot(axis, q_j)
// (URDF convention: rpy is fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll)); the fingertip
// sphere centre sits at tip_offset along the last link's z. Palm frame: fingers along +z, flexion
// towards +x, index at +y (the frame of the SimLab URDF).
//
// Fingertip pad (hal/protocol/tactile.hpp): the pad is the fingertip sphere's flexion side. Its centre
// is the point tip_centre + r * x_distal; u (arc length, m) runs towards the tip (+z_distal), v (arc
// length) laterally so that (u, v, outward pad normal) is right-handed, i.e. along -y_distal.
//
// Units: m, rad. Jacobians: linear velocity of the fingertip sphere centre (m/s) per joint rate (rad/s),
// in the palm frame; columns are the finger's own 4 joints.
// Ownership: value type, copy freely. Real-time: @rt_safe every const member, O(16) fixed work, no heap.

#include <Eigen/Core>
#include <array>

#include "firmware/control/math_types.hpp"
#include "hal/base/status.hpp"

namespace gk::fw {

inline constexpr int kHandFingers = 4;
inline constexpr int kHandJointsPerFinger = 4;
inline constexpr int kHandJoints = kHandFingers * kHandJointsPerFinger;
inline constexpr int kThumb = 3;  // finger order: 0 index, 1 middle, 2 ring, 3 thumb

using HandJointVec = Eigen::Matrix<double, kHandJoints, 1>;  // index = 4 * finger + joint
using FingerJointVec = Eigen::Matrix<double, kHandJointsPerFinger, 1>;
using FingerJacobian = Eigen::Matrix<double, 3, kHandJointsPerFinger>;

struct HandJointRow {
  Vec3 origin_xyz = Vec3::Zero();  // m, in the parent link frame
  Vec3 origin_rpy = Vec3::Zero();  // rad, URDF fixed-axis roll-pitch-yaw
  Vec3 axis = Vec3::UnitZ();       // unit, in the joint frame
  double lower_rad = 0.0;
  double upper_rad = 0.0;
};

struct HandKinematicsConfig {
  std::array<std::array<HandJointRow, kHandJointsPerFinger>, kHandFingers> joints{};
  std::array<double, kHandFingers> tip_offset_m{};  // last joint -> fingertip sphere centre, along z
  double fingertip_radius_m = 0.014;
  // Arm TCP frame -> palm frame. Default: the TCP on the palm's inner face at the finger-base height,
  // i.e. palm = TCP * Trans(-0.0111, 0, 0), the plant's convention.
  Mat4 tcp_to_palm = Mat4::Identity();

  // Allegro Hand v4 (right), numbers of the published SimLab URDF (see hand_kinematics.cpp).
  static HandKinematicsConfig allegro_right();
};

// The arm kinematics `tool` (flange -> TCP) for the Allegro on a wrist F/T sensor of the given
// thickness: the palm's mounting face (95 mm below the palm frame) on the sensor's far face.
Mat4 allegro_flange_to_tcp(double ft_thickness_m = 0.0333);

// One fingertip: frame of the tip centre (orientation of the distal link) and its Jacobian.
struct FingertipKinematics {
  Mat4 frame = Mat4::Identity();  // palm -> fingertip centre (axes of the distal link)
  FingerJacobian jacobian = FingerJacobian::Zero();
};

struct HandKinematicsResult {
  std::array<FingertipKinematics, kHandFingers> tips{};
};

// Contact on a fingertip pad, palm (or any parent) frame.
struct PadContact {
  Vec3 point = Vec3::Zero();    // contact point on the fingertip surface
  Vec3 normal = Vec3::UnitZ();  // outward normal of the touched object (points into the fingertip)
};

class HandKinematics {
 public:
  HandKinematics();  // Allegro right hand
  explicit HandKinematics(const HandKinematicsConfig& config);

  // Checks (finite, unit axes, lower <= upper, radius > 0, rigid tcp_to_palm) and adopts. kInvalid
  // keeps the old config.
  Status configure(const HandKinematicsConfig& config);
  const HandKinematicsConfig& config() const { return config_; }

  // palm -> fingertip centre of finger f (0..3) for its joint angles.
  Mat4 fingertip_frame(int finger, const FingerJointVec& q) const;
  Vec3 fingertip_position(int finger, const FingerJointVec& q) const;
  // Fingertip frame and 3x4 Jacobian together.
  FingertipKinematics fingertip(int finger, const FingerJointVec& q) const;
  // All fingers from the 16-joint vector.
  void forward(const HandJointVec& q, HandKinematicsResult* out) const;

  // Contact point and object normal from the pad coordinates (u, v in m, tactile.hpp) of a fingertip
  // whose frame is `tip_frame` (in any parent frame; the result is in that frame).
  PadContact pad_contact(const Mat4& tip_frame, double u_m, double v_m) const;

  HandJointVec lower_limits() const;
  HandJointVec upper_limits() const;
  HandJointVec clamp_to_limits(const HandJointVec& q) const;

 private:
  HandKinematicsConfig config_;
  // Fixed part (origin transform) of each joint, precomputed at configure.
  std::array<std::array<Mat4, kHandJointsPerFinger>, kHandFingers> fixed_{};
};

// Rotation of angle (rad) about a unit axis.
Mat3 axis_angle_rotation(const Vec3& axis, double angle);
// URDF rpy: Rz(y) * Ry(p) * Rx(r).
Mat3 rpy_rotation(const Vec3& rpy);

}  // namespace gk::fw
