#pragma once
// Coloured-ball marker detection in one BGR image: HSV colour segmentation (a hue range that may wrap around
// 0, as red does), a small morphological opening, external contours, and rejection of implausible blobs by
// area, circularity (4 pi A / P^2), fill of the minimum enclosing circle and contact with the image border. A
// blob's centre comes from its contour moments, refined by the centroid of a soft colour-dominance map
// (dominant channels minus the others) inside the enclosing circle (sub-pixel). detect_marker() returns the
// largest passing blob; detect_blobs() every passing blob, largest first (for stereo association). Not
// real-time (OpenCV allocates). Call rate: per camera frame (30 Hz).

#include <vector>

#include <opencv2/core.hpp>

namespace gk::host {

struct MarkerDetectorConfig {
  // OpenCV HSV: H in [0, 180), S and V in [0, 255]. Accepted hue: [hue_min, hue_max], or, when
  // hue_min > hue_max, H >= hue_min or H <= hue_max (red wraps: 170..10).
  int hue_min = 170;
  int hue_max = 10;
  // Channels (BGR bit mask: 1 blue, 2 green, 4 red) that dominate the colour, for the sub-pixel centroid:
  // weight = min(dominant) - max(others). Red 4, green 2, blue 1, yellow 6.
  int dominant_channels = 4;
  int saturation_min = 100;
  int value_min = 60;
  int open_kernel_px = 3;  // 0 or 1: no opening
  double min_area_px = 20.0;
  double max_area_px = 200000.0;
  double min_circularity = 0.70;
  double min_circle_fill = 0.60;  // contour area / area of its minimum enclosing circle
  bool reject_at_border = true;   // a blob touching the image border is cut (its centre is biased)
  double refine_band_px = 2.5;    // half-width of the edge band unmixed by the sub-pixel refinement
};

struct MarkerDetection {
  bool found = false;
  cv::Point2d centre_px{0.0, 0.0};
  double radius_px = 0.0;
  double area_px = 0.0;
  double circularity = 0.0;
  int candidates = 0;  // blobs seen before rejection
};

// Detector presets for the marker colours the simulated camera draws (sim/devices/stereo_camera.hpp).
MarkerDetectorConfig red_marker_config();
MarkerDetectorConfig green_marker_config();
MarkerDetectorConfig blue_marker_config();
MarkerDetectorConfig yellow_marker_config();
// Object-marker colours (sim object_marker_colours()): orange H 11..19, magenta H 144..162, violet H
// 131..141.
MarkerDetectorConfig orange_marker_config();
MarkerDetectorConfig magenta_marker_config();
MarkerDetectorConfig violet_marker_config();

// The colour mask (CV_8U, 255 = in range) used by detect_marker.
cv::Mat colour_mask(const cv::Mat& bgr, const MarkerDetectorConfig& config);
inline cv::Mat red_mask(const cv::Mat& bgr, const MarkerDetectorConfig& config) {
  return colour_mask(bgr, config);
}
MarkerDetection detect_marker(const cv::Mat& bgr, const MarkerDetectorConfig& config = {});
// Every blob that passes the checks, largest first, at most max_blobs; candidates in each = blobs seen.
std::vector<MarkerDetection> detect_blobs(const cv::Mat& bgr, const MarkerDetectorConfig& config,
                                          int max_blobs = 4);
// detect_blobs() on a precomputed HSV image (saves the conversion when several colours are searched).
std::vector<MarkerDetection> detect_blobs_hsv(const cv::Mat& bgr, const cv::Mat& hsv,
                                              const MarkerDetectorConfig& config, int max_blobs = 4);

}  // namespace gk::host
