#include "host/vision/marker_detector.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace gk::host {

namespace {

// The default detector with another hue band (OpenCV hue, 0..180) and dominant-channel mask.
MarkerDetectorConfig hue_band(int hue_min, int hue_max, int dominant_channels) {
  MarkerDetectorConfig c;
  c.hue_min = hue_min;
  c.hue_max = hue_max;
  c.dominant_channels = dominant_channels;
  return c;
}

}  // namespace

MarkerDetectorConfig red_marker_config() {
  return MarkerDetectorConfig{};
}

MarkerDetectorConfig green_marker_config() {
  return hue_band(45, 75, 2);
}
MarkerDetectorConfig blue_marker_config() {
  return hue_band(108, 130, 1);
}
MarkerDetectorConfig yellow_marker_config() {
  return hue_band(22, 36, 6);
}
MarkerDetectorConfig orange_marker_config() {
  return hue_band(11, 19, 4);
}
MarkerDetectorConfig magenta_marker_config() {
  return hue_band(144, 162, 5);
}
MarkerDetectorConfig violet_marker_config() {
  return hue_band(131, 141, 1);
}

namespace {

cv::Mat mask_from_hsv(const cv::Mat& hsv, const MarkerDetectorConfig& c) {
  cv::Mat mask;
  if (c.hue_min <= c.hue_max) {
    cv::inRange(hsv, cv::Scalar(c.hue_min, c.saturation_min, c.value_min), cv::Scalar(c.hue_max, 255, 255),
                mask);
  } else {
    cv::Mat low, high;
    cv::inRange(hsv, cv::Scalar(0, c.saturation_min, c.value_min), cv::Scalar(c.hue_max, 255, 255), low);
    cv::inRange(hsv, cv::Scalar(c.hue_min, c.saturation_min, c.value_min), cv::Scalar(180, 255, 255), high);
    cv::bitwise_or(low, high, mask);
  }
  if (c.open_kernel_px > 1) {
    const cv::Mat k =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(c.open_kernel_px, c.open_kernel_px));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  }
  return mask;
}

cv::Vec3d sample(const cv::Mat& bgr, double x, double y) {
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, bgr.cols - 2);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, bgr.rows - 2);
  const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
  const cv::Vec3b a = bgr.at<cv::Vec3b>(y0, x0), b = bgr.at<cv::Vec3b>(y0, x0 + 1);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(y0 + 1, x0), d = bgr.at<cv::Vec3b>(y0 + 1, x0 + 1);
  cv::Vec3d out;
  for (int k = 0; k < 3; ++k) {
    out[k] = (1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]);
  }
  return out;
}

// Sub-pixel refinement: centroid of the ball's coverage. Inside radius - band: 1; outside radius + band: 0;
// in the edge band each pixel is unmixed along its ray from the centre between the ball's colour (sampled
// band px inside the edge) and whatever lies beyond it (band px outside): coverage = (p - out).(in - out) /
// |in - out|^2. The centroid is then independent of the ball's shading and of the neighbour's colour
// (a blurred edge is a linear mix of the two).
// One pass around (c0, r0); returns the coverage sum (the disc's area, px^2), 0 when nothing was covered.
double refine_pass(const cv::Mat& bgr, const MarkerDetectorConfig& c, double r0, MarkerDetection* d) {
  const double band = c.refine_band_px;
  const cv::Point2d c0 = d->centre_px;
  const int r = static_cast<int>(std::ceil(r0 + band)) + 1;
  const cv::Rect roi =
      cv::Rect(static_cast<int>(c0.x) - r, static_cast<int>(c0.y) - r, 2 * r + 1, 2 * r + 1) &
      cv::Rect(0, 0, bgr.cols, bgr.rows);
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double dx = x - c0.x, dy = y - c0.y;
      const double dist = std::sqrt(dx * dx + dy * dy);
      double w = 0.0;
      if (dist <= r0 - band) {
        w = 1.0;
      } else if (dist < r0 + band) {
        const double ux = dx / std::max(dist, 1e-9), uy = dy / std::max(dist, 1e-9);
        const cv::Vec3d in = sample(bgr, c0.x + ux * (r0 - band), c0.y + uy * (r0 - band));
        const cv::Vec3d out = sample(bgr, c0.x + ux * (r0 + band), c0.y + uy * (r0 + band));
        const cv::Vec3d diff = in - out;
        const double n2 = diff.dot(diff);
        if (n2 < 1.0) {
          w = dist <= r0 ? 1.0 : 0.0;
        } else {
          const cv::Vec3d p(row[x][0], row[x][1], row[x][2]);
          w = std::clamp((p - out).dot(diff) / n2, 0.0, 1.0);
        }
      } else {
        continue;
      }
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  }
  if (sw > 0.0) d->centre_px = {sx / sw, sy / sw};
  return sw;
}

// Two passes: the second around the first's centre and with the radius of its covered area (the contour's
// centre and area are off by a fraction of a pixel where a neighbour's colour passes the mask).
void refine(const cv::Mat& bgr, const MarkerDetectorConfig& c, MarkerDetection* d) {
  double r0 = std::sqrt(std::max(d->area_px, 1.0) / CV_PI) + 0.5;
  for (int pass = 0; pass < 2; ++pass) {
    const double covered = refine_pass(bgr, c, r0, d);
    if (covered <= 0.0) return;
    r0 = std::sqrt(covered / CV_PI);
  }
}

}  // namespace

cv::Mat colour_mask(const cv::Mat& bgr, const MarkerDetectorConfig& c) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  return mask_from_hsv(hsv, c);
}

std::vector<MarkerDetection> detect_blobs_hsv(const cv::Mat& bgr, const cv::Mat& hsv,
                                              const MarkerDetectorConfig& c, int max_blobs) {
  std::vector<MarkerDetection> out;
  if (bgr.empty() || bgr.type() != CV_8UC3 || hsv.size() != bgr.size()) return out;
  const cv::Mat mask = mask_from_hsv(hsv, c);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (const auto& contour : contours) {
    const double area = cv::contourArea(contour);
    if (area < c.min_area_px || area > c.max_area_px) continue;
    const double perimeter = cv::arcLength(contour, true);
    if (perimeter <= 0.0) continue;
    const double circularity = 4.0 * CV_PI * area / (perimeter * perimeter);
    if (circularity < c.min_circularity) continue;
    cv::Point2f circle_centre;
    float circle_radius = 0.0f;
    cv::minEnclosingCircle(contour, circle_centre, circle_radius);
    const double fill =
        area / (CV_PI * static_cast<double>(circle_radius) * static_cast<double>(circle_radius));
    if (fill < c.min_circle_fill) continue;
    // Cut by the image border: the centroid is biased inwards.
    const cv::Rect box = cv::boundingRect(contour);
    if (c.reject_at_border &&
        (box.x <= 0 || box.y <= 0 || box.x + box.width >= bgr.cols || box.y + box.height >= bgr.rows)) {
      continue;
    }
    const cv::Moments m = cv::moments(contour);
    if (m.m00 <= 0.0) continue;
    MarkerDetection d;
    d.found = true;
    d.centre_px = {m.m10 / m.m00, m.m01 / m.m00};
    d.radius_px = static_cast<double>(circle_radius);
    d.area_px = area;
    d.circularity = circularity;
    out.push_back(d);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const MarkerDetection& a, const MarkerDetection& b) { return a.area_px > b.area_px; });
  if (max_blobs >= 0 && out.size() > static_cast<std::size_t>(max_blobs))
    out.resize(static_cast<std::size_t>(max_blobs));
  for (MarkerDetection& d : out) {
    d.candidates = static_cast<int>(contours.size());
    refine(bgr, c, &d);
  }
  return out;
}

std::vector<MarkerDetection> detect_blobs(const cv::Mat& bgr, const MarkerDetectorConfig& c, int max_blobs) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  return detect_blobs_hsv(bgr, hsv, c, max_blobs);
}

MarkerDetection detect_marker(const cv::Mat& bgr, const MarkerDetectorConfig& c) {
  MarkerDetection none;
  if (bgr.empty() || bgr.type() != CV_8UC3) return none;
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const cv::Mat mask = mask_from_hsv(hsv, c);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  none.candidates = static_cast<int>(contours.size());
  const std::vector<MarkerDetection> blobs = detect_blobs_hsv(bgr, hsv, c, 1);
  if (blobs.empty()) return none;
  return blobs.front();
}

}  // namespace gk::host
