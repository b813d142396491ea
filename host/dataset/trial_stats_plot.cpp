// OpenCV chart of the label rates with their intervals.
#include "host/dataset/trial_stats_plot.hpp"

#include <array>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace gk::host::dataset {
namespace {

// Bar colours per label (BGR), kLabels order.
const std::array<cv::Scalar, kLabels.size()> kColours = {cv::Scalar(180, 119, 31), cv::Scalar(14, 127, 255),
                                                         cv::Scalar(44, 160, 44), cv::Scalar(40, 39, 214),
                                                         cv::Scalar(189, 103, 148)};
constexpr int kWidth = 960;
constexpr int kLeft = 330;   // group names
constexpr int kRight = 80;   // rate figures
constexpr int kTop = 70;     // title and legend
constexpr int kBottom = 40;  // axis figures
constexpr int kBar = 12;     // bar height
constexpr int kGroupGap = 18;
constexpr double kFont = 0.45;

int group_height() {
  return static_cast<int>(kLabels.size()) * kBar + kGroupGap;
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale = kFont) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
}

void draw_group(cv::Mat& img, const std::string& name, const LabelRates& rates, int y0) {
  const int plot_w = kWidth - kLeft - kRight;
  const auto x_of = [&](double v) { return kLeft + static_cast<int>(v * plot_w + 0.5); };
  put_text(img, name, {10, y0 + static_cast<int>(kLabels.size()) * kBar / 2});
  put_text(img, "n = " + std::to_string(rates.count),
           {10, y0 + static_cast<int>(kLabels.size()) * kBar / 2 + 16});
  for (std::size_t l = 0; l < kLabels.size(); ++l) {
    const Proportion& p = rates.rates[l];
    const int y = y0 + static_cast<int>(l) * kBar;
    cv::rectangle(img, cv::Point(x_of(0.0), y + 1), cv::Point(x_of(p.rate), y + kBar - 2), kColours[l],
                  cv::FILLED);
    const int yc = y + kBar / 2;
    cv::line(img, {x_of(p.low), yc}, {x_of(p.high), yc}, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::line(img, {x_of(p.low), yc - 3}, {x_of(p.low), yc + 3}, cv::Scalar(0, 0, 0), 1);
    cv::line(img, {x_of(p.high), yc - 3}, {x_of(p.high), yc + 3}, cv::Scalar(0, 0, 0), 1);
    char figure[16];
    std::snprintf(figure, sizeof figure, "%.2f", p.rate);
    put_text(img, figure, {kWidth - kRight + 8, y + kBar - 2}, 0.38);
  }
}

}  // namespace

void write_stats_png(const TrialStats& stats, const std::filesystem::path& path) {
  const int rows = static_cast<int>(stats.groups.size()) + 1;
  const int height = kTop + rows * group_height() + kBottom;
  cv::Mat img(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  put_text(img, "label rates with Wilson 95% intervals", {10, 22}, 0.6);
  int x = kLeft;
  for (std::size_t l = 0; l < kLabels.size(); ++l) {
    cv::rectangle(img, cv::Point(x, 38), cv::Point(x + 12, 50), kColours[l], cv::FILLED);
    put_text(img, to_string(kLabels[l]), {x + 16, 49});
    x += 110;
  }
  const int plot_w = kWidth - kLeft - kRight;
  const int y_end = kTop + rows * group_height();
  for (int t = 0; t <= 4; ++t) {
    const int gx = kLeft + t * plot_w / 4;
    cv::line(img, {gx, kTop - 6}, {gx, y_end}, cv::Scalar(220, 220, 220), 1);
    char figure[8];
    std::snprintf(figure, sizeof figure, "%.2f", 0.25 * t);
    put_text(img, figure, {gx - 14, y_end + 18});
  }
  int y = kTop;
  for (const GroupStats& g : stats.groups) {
    draw_group(img, g.object_id + " / " + to_string(g.source) + " / " + to_string(g.effector), g.labels, y);
    y += group_height();
  }
  draw_group(img, "all trials", stats.total, y);
  bool written = false;
  try {
    written = cv::imwrite(path.string(), img, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception&) {
    written = false;  // e.g. no writer for the file's extension
  }
  if (!written) throw std::runtime_error(path.string() + ": cannot write the PNG");
}

}  // namespace gk::host::dataset
