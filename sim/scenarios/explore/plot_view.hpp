#pragma once
// Orthographic panels for the exploration plots (sim/scenarios/explore/explore_plot.cpp and
// tools/bench/plot_tactile_exploration.cpp): which world axes go right and up, the world point at the panel
// centre and the scale; plus the colour of a face label. Header-only, OpenCV drawing helpers (not real-time).

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include <opencv2/core.hpp>

namespace gk::explore {

struct OrthoView {
  int right = 0, up = 1;  // world axes (0 x, 1 y, 2 z) drawn to the right and upwards
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // world point at the panel centre (m)
  double scale = 1000.0;                             // px per m
  cv::Point origin;                                  // top-left of the panel in the image
  cv::Size panel{512, 512};                          // px
  const char* name = "";

  cv::Point px(const Eigen::Vector3d& p) const {
    const double x = (p(right) - centre(right)) * scale, y = (p(up) - centre(up)) * scale;
    return cv::Point(origin.x + panel.width / 2 + static_cast<int>(x),
                     origin.y + panel.height / 2 - static_cast<int>(y));
  }
  // The coordinate along the viewing axis (larger = nearer the viewer for a right-handed pair).
  double depth(const Eigen::Vector3d& p) const { return p(3 - right - up); }
};

// A distinct colour per face label (BGR), cycling through ten.
inline cv::Scalar label_colour(int i) {
  static const std::array<cv::Scalar, 10> c{
      cv::Scalar(200, 120, 40), cv::Scalar(40, 160, 40), cv::Scalar(40, 40, 200),  cv::Scalar(180, 40, 180),
      cv::Scalar(40, 170, 200), cv::Scalar(130, 90, 20), cv::Scalar(20, 110, 160), cv::Scalar(120, 120, 220),
      cv::Scalar(90, 160, 120), cv::Scalar(160, 160, 60)};
  return c[static_cast<std::size_t>(i) % c.size()];
}

}  // namespace gk::explore
