#include "tools/gripkit/bench_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tools/gripkit/png_image.hpp"

namespace gk::tools::bench {

namespace {

constexpr int kW = 1200, kH = 720;
constexpr int kLeft = 100, kRight = 40, kTop = 70, kBottom = 120;
const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kDark(90, 90, 90);

cv::Scalar colour(const std::array<int, 3>& c) {
  return cv::Scalar(c[0], c[1], c[2]);
}

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.5, const cv::Scalar& c = kBlack,
          int thick = 1) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, thick, cv::LINE_AA);
}

void dashed_vline(cv::Mat& img, int x, int y0, int y1, const cv::Scalar& c, int thick = 2) {
  for (int y = y0; y < y1; y += 12) cv::line(img, {x, y}, {x, std::min(y + 7, y1)}, c, thick, cv::LINE_AA);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

void write_latency_png(const std::string& path, const std::string& title,
                       const std::vector<HistogramSeries>& series, double deadline_us) {
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  constexpr int kPerDecade = 24;

  std::uint64_t max_us = 1;
  for (const auto& s : series) max_us = std::max<std::uint64_t>(max_us, s.histogram->max_us());
  const double x_hi = std::ceil(std::log10(static_cast<double>(std::max<std::uint64_t>(max_us + 1, 10))));
  const double x_lo = 0.0;  // 1 us
  const int nbins = static_cast<int>((x_hi - x_lo) * kPerDecade);
  auto x_of = [&](double log_us) {
    return kLeft + static_cast<int>(std::lround((log_us - x_lo) / (x_hi - x_lo) * pw));
  };

  // Counts per log bin; bin b covers [10^(b/k), 10^((b+1)/k)) us; 0 us goes to bin 0, overflow to its max.
  std::vector<std::vector<double>> counts;
  double y_max = 1.0;
  for (const auto& s : series) {
    std::vector<double> c(static_cast<std::size_t>(nbins), 0.0);
    const auto& bins = s.histogram->bins();
    auto add = [&](double us, double n) {
      const double l = us < 1.0 ? 0.0 : std::log10(us);
      const int b = std::clamp(static_cast<int>(std::floor((l - x_lo) * kPerDecade)), 0, nbins - 1);
      c[static_cast<std::size_t>(b)] += n;
    };
    for (std::size_t us = 0; us < bins.size(); ++us)
      if (bins[us]) add(static_cast<double>(us), static_cast<double>(bins[us]));
    if (s.histogram->overflow())
      add(static_cast<double>(s.histogram->max_us()), static_cast<double>(s.histogram->overflow()));
    for (double v : c) y_max = std::max(y_max, v);
    counts.push_back(std::move(c));
  }
  // Log counts from 1 up; empty bins sit on the floor a little below 1, so single samples stay visible.
  const double y_hi = std::max(1.0, std::ceil(std::log10(y_max) + 1e-9));
  constexpr double kFloor = -0.35;
  auto y_of = [&](double count) {
    const double l = count < 1.0 ? kFloor : std::log10(count);
    return kTop + ph - static_cast<int>(std::lround((l - kFloor) / (y_hi - kFloor) * ph));
  };

  // Grid and axes.
  for (int d = 0; d <= static_cast<int>(x_hi); ++d) {
    const int x = x_of(d);
    cv::line(img, {x, kTop}, {x, kTop + ph}, kGrey, 1);
    const std::string label = fmt("%.0f", std::pow(10.0, d));
    text(img, label, {std::min(x - 12, kW - 10 - 11 * static_cast<int>(label.size())), kTop + ph + 22});
    if (d < static_cast<int>(x_hi)) {
      for (int m = 2; m <= 9; ++m) {
        const int xm = x_of(d + std::log10(m));
        cv::line(img, {xm, kTop + ph}, {xm, kTop + ph - 6}, kDark, 1);
      }
    }
  }
  for (int d = 0; d <= static_cast<int>(y_hi); ++d) {
    const int y = y_of(std::pow(10.0, d));
    cv::line(img, {kLeft, y}, {kLeft + pw, y}, kGrey, 1);
    text(img, fmt("%.0f", std::pow(10.0, d)), {kLeft - 70, y + 5});
  }
  cv::rectangle(img, {kLeft, kTop}, {kLeft + pw, kTop + ph}, kBlack, 1);
  text(img, "wake-up latency (us, log scale)", {kLeft + pw / 2 - 130, kTop + ph + 48}, 0.6);
  text(img, "samples per bin (log; empty bins on the floor)", {10, kTop - 12}, 0.5);
  text(img, title, {kLeft, 30}, 0.65, kBlack, 2);

  if (deadline_us > 0) {
    const int x = x_of(std::log10(deadline_us));
    cv::line(img, {x, kTop}, {x, kTop + ph}, kBlack, 2);
    text(img, fmt("period %.0f us", deadline_us), {x + 6, kTop + 18});
  }

  // Series: steps over the log bins.
  for (std::size_t i = 0; i < series.size(); ++i) {
    const cv::Scalar c = colour(series[i].bgr);
    const auto& cnt = counts[i];
    cv::Point prev(x_of(x_lo), y_of(0));
    for (int b = 0; b < nbins; ++b) {
      const int xa = x_of(x_lo + static_cast<double>(b) / kPerDecade);
      const int xb = x_of(x_lo + static_cast<double>(b + 1) / kPerDecade);
      const int y = y_of(cnt[static_cast<std::size_t>(b)]);
      cv::line(img, prev, {xa, y}, c, 2, cv::LINE_AA);
      cv::line(img, {xa, y}, {xb, y}, c, 2, cv::LINE_AA);
      prev = {xb, y};
    }
    const double p99 = series[i].histogram->percentile_us(0.99);
    dashed_vline(img, x_of(std::log10(std::max(p99, 1.0))), kTop, kTop + ph, c);
    const Summary s = series[i].histogram->summary();
    const std::string legend = series[i].label + fmt(": n %.0f", static_cast<double>(s.count)) +
                               fmt(", p50 %.0f", s.p50) + fmt(", p99 %.0f (dashed)", s.p99) +
                               fmt(", p99.9 %.0f", s.p999) + fmt(", max %.0f us", s.max);
    // Legend below the plot (the tail, right, is where the data that matters is).
    const int ly = kH - 8 - static_cast<int>(series.size() - 1 - i) * 16;
    cv::line(img, {kLeft, ly - 5}, {kLeft + 30, ly - 5}, c, 3);
    text(img, legend, {kLeft + 38, ly}, 0.45);
  }
  write_png_image(path, img);
}

void write_line_png(const std::string& path, const std::string& title, const std::string& x_label,
                    const std::string& y_label, const std::vector<LineSeries>& series) {
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  double x_lo = 1e300, x_hi = -1e300, y_hi = 0.0;
  for (const auto& s : series) {
    for (double x : s.x) {
      x_lo = std::min(x_lo, std::log2(x));
      x_hi = std::max(x_hi, std::log2(x));
    }
    for (double y : s.y) y_hi = std::max(y_hi, y);
  }
  if (!(x_hi > x_lo)) x_hi = x_lo + 1;
  // A round upper bound: 1, 2 or 5 x 10^k.
  const double mag = std::pow(10.0, std::floor(std::log10(std::max(y_hi, 1e-9))));
  double top = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    top = m * mag;
    if (top >= y_hi * 1.05) break;
  }
  auto x_of = [&](double x) {
    return kLeft + static_cast<int>(std::lround((std::log2(x) - x_lo) / (x_hi - x_lo) * pw));
  };
  auto y_of = [&](double y) { return kTop + ph - static_cast<int>(std::lround(y / top * ph)); };
  for (int k = 0; k <= 5; ++k) {
    const double y = top * k / 5.0;
    cv::line(img, {kLeft, y_of(y)}, {kLeft + pw, y_of(y)}, kGrey, 1);
    text(img, fmt(top >= 10 ? "%.0f" : "%.1f", y), {kLeft - 60, y_of(y) + 5});
  }
  for (int e = static_cast<int>(std::ceil(x_lo)); e <= static_cast<int>(std::floor(x_hi)); ++e) {
    const double x = std::pow(2.0, e);
    cv::line(img, {x_of(x), kTop}, {x_of(x), kTop + ph}, kGrey, 1);
    text(img, fmt("%.0f", x), {x_of(x) - 18, kTop + ph + 22});
  }
  cv::rectangle(img, {kLeft, kTop}, {kLeft + pw, kTop + ph}, kBlack, 1);
  text(img, x_label, {kLeft + pw / 2 - 120, kH - 40}, 0.6);
  text(img, y_label, {10, kTop - 12}, 0.5);
  text(img, title, {kLeft, 30}, 0.65, kBlack, 2);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    const cv::Scalar c = colour(s.bgr);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const cv::Point p(x_of(s.x[k]), y_of(s.y[k]));
      cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
      if (k > 0) cv::line(img, {x_of(s.x[k - 1]), y_of(s.y[k - 1])}, p, c, 2, cv::LINE_AA);
    }
    const int ly = kTop + 30 + static_cast<int>(i) * 24;
    cv::line(img, {kLeft + 20, ly - 5}, {kLeft + 50, ly - 5}, c, 3);
    text(img, s.label, {kLeft + 58, ly}, 0.5);
  }
  write_png_image(path, img);
}

}  // namespace gk::tools::bench
