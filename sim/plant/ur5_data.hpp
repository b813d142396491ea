#pragma once
// Universal Robots UR5 (CB3) published kinematic and dynamic data, as plain constants.
//
// Source: Universal Robots, "Parameters for calculations of kinematics and dynamics" (support article,
// DH table and link masses / centres of mass for UR3/UR5/UR10), and the UR5 technical specification
// (joint ranges +-360 deg, speed 180 deg/s, payload 5 kg). Torque limits are the ones used by
// ur_description (150 Nm for size-3 joints, 28 Nm for size-1 wrist joints).
// Standard (distal) DH convention: T_{i-1,i} = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
// These are the *nominal* parameters: the firmware's kinematics use them; the simulated real arm may
// differ by the calibration errors in ArmConfig.

#include <array>

#include "hal/base/units.hpp"

namespace gk::sim::ur5 {

inline constexpr int kJoints = 6;

struct DhRow {
  double d;      // m, along z_{i-1}
  double a;      // m, along x_i
  double alpha;  // rad, about x_i
};

inline constexpr std::array<DhRow, kJoints> kDh = {{
    {0.089159, 0.0, units::kPi / 2},
    {0.0, -0.425, 0.0},
    {0.0, -0.39225, 0.0},
    {0.10915, 0.0, units::kPi / 2},
    {0.09465, 0.0, -units::kPi / 2},
    {0.0823, 0.0, 0.0},
}};

// Link masses (kg) of links 1..6 (link i moves with joint i).
inline constexpr std::array<double, kJoints> kLinkMass = {3.7, 8.393, 2.33, 1.219, 1.219, 0.1879};

// Centres of mass of links 1..6 in their DH frame i (m).
inline constexpr std::array<std::array<double, 3>, kJoints> kLinkCom = {{
    {0.0, -0.02561, 0.00193},
    {0.2125, 0.0, 0.11336},
    {0.15, 0.0, 0.0265},
    {0.0, -0.0018, 0.01634},
    {0.0, 0.0018, 0.01634},
    {0.0, 0.0, -0.001159},
}};

inline constexpr std::array<double, kJoints> kTorqueLimit = {150.0, 150.0, 150.0, 28.0, 28.0, 28.0};  // Nm
inline constexpr std::array<double, kJoints> kVelocityLimit = {units::kPi, units::kPi, units::kPi,
                                                               units::kPi, units::kPi, units::kPi};  // rad/s
inline constexpr double kJointLimit = 2 * units::kPi;  // +-, rad
inline constexpr double kBaseMass = 4.0;               // kg, fixed to the table

}  // namespace gk::sim::ur5
