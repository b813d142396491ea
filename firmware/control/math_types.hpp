#pragma once
// Shared vocabulary of firmware/control: fixed-size Eigen types, the 6-joint vector, poses and the
// pose error used by IK and the trajectory generator.
//
// Units: SI throughout (m, rad, s). Every pose is expressed in the arm base frame unless a name says
// otherwise. Fixed-size Eigen only: nothing here touches the heap.
// @rt_safe every function; pure, no state, no clock.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace gk::fw {

inline constexpr int kNumJoints = 6;

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using JointVec = Eigen::Matrix<double, kNumJoints, 1>;  // rad (positions), rad/s, rad/s^2 or Nm by context
using Quat = Eigen::Quaternion<double>;

// A rigid pose: position (m) and unit quaternion. Default: the identity.
struct Pose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
};

// Homogeneous transform <-> pose. to_pose normalises the quaternion.
Mat4 to_matrix(const Pose& pose);
Pose to_pose(const Mat4& transform);

// Pose error e = [p_target - p_current; rotvec(R_target * R_current^T)] (m, rad), base frame.
// The rotation vector is the shortest rotation (angle in [0, pi]).
Vec6 pose_error(const Pose& target, const Pose& current);

// Rotation vector (axis * angle, rad) of a unit quaternion, shortest rotation.
Vec3 rotation_vector(const Quat& q);

// Angle (rad, [0, pi]) between two orientations.
double orientation_distance(const Quat& a, const Quat& b);

template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}
inline bool is_finite(const Pose& p) {
  return p.position.allFinite() && p.orientation.coeffs().allFinite();
}
// A pose whose quaternion is finite and unit-length within tol.
inline bool is_valid_pose(const Pose& p, double tol = 1e-6) {
  return is_finite(p) && std::abs(p.orientation.squaredNorm() - 1.0) < tol;
}

inline double clamp(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

}  // namespace gk::fw
