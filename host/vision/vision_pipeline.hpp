#pragma once
// The per-frame vision pipeline: a stereo image pair + the stereo calibration -> the hand pose (flange, arm
// base frame) with a quality, or a counted failure reason. Failures never produce a measurement.
//
// Per frame:
//   1. image checks: both present (kMissingImage), 8-bit BGR and the calibrated size (kCorruptImage);
//   2. per constellation marker and per image: colour blobs (detect_blobs: HSV range, area, circularity and
//      fill rejection, up to 3 per colour, largest first);
//   3. stereo association per marker: every left x right blob pair is triangulated (undistorted, full
//      [R|t] of the calibration, so it holds for a non-rectified pair) and the pair with the smallest
//      reprojection error under max_reprojection_error_px and inside [min_depth_m, max_depth_m] is kept;
//   4. consistency: the distances between triangulated markers must match the constellation within
//      max_distance_error_m; the worst marker is dropped while more than min_markers remain;
//   5. fit (Kabsch) of the constellation in the left camera frame; rms above max_fit_rms_m is implausible;
//      then base_from_hand = base_from_left * left_from_hand.
//   6. when config.object is not empty: steps 2..5 for the object-marker constellation (same thresholds),
//      giving left_from_object / base_from_object (the object frame in the camera / arm base frame).
// Failure reasons: fewer than min_markers markers seen in both images is kMarkerNotFound; markers seen but
// not triangulated consistently (epipolar / depth / distances / fit) is kImplausibleTriangulation (both for
// the hand); the hand ok but the object constellation not found or not consistent is kObjectNotFound.
// Quality (0..1) per constellation = (markers used / markers in it) * (1 - fit rms / max_fit_rms_m);
// the frame's quality is min(hand, object) (the hand's when there is no object constellation).
//
// Calibration: the constructor refuses (std::invalid_argument, "field: problem") a calibration that
// validate() refuses, left and right images of different sizes ("right.width: ..."), or a constellation
// with fewer than min_markers markers.
// Units: m, rad, px. Ownership: owns copies of the calibration and config. Not real-time (OpenCV allocates).
// Not thread-safe. Call rate: per stereo frame (30 Hz); about a few ms per 640x480 pair (bench_vision).

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/api/devices/host_messages.hpp"
#include "host/vision/hand_pose.hpp"
#include "host/vision/stereo_calibration.hpp"

namespace gk::host {

struct VisionPipelineConfig {
  Constellation constellation = default_constellation();  // the wrist (hand pose)
  Constellation object;                                   // object markers; empty: no object pose
  int max_blobs_per_colour = 3;
  double max_reprojection_error_px = 2.0;
  double min_depth_m = 0.1;
  double max_depth_m = 5.0;
  double max_distance_error_m = 0.012;  // pairwise marker distance vs the constellation
  double max_fit_rms_m = 0.006;
  int min_markers = 3;
};

enum class FrameFailure : std::uint8_t {
  kNone = 0,
  kMissingImage,
  kCorruptImage,
  kMarkerNotFound,
  kImplausibleTriangulation,
  kObjectNotFound,
};
inline constexpr int kFrameFailureCount = 6;
// "none", "missing-image", "corrupt-image", "marker-not-found", "implausible-triangulation",
// "object-not-found"
const char* to_string(FrameFailure f);

struct MarkerObservation {
  std::string name;
  bool left_seen = false, right_seen = false;
  bool triangulated = false;  // a consistent stereo pair was found
  bool used = false;          // entered the fit
  cv::Point2d left_px{}, right_px{};
  double left_radius_px = 0.0, right_radius_px = 0.0;
  Eigen::Vector3d position_left_m = Eigen::Vector3d::Zero();
  double reprojection_error_px = 0.0;
};

struct VisionFrameResult {
  bool ok = false;
  FrameFailure failure = FrameFailure::kNone;
  std::string detail;  // one line for a failure
  Eigen::Isometry3d left_from_hand = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d base_from_hand = Eigen::Isometry3d::Identity();  // flange in the arm base frame
  std::vector<MarkerObservation> markers;
  int markers_used = 0;
  double fit_rms_m = 0.0;
  double hand_quality = 0.0;
  // Object constellation (config.object not empty): measured when the object fit passed.
  bool object_measured = false;
  Eigen::Isometry3d left_from_object = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d base_from_object = Eigen::Isometry3d::Identity();  // object frame in the arm base frame
  std::vector<MarkerObservation> object_markers;
  int object_markers_used = 0;
  double object_fit_rms_m = 0.0;
  double object_quality = 0.0;
  double quality = 0.0;  // min(hand_quality, object_quality) with an object constellation, else hand_quality
};

struct VisionCounters {
  std::uint64_t frames = 0;
  std::uint64_t measurements = 0;                            // frames with ok
  std::array<std::uint64_t, kFrameFailureCount> failures{};  // indexed by FrameFailure
  std::uint64_t failed(FrameFailure f) const { return failures[static_cast<std::size_t>(f)]; }
};

class VisionPipeline {
 public:
  explicit VisionPipeline(const StereoCalibration& calibration, const VisionPipelineConfig& config = {});

  VisionFrameResult process(const cv::Mat& left_bgr, const cv::Mat& right_bgr);
  // A frame the caller found unusable before the pipeline (e.g. a file that does not decode: kCorruptImage);
  // counted like the pipeline's own failures.
  VisionFrameResult reject(FrameFailure failure, std::string detail);

  const StereoCalibration& calibration() const { return calib_; }
  const VisionPipelineConfig& config() const { return config_; }
  const VisionCounters& counters() const { return counters_; }

 private:
  struct ConstellationFit {
    FrameFailure failure = FrameFailure::kNone;
    std::string detail;
    RigidFit fit;
    int used = 0;
    double quality = 0.0;
  };
  // Steps 2..5 for one constellation; fills *obs (one per marker).
  ConstellationFit fit_constellation(const Constellation& c, const cv::Mat& left, const cv::Mat& right,
                                     const cv::Mat& hsv_l, const cv::Mat& hsv_r,
                                     std::vector<MarkerObservation>* obs) const;
  VisionFrameResult fail(VisionFrameResult r, FrameFailure f, std::string detail);

  StereoCalibration calib_;
  VisionPipelineConfig config_;
  VisionCounters counters_;
};

// "" when the pipeline accepts the calibration, else "field: problem".
std::string check_pipeline_calibration(const StereoCalibration& calibration,
                                       const VisionPipelineConfig& config = {});

// A hal::Pose from an isometry (unit quaternion, w >= 0).
hal::Pose to_hal_pose(const Eigen::Isometry3d& t);
Eigen::Isometry3d from_hal_pose(const hal::Pose& p);

// The host-link message for an ok frame: hand = result.base_from_hand, the given target (base frame),
// capture time on the firmware clock. Empty for a failed frame.
std::optional<hal::VisionMeasurement> to_measurement(const VisionFrameResult& result,
                                                     TimeNs capture_time_fw_ns, const hal::Pose& target);
// Same, with the target from the measured object pose: target = base_from_object * object_from_target
// (object_from_target: the grasp pose in the object frame, from the host's plan). Empty when the frame
// failed or has no object pose.
std::optional<hal::VisionMeasurement> to_measurement(const VisionFrameResult& result,
                                                     TimeNs capture_time_fw_ns,
                                                     const Eigen::Isometry3d& object_from_target);

// Draws the detections on a copy of `bgr` (circles and names of the markers seen in that image; the
// projected flange axes when the fit is ok). left: which image of the pair `bgr` is.
cv::Mat draw_detections(const cv::Mat& bgr, const VisionFrameResult& result,
                        const StereoCalibration& calibration, bool left = true);

}  // namespace gk::host
