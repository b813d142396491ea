#include "host/vision/stereo_triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace gk::host {
namespace {

cv::Point2d undistort_normalised(const PinholeIntrinsics& k, const cv::Point2d& px) {
  if (!k.has_distortion()) return {(px.x - k.cx) / k.fx, (px.y - k.cy) / k.fy};
  std::vector<cv::Point2d> in{px}, out;
  cv::undistortPoints(in, out, cv::Mat(k.camera_matrix()), k.distortion_coeffs());
  return out[0];
}

cv::Point2d project(const PinholeIntrinsics& k, const Eigen::Vector3d& p_cam) {
  const double x = p_cam.x() / p_cam.z(), y = p_cam.y() / p_cam.z();
  const auto& d = k.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {k.fx * xd + k.cx, k.fy * yd + k.cy};
}

}  // namespace

cv::Point2d project_left(const StereoCalibration& calib, const Eigen::Vector3d& p_left_m) {
  return project(calib.left, p_left_m);
}

cv::Point2d project_right(const StereoCalibration& calib, const Eigen::Vector3d& p_left_m) {
  return project(calib.right, calib.right_from_left.apply(p_left_m));
}

namespace {

// DLT triangulation of normalised (undistorted) image points; the reprojection error against the pixels.
Triangulation triangulate_normalised(const StereoCalibration& calib, const cv::Point2d& nl,
                                     const cv::Point2d& nr, const cv::Point2d& left_px,
                                     const cv::Point2d& right_px) {
  Triangulation t;
  cv::Matx34d pl = cv::Matx34d::eye();
  cv::Matx34d pr;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pr(r, c) = calib.right_from_left.rotation(r, c);
    pr(r, 3) = calib.right_from_left.translation_m(r);
  }
  cv::Mat ml = (cv::Mat_<double>(2, 1) << nl.x, nl.y);
  cv::Mat mr = (cv::Mat_<double>(2, 1) << nr.x, nr.y);
  cv::Mat h;
  cv::triangulatePoints(pl, pr, ml, mr, h);
  const double w = h.at<double>(3, 0);
  if (!std::isfinite(w) || std::abs(w) < 1e-12) return t;
  const Eigen::Vector3d p(h.at<double>(0, 0) / w, h.at<double>(1, 0) / w, h.at<double>(2, 0) / w);
  const Eigen::Vector3d pr_cam = calib.right_from_left.apply(p);
  if (!p.allFinite() || p.z() <= 0.0 || pr_cam.z() <= 0.0) return t;
  t.valid = true;
  t.point_left_m = p;
  const cv::Point2d el = project_left(calib, p) - left_px;
  const cv::Point2d er = project_right(calib, p) - right_px;
  t.reprojection_error_px = std::max(std::hypot(el.x, el.y), std::hypot(er.x, er.y));
  return t;
}

}  // namespace

cv::Point2d sphere_centre_normalised(const cv::Point2d& silhouette_centre, double radius_m,
                                     double distance_m) {
  const double rho = std::hypot(silhouette_centre.x, silhouette_centre.y);
  if (rho < 1e-12 || !(distance_m > radius_m) || radius_m <= 0.0) return silhouette_centre;
  const double alpha = std::asin(radius_m / distance_m);
  // The silhouette is the section of the cone of half-angle alpha around the centre ray (angle theta off
  // the axis): its centre is at (tan(theta + alpha) + tan(theta - alpha)) / 2 from the axis. Newton for
  // theta.
  double theta = std::atan(rho);
  for (int i = 0; i < 4; ++i) {
    const double a = theta + alpha, b = theta - alpha;
    const double g = 0.5 * (std::tan(a) + std::tan(b)) - rho;
    const double dg = 0.5 * (1.0 / (std::cos(a) * std::cos(a)) + 1.0 / (std::cos(b) * std::cos(b)));
    theta -= g / dg;
  }
  const double scale = std::tan(theta) / rho;
  return {silhouette_centre.x * scale, silhouette_centre.y * scale};
}

Triangulation triangulate(const StereoCalibration& calib, const cv::Point2d& left_px,
                          const cv::Point2d& right_px) {
  return triangulate_normalised(calib, undistort_normalised(calib.left, left_px),
                                undistort_normalised(calib.right, right_px), left_px, right_px);
}

Triangulation triangulate_sphere(const StereoCalibration& calib, const cv::Point2d& left_px,
                                 const cv::Point2d& right_px, double radius_m) {
  const cv::Point2d nl = undistort_normalised(calib.left, left_px);
  const cv::Point2d nr = undistort_normalised(calib.right, right_px);
  Triangulation t = triangulate_normalised(calib, nl, nr, left_px, right_px);
  for (int i = 0; i < 2 && t.valid && radius_m > 0.0; ++i) {
    const double dl = t.point_left_m.norm();
    const double dr = calib.right_from_left.apply(t.point_left_m).norm();
    const Triangulation c =
        triangulate_normalised(calib, sphere_centre_normalised(nl, radius_m, dl),
                               sphere_centre_normalised(nr, radius_m, dr), left_px, right_px);
    if (!c.valid) break;
    t = c;
  }
  return t;
}

StereoMarker track_marker(const StereoCalibration& calib, const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                          const StereoMarkerConfig& config) {
  StereoMarker m;
  m.left = detect_marker(left_bgr, config.detector);
  m.right = detect_marker(right_bgr, config.detector);
  if (!m.left.found || !m.right.found) return m;
  const Triangulation t = triangulate(calib, m.left.centre_px, m.right.centre_px);
  if (!t.valid) return m;
  m.reprojection_error_px = t.reprojection_error_px;
  if (t.reprojection_error_px > config.max_reprojection_error_px) return m;
  if (t.point_left_m.z() < config.min_depth_m || t.point_left_m.z() > config.max_depth_m) return m;
  m.found = true;
  m.position_left_m = t.point_left_m;
  m.position_base_m = calib.base_from_left.apply(t.point_left_m);
  m.quality = std::clamp(1.0 - t.reprojection_error_px / config.max_reprojection_error_px, 0.0, 1.0);
  return m;
}

}  // namespace gk::host
