#pragma once
// Triangulation of the marker centre seen by a calibrated stereo pair, and the tracker that runs detection in
// both images and triangulates.
//
// triangulate(): undistorts both pixels (cv::undistortPoints to normalised coordinates), then linear (DLT)
// triangulation with cv::triangulatePoints on [I|0] and [R|t]; reports the point in the left camera frame
// and the reprojection error (px, max of both views). A point behind either camera is not valid.
// Not real-time. Call rate: per stereo frame (30 Hz).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "host/vision/marker_detector.hpp"
#include "host/vision/stereo_calibration.hpp"

namespace gk::host {

struct Triangulation {
  bool valid = false;
  Eigen::Vector3d point_left_m = Eigen::Vector3d::Zero();  // left camera frame
  double reprojection_error_px = 0.0;
};

Triangulation triangulate(const StereoCalibration& calib, const cv::Point2d& left_px,
                          const cv::Point2d& right_px);

// The same for a ball of known radius whose silhouette centres (area centroids) were measured: under
// perspective a sphere's silhouette is an ellipse whose centre lies further from the principal point than
// the projected ball centre (by about tan(theta) sin^2(alpha) / cos^2(theta), alpha = the ball's angular
// radius: ~0.03 px for a 16 mm ball at 1 m, 100 px off axis, which is a depth bias of ~0.3 mm through the
// disparity). Corrects both views (two passes, the distance from the previous estimate), then triangulates.
// The reprojection error is against the given pixels.
Triangulation triangulate_sphere(const StereoCalibration& calib, const cv::Point2d& left_px,
                                 const cv::Point2d& right_px, double radius_m);
// A sphere's centre direction (normalised image coordinates, z = 1) from its silhouette centre, radius and
// the distance of its centre from the camera (m). Unchanged on the optical axis or for radius <= 0.
cv::Point2d sphere_centre_normalised(const cv::Point2d& silhouette_centre, double radius_m,
                                     double distance_m);

// Projects a left-camera-frame point into the left/right image (with distortion).
cv::Point2d project_left(const StereoCalibration& calib, const Eigen::Vector3d& p_left_m);
cv::Point2d project_right(const StereoCalibration& calib, const Eigen::Vector3d& p_left_m);

struct StereoMarkerConfig {
  MarkerDetectorConfig detector{};
  double max_reprojection_error_px = 2.0;  // larger: the two blobs are not the same ball
  double min_depth_m = 0.1;
  double max_depth_m = 5.0;
};

struct StereoMarker {
  bool found = false;
  MarkerDetection left{};
  MarkerDetection right{};
  Eigen::Vector3d position_left_m = Eigen::Vector3d::Zero();  // left camera frame
  Eigen::Vector3d position_base_m = Eigen::Vector3d::Zero();  // through calib.base_from_left
  double reprojection_error_px = 0.0;
  double quality = 0.0;  // 0..1: 1 at zero reprojection error, 0 at the limit
};

StereoMarker track_marker(const StereoCalibration& calib, const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                          const StereoMarkerConfig& config = {});

}  // namespace gk::host
