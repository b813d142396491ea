#pragma once
// PNG chart of trial statistics: per group one bar per label (its rate) with the Wilson interval as an
// error bar, and the totals last. Not real-time code.

#include <filesystem>

#include "host/dataset/trial_stats.hpp"

namespace gk::host::dataset {

// Writes the chart to `path` (a .png name). Throws std::runtime_error when it cannot be written.
void write_stats_png(const TrialStats& stats, const std::filesystem::path& path);

}  // namespace gk::host::dataset
