#pragma once
// PNG figures of `gripkit bench` (OpenCV drawing): latency histograms on log-log axes and simple
// cost-versus-size line plots. Not real-time code. Throws std::runtime_error when the file cannot be written.

#include <array>
#include <string>
#include <vector>

#include "tools/gripkit/bench_stats.hpp"

namespace gk::tools::bench {

struct HistogramSeries {
  std::string label;
  const UsHistogram* histogram = nullptr;
  std::array<int, 3> bgr{0, 0, 0};
};

// Counts per log-spaced bin (24 per decade) of wake-up latency, log-scale counts; a vertical line per
// series at its p99 and a black one at `deadline_us` (the period) when > 0.
void write_latency_png(const std::string& path, const std::string& title,
                       const std::vector<HistogramSeries>& series, double deadline_us);

struct LineSeries {
  std::string label;
  std::vector<double> x, y;
  std::array<int, 3> bgr{0, 0, 0};
};

// y against x on log2 x and linear y axes (cost against source count).
void write_line_png(const std::string& path, const std::string& title, const std::string& x_label,
                    const std::string& y_label, const std::vector<LineSeries>& series);

}  // namespace gk::tools::bench
