#include "host/vision/hand_pose.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace gk::host {

Constellation default_constellation() {
  Constellation c;
  c.markers = {
      {"red", Eigen::Vector3d(0.028, -0.106, 0.02), 0.02, red_marker_config()},
      {"green", Eigen::Vector3d(0.07, 0.0, -0.025), 0.015, green_marker_config()},
      {"blue", Eigen::Vector3d(0.106, 0.028, 0.02), 0.015, blue_marker_config()},
      {"yellow", Eigen::Vector3d(-0.023, -0.087, -0.025), 0.015, yellow_marker_config()},
  };
  return c;
}

Constellation object_constellation(const std::vector<Eigen::Vector3d>& offsets, double radius_m) {
  Constellation c;
  if (offsets.size() > 3) return c;
  const char* names[3] = {"orange", "magenta", "violet"};
  const MarkerDetectorConfig det[3] = {orange_marker_config(), magenta_marker_config(),
                                       violet_marker_config()};
  for (std::size_t i = 0; i < offsets.size(); ++i)
    c.markers.push_back({names[i], offsets[i], radius_m, det[i]});
  return c;
}

RigidFit fit_rigid(const std::vector<Eigen::Vector3d>& model, const std::vector<Eigen::Vector3d>& measured) {
  RigidFit f;
  const std::size_t n = model.size();
  if (n < 3 || measured.size() != n) return f;
  Eigen::Vector3d cm = Eigen::Vector3d::Zero(), cs = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    cm += model[i];
    cs += measured[i];
  }
  cm /= static_cast<double>(n);
  cs /= static_cast<double>(n);
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    h += (measured[i] - cs) * (model[i] - cm).transpose();
    spread += (model[i] - cm) * (model[i] - cm).transpose();
  }
  // Collinear model: the second-largest spread direction is (near) zero.
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvalues();
  if (!(ev(1) > 1e-8)) return f;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  if (!r.allFinite()) return f;
  f.measured_from_model.linear() = r;
  f.measured_from_model.translation() = cs - r * cm;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = (f.measured_from_model * model[i] - measured[i]).norm();
    ss += e * e;
    f.max_m = std::max(f.max_m, e);
  }
  f.rms_m = std::sqrt(ss / static_cast<double>(n));
  f.valid = true;
  return f;
}

double rotation_angle_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace gk::host
