#pragma once
// Marker constellations and the rigid fit that turns triangulated marker centres into a body pose (the hand,
// or the grasp object).
//
// Constellation: coloured balls fixed to a body at known offsets in its frame (the flange, DH frame 6, for
// the wrist; the object frame for object_constellation()); each has its own colour detector.
// default_constellation() matches what the simulated camera draws (sim/devices/stereo_camera.hpp: the plant's
// red ball at (0.028, -0.106, 0.02) plus default_flange_markers()); tests pin the two together. fit_rigid():
// least-squares rigid transform (Kabsch / Umeyama without scale, Eigen SVD) with measured_i ~= T * model_i;
// needs >= 3 non-collinear points. Units: m. Ownership: value types. Not real-time (std::vector,
// std::string).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "host/vision/marker_detector.hpp"

namespace gk::host {

struct ConstellationMarker {
  std::string name;                                    // "red", "green" ...
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // ball centre in the body frame (flange / object)
  double radius_m = 0.015;
  MarkerDetectorConfig detector;
};

struct Constellation {
  std::vector<ConstellationMarker> markers;
};

Constellation default_constellation();
// The object markers the simulated camera draws (sim ObjectMarker, object_marker_colours()): orange,
// magenta, violet at offsets[0..2] (object frame); more than 3 offsets are not supported (empty result).
Constellation object_constellation(const std::vector<Eigen::Vector3d>& offsets, double radius_m = 0.012);

struct RigidFit {
  bool valid = false;
  Eigen::Isometry3d measured_from_model = Eigen::Isometry3d::Identity();
  double rms_m = 0.0;  // residual over the points
  double max_m = 0.0;
};

// Fewer than 3 points, mismatched sizes or (near-)collinear model points: not valid.
RigidFit fit_rigid(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& measured);

// Rotation angle between two orientations (rad, 0..pi).
double rotation_angle_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace gk::host
