#pragma once
// PNG figures of `gripkit learn` (OpenCV drawing): panels of lines on linear axes, side by side (ROC and
// precision-recall curves, training and validation losses per epoch). Not real-time code. Throws
// std::runtime_error when the file cannot be written.

#include <array>
#include <string>
#include <vector>

namespace gk::tools::learn {

struct Curve {
  std::string label;
  std::vector<double> x, y;
  std::array<int, 3> bgr{0, 0, 0};
  bool dashed = false;
};

struct Panel {
  std::string title, x_label, y_label;
  std::vector<Curve> curves;
  bool unit_square = false;  // axes fixed to [0, 1] x [0, 1] (ROC, precision-recall)
};

void write_panels_png(const std::string& path, const std::string& title, const std::vector<Panel>& panels);

// Distinct line colours, BGR.
std::array<int, 3> curve_colour(std::size_t i);

}  // namespace gk::tools::learn
