#include "tools/gripkit/learn_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tools/gripkit/png_image.hpp"

namespace gk::tools::learn {

namespace {

constexpr int kPanelW = 640, kH = 640;
constexpr int kLeft = 80, kRight = 24, kTop = 80, kBottom = 200;
const cv::Scalar kBlack(0, 0, 0), kGrey(210, 210, 210);

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.5, int thick = 1) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, thick, cv::LINE_AA);
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

void draw_panel(cv::Mat& img, int x0, const Panel& p) {
  double xl = 0, xh = 1, yl = 0, yh = 1;
  if (!p.unit_square) {
    xl = yl = 1e300;
    xh = yh = -1e300;
    for (const Curve& c : p.curves) {
      for (double v : c.x)
        if (std::isfinite(v)) xl = std::min(xl, v), xh = std::max(xh, v);
      for (double v : c.y)
        if (std::isfinite(v)) yl = std::min(yl, v), yh = std::max(yh, v);
    }
    if (!(xh > xl)) xh = xl + 1;
    if (!(yh > yl)) yh = yl + 1;
    yl = std::min(yl, 0.0);
    yh += 0.05 * (yh - yl);
  }
  const int pw = kPanelW - kLeft - kRight, ph = kH - kTop - kBottom;
  auto px = [&](double x) { return x0 + kLeft + static_cast<int>(std::lround((x - xl) / (xh - xl) * pw)); };
  auto py = [&](double y) { return kTop + ph - static_cast<int>(std::lround((y - yl) / (yh - yl) * ph)); };
  for (int t = 0; t <= 4; ++t) {
    const double fx = xl + (xh - xl) * t / 4.0, fy = yl + (yh - yl) * t / 4.0;
    cv::line(img, {px(fx), kTop}, {px(fx), kTop + ph}, kGrey, 1);
    cv::line(img, {x0 + kLeft, py(fy)}, {x0 + kLeft + pw, py(fy)}, kGrey, 1);
    text(img, number(fx), {px(fx) - 14, kTop + ph + 20}, 0.42);
    text(img, number(fy), {x0 + kLeft - 52, py(fy) + 5}, 0.42);
  }
  cv::rectangle(img, {x0 + kLeft, kTop}, {x0 + kLeft + pw, kTop + ph}, kBlack, 1);
  text(img, p.title, {x0 + kLeft, kTop - 12}, 0.55, 1);
  text(img, p.x_label, {x0 + kLeft + pw / 2 - 40, kTop + ph + 42}, 0.5);
  text(img, p.y_label, {x0 + 8, kTop - 36}, 0.5);
  for (std::size_t i = 0; i < p.curves.size(); ++i) {
    const Curve& c = p.curves[i];
    const cv::Scalar col(c.bgr[0], c.bgr[1], c.bgr[2]);
    for (std::size_t k = 1; k < c.x.size() && k < c.y.size(); ++k) {
      if (!std::isfinite(c.y[k - 1]) || !std::isfinite(c.y[k])) continue;
      if (c.dashed && k % 2 == 0) continue;
      cv::line(img, {px(c.x[k - 1]), py(c.y[k - 1])}, {px(c.x[k]), py(c.y[k])}, col, 2, cv::LINE_AA);
    }
    const int ly = kTop + ph + 70 + static_cast<int>(i) * 20;
    cv::line(img, {x0 + kLeft, ly - 5}, {x0 + kLeft + 28, ly - 5}, col, 3);
    text(img, c.label, {x0 + kLeft + 36, ly}, 0.45);
  }
}

}  // namespace

std::array<int, 3> curve_colour(std::size_t i) {
  static const std::array<std::array<int, 3>, 8> k = {{{40, 40, 40},
                                                       {200, 120, 30},
                                                       {40, 150, 40},
                                                       {30, 30, 210},
                                                       {170, 60, 170},
                                                       {0, 150, 220},
                                                       {140, 140, 0},
                                                       {120, 120, 120}}};
  return k[i % k.size()];
}

void write_panels_png(const std::string& path, const std::string& title, const std::vector<Panel>& panels) {
  cv::Mat img(kH, kPanelW * static_cast<int>(std::max<std::size_t>(1, panels.size())), CV_8UC3,
              cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < panels.size(); ++i) draw_panel(img, static_cast<int>(i) * kPanelW, panels[i]);
  text(img, title, {kLeft, 32}, 0.65, 2);
  write_png_image(path, img);
}

}  // namespace gk::tools::learn
