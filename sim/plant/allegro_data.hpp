#pragma once
// Allegro Hand (v4, right hand) kinematic and mass data, as plain constants.
//
// Kinematics: SimLab allegro_hand_description_right.urdf (allegro_hand_ros): joint origins, axes, limits,
// link lengths. Masses: the inertial values used with that URDF by community models (palm 0.4154 kg,
// finger links 0.0119 / 0.065 / 0.0355 / 0.0096 kg + tip 0.0168 kg; thumb 0.0176 / 0.0119 / 0.038 /
// 0.0388 kg). Joint torque limit 0.7 Nm is Wonik's specification for the v4 motors. The fingertip radius
// of 14 mm follows the v4 rubber tips (the URDF's collision sphere is 12 mm).
// Frames: palm frame with fingers along +z, flexion towards +x, index at +y. The palm's mounting face
// is at z = -kPalmHeight. Finger order 0 index, 1 middle, 2 ring, 3 thumb; joint j of finger f is
// hand joint 4 f + j.

#include <array>

namespace gk::sim::allegro {

inline constexpr int kFingers = 4;
inline constexpr int kJointsPerFinger = 4;
inline constexpr int kJoints = kFingers * kJointsPerFinger;

struct JointRow {
  std::array<double, 3> origin_xyz;  // m, in the parent link frame
  std::array<double, 3> origin_rpy;  // rad, URDF fixed-axis roll-pitch-yaw
  std::array<double, 3> axis;        // unit, in the joint frame
  double lower, upper;               // rad
  double child_mass;                 // kg, link moved by this joint
  double child_length;               // m, along the link's z (for inertia and contact spheres)
};

inline constexpr double kPalmMass = 0.4154;
inline constexpr std::array<double, 3> kPalmBoxSize = {0.0408, 0.1130, 0.095};    // m
inline constexpr std::array<double, 3> kPalmBoxCenter = {-0.0093, 0.0, -0.0475};  // m, in the palm frame
inline constexpr double kPalmHeight = 0.095;                                      // mount face at z = -0.095
inline constexpr double kFingertipRadius = 0.014;                                 // m
inline constexpr double kTipMass = 0.0168;   // kg, added to the last link
inline constexpr double kTorqueLimit = 0.7;  // Nm

// Distance from the last joint to the fingertip sphere centre, along the last link's z.
inline constexpr std::array<double, kFingers> kTipOffset = {0.0267, 0.0267, 0.0267, 0.0423};

inline constexpr std::array<std::array<JointRow, kJointsPerFinger>, kFingers> kFingerJoints = {{
    // index (finger 0)
    {{{{0.0, 0.0435, -0.001542}, {-0.08726646255, 0.0, 0.0}, {0, 0, 1}, -0.47, 0.47, 0.0119, 0.0164},
      {{0.0, 0.0, 0.0164}, {0, 0, 0}, {0, 1, 0}, -0.196, 1.61, 0.065, 0.054},
      {{0.0, 0.0, 0.054}, {0, 0, 0}, {0, 1, 0}, -0.174, 1.709, 0.0355, 0.0384},
      {{0.0, 0.0, 0.0384}, {0, 0, 0}, {0, 1, 0}, -0.227, 1.618, 0.0096, 0.0267}}},
    // middle (finger 1)
    {{{{0.0, 0.0, 0.0007}, {0, 0, 0}, {0, 0, 1}, -0.47, 0.47, 0.0119, 0.0164},
      {{0.0, 0.0, 0.0164}, {0, 0, 0}, {0, 1, 0}, -0.196, 1.61, 0.065, 0.054},
      {{0.0, 0.0, 0.054}, {0, 0, 0}, {0, 1, 0}, -0.174, 1.709, 0.0355, 0.0384},
      {{0.0, 0.0, 0.0384}, {0, 0, 0}, {0, 1, 0}, -0.227, 1.618, 0.0096, 0.0267}}},
    // ring (finger 2)
    {{{{0.0, -0.0435, -0.001542}, {0.08726646255, 0.0, 0.0}, {0, 0, 1}, -0.47, 0.47, 0.0119, 0.0164},
      {{0.0, 0.0, 0.0164}, {0, 0, 0}, {0, 1, 0}, -0.196, 1.61, 0.065, 0.054},
      {{0.0, 0.0, 0.054}, {0, 0, 0}, {0, 1, 0}, -0.174, 1.709, 0.0355, 0.0384},
      {{0.0, 0.0, 0.0384}, {0, 0, 0}, {0, 1, 0}, -0.227, 1.618, 0.0096, 0.0267}}},
    // thumb (finger 3): a different base and link lengths
    {{{{-0.0182, 0.019333, -0.045987},
       {0.0, -1.65806278845, -1.5707963259},
       {-1, 0, 0},
       0.263,
       1.396,
       0.0176,
       0.0455},
      {{-0.027, 0.005, 0.0399}, {0, 0, 0}, {0, 0, 1}, -0.105, 1.163, 0.0119, 0.0177},
      {{0.0, 0.0, 0.0177}, {0, 0, 0}, {0, 1, 0}, -0.189, 1.644, 0.038, 0.0514},
      {{0.0, 0.0, 0.0514}, {0, 0, 0}, {0, 1, 0}, -0.162, 1.719, 0.0388, 0.0423}}},
}};

}  // namespace gk::sim::allegro
