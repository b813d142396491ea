#pragma once
// The shake test of a grasp trial: after the return home, the cell is shaken while the firmware holds the
// object, and the object counts as held when it is still in the effector after each stage.
//
// The shake is a base excitation, applied as the gravity the plant feels (Plant::set_gravity): in a cell
// that accelerates by a(t) every body feels g - a(t), and a cell tilted by R feels R^T g. Six stages, each
// `stage_s` long, along the TCP axes at the start of the test:
//   0..2  accelerations along TCP x, y, z: a(t) = accel_m_s2 sin(2 pi t / stage_s) (one push each way,
//         no net velocity);
//   3..5  rotations about TCP x, y, z: the cell tilts by tilt_rad sin(2 pi t / stage_s) (one swing each
//         way; the centrifugal and Coriolis terms of the swing are not modelled).
// Each stage ends with `settle_s` at rest before the held check. Units: m/s^2, rad, s. Pure functions.

#include <Eigen/Geometry>

namespace gk::sim::trials {

struct ShakeConfig {
  double accel_m_s2 = 5.0;  // peak acceleration of the translation stages (about 0.5 g)
  double tilt_rad = 0.5;    // peak tilt of the rotation stages (about 29 degrees)
  double stage_s = 0.25;    // one stage's motion
  double settle_s = 0.05;   // rest after each stage, before its held check
  double update_s = 0.01;   // the gravity is updated at this interval (piecewise constant)
};

inline constexpr int kShakeStages = 6;

// Length of the whole test, s.
double shake_duration_s(const ShakeConfig& config);

// Stage at time t (s from the start of the test): 0..5, or kShakeStages once it is over.
int shake_stage(const ShakeConfig& config, double t);

// Time (s from the start of the test) at which stage `stage` ends: its held check.
double shake_stage_end_s(const ShakeConfig& config, int stage);

// The gravity the plant feels at time t: `gravity` (world, m/s^2) changed by the stage's excitation along
// or about the columns of `tcp_axes` (world rotation of the TCP at the start of the test).
Eigen::Vector3d shake_gravity(const ShakeConfig& config, const Eigen::Matrix3d& tcp_axes,
                              const Eigen::Vector3d& gravity, double t);

}  // namespace gk::sim::trials
