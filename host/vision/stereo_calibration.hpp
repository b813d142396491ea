#pragma once
// A calibrated pinhole stereo pair: intrinsics per camera (with Brown-Conrady distortion), the right camera's
// pose relative to the left (x_right = R * x_left + t), and the left camera's pose in the arm base frame.
//
// JSON (units: px and m):
//   { "left":  {"width": 640, "height": 480, "fx": 800, "fy": 800, "cx": 320, "cy": 240,
//               "distortion": [k1, k2, p1, p2, k3]},            // optional, default zeros
//     "right": { ... same ... },
//     "right_from_left": {"rotation": [[r00,r01,r02],[..],[..]], "translation_m": [tx, ty, tz]},
//     "base_from_left":  {"rotation": [[..]], "translation_m": [..]} }   // optional, default identity
// Errors name the field: "left.fx: must be a finite number > 0".
// Ownership: value types. Not real-time (allocates, parses JSON).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace gk::host {

struct PinholeIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // px
  std::array<double, 5> distortion{};             // k1 k2 p1 p2 k3 (OpenCV order)

  cv::Matx33d camera_matrix() const { return {fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0}; }
  cv::Mat distortion_coeffs() const;  // 1x5 CV_64F
  bool has_distortion() const;
};

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation_m; }
};

struct StereoCalibration {
  PinholeIntrinsics left;
  PinholeIntrinsics right;
  RigidTransform right_from_left;
  RigidTransform base_from_left;

  double baseline_m() const { return right_from_left.translation_m.norm(); }
  // 3x4 projection matrices of undistorted pixels: K_l [I | 0] and K_r [R | t] (left camera frame).
  cv::Matx34d left_projection() const;
  cv::Matx34d right_projection() const;
};

// "" when valid, else "<field>: <problem>" (first problem found): sizes > 0, focal lengths > 0, principal
// point inside the image, finite distortion, rotations orthonormal with det +1 (tol 1e-6), baseline >= 1 cm.
std::string validate(const StereoCalibration& c);

struct CalibrationLoad {
  std::optional<StereoCalibration> calibration;
  std::string error;  // set when calibration is empty
};
CalibrationLoad parse_stereo_calibration(const std::string& json_text);
CalibrationLoad load_stereo_calibration(const std::string& path);

}  // namespace gk::host
