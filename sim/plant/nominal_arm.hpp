#pragma once
// The nominal UR5 arm for checking and driving the plant: forward kinematics from the published DH table
// (what the firmware would compute), a small numerical IK, and a joint-space move using the plant-side
// servos. Header only; not real-time code (move_arm steps the plant for the whole move).

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "sim/plant/plant.hpp"
#include "sim/plant/ur5_data.hpp"

namespace gk::sim::nominal {

using Joints = std::array<double, ur5::kJoints>;

// Flange (DH frame 6) in the base frame; optionally with the same calibration errors as the plant.
inline Eigen::Isometry3d dh_forward(const Joints& q, const ArmCalibrationError& err = {}) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < ur5::kJoints; ++i) {
    const ur5::DhRow& r = ur5::kDh[i];
    const double s = err.link_length_scale[i];
    T = T * Eigen::AngleAxisd(q[i] + err.joint_offset_rad[i], Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, r.d * s) * Eigen::Translation3d(r.a * s, 0, 0) *
        Eigen::AngleAxisd(r.alpha, Eigen::Vector3d::UnitX());
  }
  return T;
}

// Joint angles putting the flange at `target` (base frame), by damped Newton from `seed`.
inline Joints dh_inverse(const Eigen::Isometry3d& target, Joints seed) {
  Joints q = seed;
  for (int it = 0; it < 200; ++it) {
    const Eigen::Isometry3d T = dh_forward(q);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = target.translation() - T.translation();
    const Eigen::AngleAxisd aa(target.linear() * T.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    if (e.norm() < 1e-12) break;
    Eigen::Matrix<double, 6, 6> J;
    for (std::size_t j = 0; j < ur5::kJoints; ++j) {
      Joints qp = q;
      qp[j] += 1e-7;
      const Eigen::Isometry3d Tp = dh_forward(qp);
      J.block<3, 1>(0, static_cast<Eigen::Index>(j)) = (Tp.translation() - T.translation()) / 1e-7;
      const Eigen::AngleAxisd d(Tp.linear() * T.linear().transpose());
      J.block<3, 1>(3, static_cast<Eigen::Index>(j)) = d.angle() * d.axis() / 1e-7;
    }
    const Eigen::Matrix<double, 6, 1> dq =
        J.transpose() * (J * J.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(e);
    for (std::size_t j = 0; j < ur5::kJoints; ++j) q[j] += dq(static_cast<Eigen::Index>(j));
  }
  return q;
}

// A flange pose with the tool pointing straight down (flange z = -world z) at `flange_position`.
inline Eigen::Isometry3d tool_down(const Eigen::Vector3d& flange_position, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() = flange_position;
  return T;
}

// Moves the arm from its current encoder angles to `goal` along a cosine profile over `duration` s,
// then holds for `hold` s, with the plant-side servos and gravity feed-forward.
inline void move_arm(Plant& plant, const Joints& goal, double duration, double hold = 0.2,
                     double bandwidth_hz = 8.0) {
  Joints start;
  for (int i = 0; i < ur5::kJoints; ++i) start[static_cast<std::size_t>(i)] = plant.joint_position(i);
  const int steps = static_cast<int>(std::lround((duration + hold) / 1e-3));
  for (int k = 1; k <= steps; ++k) {
    const double s = std::min(1.0, k * 1e-3 / duration);
    const double blend = 0.5 - 0.5 * std::cos(M_PI * s);
    const double rate = s < 1.0 ? 0.5 * M_PI / duration * std::sin(M_PI * s) : 0.0;
    for (int i = 0; i < ur5::kJoints; ++i) {
      const auto j = static_cast<std::size_t>(i);
      JointServo servo = plant.suggest_joint_servo(i, bandwidth_hz, 1.0);
      servo.q_target = start[j] + blend * (goal[j] - start[j]);
      servo.qd_target = rate * (goal[j] - start[j]);
      plant.set_joint_servo(i, servo);
    }
    plant.step(1e-3);
  }
}

}  // namespace gk::sim::nominal
