#pragma once
// Statistics of `gripkit bench`: sample summaries (nearest-rank percentiles), the 1 us latency histogram
// that our loop and cyclictest share (same binning, same percentile rule, so their ratio compares like
// with like), and the parser of cyclictest's --json file and histogram summary.
//
// Percentiles are nearest-rank: the p-quantile of n samples is the smallest sample v with at least
// ceil(p n) samples <= v (p = 1: the maximum). In a histogram the value of a bin is its lower edge in us,
// as cyclictest truncates its latencies to whole microseconds; a quantile that falls in the overflow
// bucket (>= max_us) is reported as the largest latency seen.
// Not real-time code, except UsHistogram::add_ns / add_us (no allocation after construction).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace gk::tools::bench {

struct Summary {
  std::uint64_t count = 0;
  double min = 0.0;
  double p50 = 0.0;
  double p99 = 0.0;
  double p999 = 0.0;
  double max = 0.0;
  double mean = 0.0;
};

// Nearest-rank percentile of `sorted` (ascending, non-empty); p in [0, 1].
double nearest_rank(const std::vector<double>& sorted, double p);
// Summary of unsorted samples (sorted in place). An empty vector gives a zero Summary.
Summary summarize(std::vector<double>& samples);
nlohmann::json to_json(const Summary& s, int decimals = 2);

// Latencies in whole microseconds: bins [0, max_us) of 1 us plus an overflow count (>= max_us).
class UsHistogram {
 public:
  explicit UsHistogram(std::uint32_t max_us = 10000);

  // Truncates to whole us (as cyclictest does). Negative values count as 0.
  void add_ns(std::int64_t ns);
  void add_us(std::uint64_t us, std::uint64_t count = 1);
  // Overflow samples whose exact values are unknown (cyclictest reports only their number); `max_us`
  // of the source keeps max() right.
  void add_overflow(std::uint64_t count, std::uint64_t max_us);
  // Adds another histogram of the same max_us (throws std::invalid_argument otherwise).
  void merge(const UsHistogram& other);

  std::uint64_t count() const { return count_; }
  std::uint64_t overflow() const { return overflow_; }
  std::uint32_t max_us_bound() const { return static_cast<std::uint32_t>(bins_.size()); }
  std::uint64_t min_us() const { return count_ ? min_ : 0; }
  std::uint64_t max_us() const { return max_; }
  double mean_us() const { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0; }
  // Nearest-rank percentile in us (see the header comment).
  double percentile_us(double p) const;
  // Samples with a latency >= us.
  std::uint64_t count_at_or_above(std::uint64_t us) const;
  const std::vector<std::uint64_t>& bins() const { return bins_; }
  Summary summary() const;

  // {"max_us", "overflow", "bins": [[us, count], ...] (non-zero bins only)}.
  nlohmann::json to_json() const;
  static UsHistogram from_json(const nlohmann::json& j);

 private:
  std::vector<std::uint64_t> bins_;
  std::uint64_t overflow_ = 0;
  std::uint64_t count_ = 0;
  std::uint64_t sum_ = 0;  // us; overflow samples counted at max_us
  std::uint64_t min_ = UINT64_MAX;
  std::uint64_t max_ = 0;
};

// What one cyclictest run reported.
struct CyclictestResult {
  UsHistogram histogram{10000};
  std::uint64_t cycles = 0;  // from the JSON thread block
  std::uint64_t min_us = 0;
  std::uint64_t max_us = 0;
  double avg_us = 0.0;
  int return_code = 0;
  std::string version;
  bool realtime_kernel = false;  // sysinfo.realtime
};

// Parses the --json=FILE text of cyclictest 2.x (one thread, thread "0") and the stdout of a -q -h run
// ("# Histogram Overflows: 00001"). The histogram gets max_us = the -h value. Throws std::runtime_error
// with one line when the text is not such a result.
CyclictestResult parse_cyclictest(std::string_view json_text, std::string_view stdout_text,
                                  std::uint32_t max_us);

// Ratio a / b, 0 when b is 0.
inline double ratio(double a, double b) {
  return b != 0.0 ? a / b : 0.0;
}
// Median of values (copied); 0 for none.
double median(std::vector<double> values);

// Order of `series` interleaved series in segment `segment` (indices 0..series-1): a rotation by
// segment % series, reversed in every other round of `series` segments. For two series: AB BA BA AB
// (ABBA). In segments 2nk .. 2nk + 2n - 1 (n = series) each series holds each position exactly twice.
std::vector<int> segment_order(int series, std::uint64_t segment);

// How a ratio of p-quantiles of two series, measured in the same segments, spreads over those segments.
// a[i] and b[i] belong to segment i (paired). Segments where b's quantile is 0 have no ratio and are left
// out of the per-segment figures (not of the pooled one).
struct RatioSpread {
  double pooled = 0.0;                          // quantile(all of a) / quantile(all of b): p99_ratio
  double segment_median = 0.0;                  // median of the per-segment ratios
  double segment_p25 = 0.0, segment_p75 = 0.0;  // their interquartile range (nearest rank)
  double segment_min = 0.0, segment_max = 0.0;
  double pooled_ci_low = 0.0, pooled_ci_high = 0.0;  // 95 % bootstrap interval of `pooled`
  double median_ci_low = 0.0, median_ci_high = 0.0;  // 95 % bootstrap interval of `segment_median`
  std::uint64_t segments = 0;                        // with a per-segment ratio
  int resamples = 0;
};
// The bootstrap resamples whole segments with replacement (the pair a[i], b[i] together, so a slow
// minute of the machine stays paired), `resamples` times from `seed` (deterministic); intervals are the
// 2.5 % and 97.5 % nearest-rank values of the resampled statistic. Quantiles as UsHistogram (an overflow
// sample counts at its segment's max_us()). Throws std::invalid_argument when the sizes differ.
RatioSpread ratio_spread(const std::vector<UsHistogram>& a, const std::vector<UsHistogram>& b, double p,
                         int resamples = 2000, std::uint64_t seed = 1);
nlohmann::json to_json(const RatioSpread& r);

}  // namespace gk::tools::bench
