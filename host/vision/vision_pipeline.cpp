#include "host/vision/vision_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "host/vision/stereo_triangulation.hpp"

namespace gk::host {

const char* to_string(FrameFailure f) {
  switch (f) {
    case FrameFailure::kNone:
      return "none";
    case FrameFailure::kMissingImage:
      return "missing-image";
    case FrameFailure::kCorruptImage:
      return "corrupt-image";
    case FrameFailure::kMarkerNotFound:
      return "marker-not-found";
    case FrameFailure::kImplausibleTriangulation:
      return "implausible-triangulation";
    case FrameFailure::kObjectNotFound:
      return "object-not-found";
  }
  return "?";
}

std::string check_pipeline_calibration(const StereoCalibration& c, const VisionPipelineConfig& config) {
  if (std::string e = validate(c); !e.empty()) return e;
  if (c.right.width != c.left.width) return "right.width: must equal left.width (one image size per pair)";
  if (c.right.height != c.left.height)
    return "right.height: must equal left.height (one image size per pair)";
  if (config.min_markers < 3) return "min_markers: must be >= 3 (an orientation needs three points)";
  if (static_cast<int>(config.constellation.markers.size()) < config.min_markers) {
    return "constellation: needs at least min_markers markers";
  }
  if (!config.object.markers.empty() && static_cast<int>(config.object.markers.size()) < config.min_markers) {
    return "object: needs at least min_markers markers (or none)";
  }
  return "";
}

VisionPipeline::VisionPipeline(const StereoCalibration& calibration, const VisionPipelineConfig& config)
    : calib_(calibration), config_(config) {
  if (std::string e = check_pipeline_calibration(calib_, config_); !e.empty()) throw std::invalid_argument(e);
}

VisionFrameResult VisionPipeline::fail(VisionFrameResult r, FrameFailure f, std::string detail) {
  r.ok = false;
  r.failure = f;
  r.detail = std::move(detail);
  r.quality = 0.0;
  ++counters_.failures[static_cast<std::size_t>(f)];
  return r;
}

VisionFrameResult VisionPipeline::reject(FrameFailure failure, std::string detail) {
  ++counters_.frames;
  return fail(VisionFrameResult{}, failure, std::move(detail));
}

namespace {

std::string size_text(const cv::Mat& m) {
  char b[64];
  std::snprintf(b, sizeof b, "%dx%d", m.cols, m.rows);
  return b;
}

}  // namespace

VisionFrameResult VisionPipeline::process(const cv::Mat& left, const cv::Mat& right) {
  ++counters_.frames;
  VisionFrameResult r;
  if (left.empty() || right.empty()) {
    return fail(r, FrameFailure::kMissingImage, left.empty() ? "left image missing" : "right image missing");
  }
  for (int side = 0; side < 2; ++side) {
    const cv::Mat& m = side == 0 ? left : right;
    const PinholeIntrinsics& k = side == 0 ? calib_.left : calib_.right;
    const char* name = side == 0 ? "left" : "right";
    if (m.type() != CV_8UC3)
      return fail(r, FrameFailure::kCorruptImage, std::string(name) + " image is not 8-bit BGR");
    if (m.cols != k.width || m.rows != k.height) {
      return fail(r, FrameFailure::kCorruptImage,
                  std::string(name) + " image " + size_text(m) + " does not match the calibration " +
                      std::to_string(k.width) + "x" + std::to_string(k.height));
    }
  }
  cv::Mat hsv_l, hsv_r;
  cv::cvtColor(left, hsv_l, cv::COLOR_BGR2HSV);
  cv::cvtColor(right, hsv_r, cv::COLOR_BGR2HSV);
  Eigen::Isometry3d base_from_left = Eigen::Isometry3d::Identity();
  base_from_left.linear() = calib_.base_from_left.rotation;
  base_from_left.translation() = calib_.base_from_left.translation_m;

  const ConstellationFit hand =
      fit_constellation(config_.constellation, left, right, hsv_l, hsv_r, &r.markers);
  if (hand.failure != FrameFailure::kNone) return fail(r, hand.failure, hand.detail);
  r.fit_rms_m = hand.fit.rms_m;
  r.markers_used = hand.used;
  r.left_from_hand = hand.fit.measured_from_model;
  r.base_from_hand = base_from_left * r.left_from_hand;
  r.hand_quality = hand.quality;
  r.quality = hand.quality;
  if (!config_.object.markers.empty()) {
    const ConstellationFit obj =
        fit_constellation(config_.object, left, right, hsv_l, hsv_r, &r.object_markers);
    r.object_fit_rms_m = obj.fit.rms_m;
    if (obj.failure != FrameFailure::kNone)
      return fail(r, FrameFailure::kObjectNotFound, "object: " + obj.detail);
    r.object_measured = true;
    r.object_markers_used = obj.used;
    r.left_from_object = obj.fit.measured_from_model;
    r.base_from_object = base_from_left * r.left_from_object;
    r.object_quality = obj.quality;
    r.quality = std::min(r.hand_quality, r.object_quality);
  }
  r.ok = true;
  ++counters_.measurements;
  return r;
}

VisionPipeline::ConstellationFit VisionPipeline::fit_constellation(
    const Constellation& c, const cv::Mat& left, const cv::Mat& right, const cv::Mat& hsv_l,
    const cv::Mat& hsv_r, std::vector<MarkerObservation>* obs) const {
  ConstellationFit out;
  auto failed = [&](FrameFailure f, std::string detail) {
    out.failure = f;
    out.detail = std::move(detail);
    return out;
  };
  const auto& markers = c.markers;
  obs->assign(markers.size(), MarkerObservation{});
  int seen_both = 0;
  for (std::size_t i = 0; i < markers.size(); ++i) {
    MarkerObservation& o = (*obs)[i];
    o.name = markers[i].name;
    const auto bl = detect_blobs_hsv(left, hsv_l, markers[i].detector, config_.max_blobs_per_colour);
    const auto br = detect_blobs_hsv(right, hsv_r, markers[i].detector, config_.max_blobs_per_colour);
    o.left_seen = !bl.empty();
    o.right_seen = !br.empty();
    if (o.left_seen) {
      o.left_px = bl.front().centre_px;
      o.left_radius_px = bl.front().radius_px;
    }
    if (o.right_seen) {
      o.right_px = br.front().centre_px;
      o.right_radius_px = br.front().radius_px;
    }
    if (!o.left_seen || !o.right_seen) continue;
    ++seen_both;
    double best = config_.max_reprojection_error_px;
    for (const MarkerDetection& a : bl) {
      for (const MarkerDetection& b : br) {
        const Triangulation t = triangulate_sphere(calib_, a.centre_px, b.centre_px, markers[i].radius_m);
        if (!t.valid || t.reprojection_error_px > best) continue;
        if (t.point_left_m.z() < config_.min_depth_m || t.point_left_m.z() > config_.max_depth_m) continue;
        best = t.reprojection_error_px;
        o.triangulated = true;
        o.left_px = a.centre_px;
        o.right_px = b.centre_px;
        o.left_radius_px = a.radius_px;
        o.right_radius_px = b.radius_px;
        o.position_left_m = t.point_left_m;
        o.reprojection_error_px = t.reprojection_error_px;
      }
    }
  }
  if (seen_both < config_.min_markers) {
    return failed(FrameFailure::kMarkerNotFound,
                  std::to_string(seen_both) + " of " + std::to_string(markers.size()) +
                      " markers seen in both images (need " + std::to_string(config_.min_markers) + ")");
  }
  std::vector<std::size_t> use;
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if ((*obs)[i].triangulated) use.push_back(i);
  }
  if (static_cast<int>(use.size()) < config_.min_markers) {
    return failed(FrameFailure::kImplausibleTriangulation,
                  std::to_string(use.size()) + " markers triangulate consistently (epipolar/depth), need " +
                      std::to_string(config_.min_markers));
  }
  // Distance consistency: drop the worst marker while the constellation does not match.
  for (;;) {
    std::vector<double> err(use.size(), 0.0);
    double worst_pair = 0.0;
    for (std::size_t a = 0; a < use.size(); ++a) {
      for (std::size_t b = a + 1; b < use.size(); ++b) {
        const double dm = (markers[use[a]].offset_m - markers[use[b]].offset_m).norm();
        const double ds = ((*obs)[use[a]].position_left_m - (*obs)[use[b]].position_left_m).norm();
        const double e = std::abs(dm - ds);
        err[a] += e;
        err[b] += e;
        worst_pair = std::max(worst_pair, e);
      }
    }
    if (worst_pair <= config_.max_distance_error_m) break;
    if (static_cast<int>(use.size()) <= config_.min_markers) {
      char b[128];
      std::snprintf(b, sizeof b, "marker distances off the constellation by %.1f mm", 1e3 * worst_pair);
      return failed(FrameFailure::kImplausibleTriangulation, b);
    }
    const auto worst = static_cast<std::size_t>(std::max_element(err.begin(), err.end()) - err.begin());
    use.erase(use.begin() + static_cast<std::ptrdiff_t>(worst));
  }
  std::vector<Eigen::Vector3d> model, measured;
  for (std::size_t i : use) {
    model.push_back(markers[i].offset_m);
    measured.push_back((*obs)[i].position_left_m);
    (*obs)[i].used = true;
  }
  out.fit = fit_rigid(model, measured);
  if (!out.fit.valid)
    return failed(FrameFailure::kImplausibleTriangulation, "constellation fit failed (degenerate)");
  if (out.fit.rms_m > config_.max_fit_rms_m) {
    char b[128];
    std::snprintf(b, sizeof b, "constellation fit rms %.1f mm above %.1f mm", 1e3 * out.fit.rms_m,
                  1e3 * config_.max_fit_rms_m);
    return failed(FrameFailure::kImplausibleTriangulation, b);
  }
  out.used = static_cast<int>(use.size());
  out.quality = std::clamp(static_cast<double>(use.size()) / static_cast<double>(markers.size()) *
                               (1.0 - out.fit.rms_m / config_.max_fit_rms_m),
                           0.0, 1.0);
  return out;
}

hal::Pose to_hal_pose(const Eigen::Isometry3d& t) {
  hal::Pose p;
  Eigen::Quaterniond q(t.rotation());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  p.position_m = {t.translation().x(), t.translation().y(), t.translation().z()};
  p.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

Eigen::Isometry3d from_hal_pose(const hal::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.orientation_wxyz[0], p.orientation_wxyz[1], p.orientation_wxyz[2],
                                  p.orientation_wxyz[3])
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position_m[0], p.position_m[1], p.position_m[2]);
  return t;
}

std::optional<hal::VisionMeasurement> to_measurement(const VisionFrameResult& result,
                                                     TimeNs capture_time_fw_ns, const hal::Pose& target) {
  if (!result.ok) return std::nullopt;
  hal::VisionMeasurement m;
  m.capture_time_ns = capture_time_fw_ns;
  m.hand = to_hal_pose(result.base_from_hand);
  m.target = target;
  m.quality = result.quality;
  return m;
}

std::optional<hal::VisionMeasurement> to_measurement(const VisionFrameResult& result,
                                                     TimeNs capture_time_fw_ns,
                                                     const Eigen::Isometry3d& object_from_target) {
  if (!result.ok || !result.object_measured) return std::nullopt;
  return to_measurement(result, capture_time_fw_ns,
                        to_hal_pose(result.base_from_object * object_from_target));
}

cv::Mat draw_detections(const cv::Mat& bgr, const VisionFrameResult& result, const StereoCalibration& calib,
                        bool left) {
  cv::Mat out = bgr.clone();
  if (out.empty()) return out;
  for (const std::vector<MarkerObservation>* list : {&result.markers, &result.object_markers}) {
    for (const MarkerObservation& o : *list) {
      const bool seen = left ? o.left_seen : o.right_seen;
      if (!seen) continue;
      const cv::Point2d c = left ? o.left_px : o.right_px;
      const double rad = left ? o.left_radius_px : o.right_radius_px;
      const cv::Scalar colour = o.used ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0);
      cv::circle(out, cv::Point(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y))),
                 static_cast<int>(std::lround(rad + 3.0)), colour, 1, cv::LINE_AA);
      cv::drawMarker(out, cv::Point(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y))),
                     colour, cv::MARKER_CROSS, 8, 1);
      cv::putText(out, o.name, cv::Point(static_cast<int>(c.x + rad + 5), static_cast<int>(c.y + 4)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    }
  }
  if (result.ok) {
    auto proj = [&](const Eigen::Vector3d& p_hand) {
      const Eigen::Vector3d pl = result.left_from_hand * p_hand;
      const cv::Point2d q = left ? project_left(calib, pl) : project_right(calib, pl);
      return cv::Point(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
    };
    const cv::Point o = proj(Eigen::Vector3d::Zero());
    const cv::Scalar axis_colour[3] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 255, 0), cv::Scalar(255, 0, 0)};
    for (int a = 0; a < 3; ++a)
      cv::line(out, o, proj(0.06 * Eigen::Vector3d::Unit(a)), axis_colour[a], 2, cv::LINE_AA);
  }
  char line[160];
  if (result.ok) {
    std::snprintf(line, sizeof line, "hand pose: %d markers, fit rms %.2f mm, quality %.2f",
                  result.markers_used, 1e3 * result.fit_rms_m, result.quality);
  } else {
    std::snprintf(line, sizeof line, "no measurement: %s", to_string(result.failure));
  }
  cv::putText(out, line, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return out;
}

}  // namespace gk::host
