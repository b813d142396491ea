#include "tools/gripkit/bench_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using gk::tools::bench::CyclictestResult;
using gk::tools::bench::median;
using gk::tools::bench::nearest_rank;
using gk::tools::bench::parse_cyclictest;
using gk::tools::bench::ratio;
using gk::tools::bench::ratio_spread;
using gk::tools::bench::RatioSpread;
using gk::tools::bench::segment_order;
using gk::tools::bench::summarize;
using gk::tools::bench::Summary;
using gk::tools::bench::UsHistogram;

std::vector<double> one_to(int n) {
  std::vector<double> v;
  for (int i = 1; i <= n; ++i) v.push_back(i);
  return v;
}

TEST(BenchStats, NearestRankOnOneToHundred) {
  const std::vector<double> v = one_to(100);
  EXPECT_EQ(nearest_rank(v, 0.0), 1);
  EXPECT_EQ(nearest_rank(v, 0.5), 50);
  EXPECT_EQ(nearest_rank(v, 0.99), 99);
  EXPECT_EQ(nearest_rank(v, 0.999), 100);
  EXPECT_EQ(nearest_rank(v, 1.0), 100);
  EXPECT_EQ(nearest_rank(one_to(1000), 0.999), 999);
  EXPECT_EQ(nearest_rank({}, 0.5), 0);
}

TEST(BenchStats, SummarizeSortsAndAverages) {
  std::vector<double> v = {5, 1, 4, 2, 3};
  const Summary s = summarize(v);
  EXPECT_EQ(s.count, 5u);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 5);
  EXPECT_EQ(s.p50, 3);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  std::vector<double> none;
  EXPECT_EQ(summarize(none).count, 0u);
  EXPECT_EQ(summarize(none).max, 0);
}

TEST(BenchStats, HistogramTruncatesToWholeMicroseconds) {
  UsHistogram h(100);
  h.add_ns(999);     // 0 us
  h.add_ns(1000);    // 1 us
  h.add_ns(1999);    // 1 us
  h.add_ns(-50);     // clamped: 0 us
  h.add_ns(100000);  // 100 us: overflow (bins are 0..99)
  EXPECT_EQ(h.count(), 5u);
  EXPECT_EQ(h.bins()[0], 2u);
  EXPECT_EQ(h.bins()[1], 2u);
  EXPECT_EQ(h.overflow(), 1u);
  EXPECT_EQ(h.min_us(), 0u);
  EXPECT_EQ(h.max_us(), 100u);
  EXPECT_EQ(h.count_at_or_above(1), 3u);
  EXPECT_EQ(h.count_at_or_above(100), 1u);
  EXPECT_EQ(h.count_at_or_above(1000), 1u);
}

TEST(BenchStats, HistogramPercentilesMatchTheSamples) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> d(3.5, 0.8);
  UsHistogram h(20000);
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i) {
    const auto us = static_cast<std::uint64_t>(d(rng));
    h.add_us(us);
    v.push_back(static_cast<double>(us));
  }
  std::sort(v.begin(), v.end());
  for (double p : {0.0, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0})
    EXPECT_EQ(h.percentile_us(p), nearest_rank(v, p)) << p;
  const Summary s = h.summary();
  EXPECT_EQ(s.min, v.front());
  EXPECT_EQ(s.max, v.back());
}

TEST(BenchStats, PercentileInTheOverflowIsTheMaximum) {
  UsHistogram h(10);
  for (int i = 0; i < 9; ++i) h.add_us(1);
  h.add_us(57);
  EXPECT_EQ(h.percentile_us(0.5), 1);
  EXPECT_EQ(h.percentile_us(0.95), 57);
  EXPECT_EQ(h.percentile_us(1.0), 57);
}

TEST(BenchStats, MergeEqualsAddingEverything) {
  UsHistogram a(50), b(50), all(50);
  for (int i = 0; i < 30; ++i) {
    a.add_us(static_cast<std::uint64_t>(i));
    all.add_us(static_cast<std::uint64_t>(i));
  }
  for (int i = 20; i < 70; ++i) {
    b.add_us(static_cast<std::uint64_t>(i));
    all.add_us(static_cast<std::uint64_t>(i));
  }
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.overflow(), all.overflow());
  EXPECT_EQ(a.bins(), all.bins());
  EXPECT_EQ(a.max_us(), 69u);
  EXPECT_EQ(a.percentile_us(0.99), all.percentile_us(0.99));
  EXPECT_DOUBLE_EQ(a.mean_us(), all.mean_us());
  UsHistogram other(60);
  EXPECT_THROW(a.merge(other), std::invalid_argument);
}

TEST(BenchStats, MergingAnEmptyHistogramKeepsTheMinimum) {
  UsHistogram a(50), empty(50);
  a.add_us(7);
  a.merge(empty);
  EXPECT_EQ(a.min_us(), 7u);
  EXPECT_EQ(empty.min_us(), 0u);
}

TEST(BenchStats, JsonRoundTrip) {
  UsHistogram h(100);
  for (std::uint64_t us : {3u, 3u, 40u, 99u}) h.add_us(us);
  h.add_us(250);
  const UsHistogram back = UsHistogram::from_json(h.to_json());
  EXPECT_EQ(back.count(), h.count());
  EXPECT_EQ(back.overflow(), 1u);
  EXPECT_EQ(back.bins(), h.bins());
  EXPECT_EQ(back.max_us(), 250u);
  EXPECT_EQ(back.percentile_us(0.5), h.percentile_us(0.5));
  // Only non-zero bins are written.
  EXPECT_EQ(h.to_json()["bins"].size(), 3u);
}

const char* kCyclictestJson = R"({
  "file_version": 1,
  "rt_test_version:": "2.40",
  "return_code": 0,
  "sysinfo": {"sysname": "Linux", "realtime": 0},
  "num_threads": 1,
  "thread": {"0": {"histogram": {"19": 1, "35": 6, "36": 2, "900": 1}, "cycles": 12, "min": 19, "max": 2621, "avg": 63.6}}
})";

TEST(BenchStats, ParsesCyclictestJsonAndOverflows) {
  const std::string out = "# Histogram\n000019 000001\n# Total: 000000010\n# Histogram Overflows: 00002\n";
  const CyclictestResult r = parse_cyclictest(kCyclictestJson, out, 1000);
  EXPECT_EQ(r.version, "2.40");
  EXPECT_FALSE(r.realtime_kernel);
  EXPECT_EQ(r.cycles, 12u);
  EXPECT_EQ(r.histogram.count(), 12u);
  EXPECT_EQ(r.histogram.overflow(), 2u);
  EXPECT_EQ(r.histogram.min_us(), 19u);
  EXPECT_EQ(r.histogram.max_us(), 2621u);
  EXPECT_EQ(r.histogram.percentile_us(0.5), 35);
  EXPECT_EQ(r.histogram.percentile_us(0.99), 2621);  // rank 12 is an overflow sample
  EXPECT_EQ(r.histogram.count_at_or_above(1000), 2u);
}

TEST(BenchStats, CyclictestOverflowsFromCyclesWhenStdoutHasNone) {
  const CyclictestResult r = parse_cyclictest(kCyclictestJson, "", 1000);
  EXPECT_EQ(r.histogram.overflow(), 2u);  // 12 cycles - 10 in range
  EXPECT_EQ(r.histogram.count(), 12u);
}

TEST(BenchStats, RejectsWhatIsNotACyclictestResult) {
  EXPECT_THROW(parse_cyclictest("not json", "", 100), std::runtime_error);
  EXPECT_THROW(parse_cyclictest(R"({"thread": {}})", "", 100), std::runtime_error);
  EXPECT_THROW(parse_cyclictest(R"({"thread": {"0": {"histogram": {"x": 1}}}})", "", 100),
               std::runtime_error);
}

TEST(BenchStats, MedianAndRatio) {
  EXPECT_EQ(median({}), 0);
  EXPECT_EQ(median({3, 1, 2}), 2);
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(ratio(3, 2), 1.5);
  EXPECT_EQ(ratio(3, 0), 0);
}

TEST(BenchStats, SegmentOrderIsAbbaForTwoAndBalancedForMore) {
  EXPECT_EQ(segment_order(2, 0), (std::vector<int>{0, 1}));
  EXPECT_EQ(segment_order(2, 1), (std::vector<int>{1, 0}));
  EXPECT_EQ(segment_order(2, 2), (std::vector<int>{1, 0}));
  EXPECT_EQ(segment_order(2, 3), (std::vector<int>{0, 1}));
  EXPECT_EQ(segment_order(2, 4), (std::vector<int>{0, 1}));
  EXPECT_TRUE(segment_order(0, 3).empty());
  for (int k = 1; k <= 4; ++k) {
    std::vector<std::vector<int>> at(static_cast<std::size_t>(k),
                                     std::vector<int>(static_cast<std::size_t>(k), 0));
    for (std::uint64_t seg = 0; seg < static_cast<std::uint64_t>(2 * k); ++seg) {
      const std::vector<int> o = segment_order(k, seg);
      ASSERT_EQ(o.size(), static_cast<std::size_t>(k));
      std::vector<int> sorted = o;
      std::sort(sorted.begin(), sorted.end());
      for (int i = 0; i < k; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i) << "a permutation";
      for (int pos = 0; pos < k; ++pos)
        ++at[static_cast<std::size_t>(o[static_cast<std::size_t>(pos)])][static_cast<std::size_t>(pos)];
    }
    for (const auto& series : at)
      for (int n : series) EXPECT_EQ(n, 2) << "each series twice in each position, k = " << k;
  }
}

// Segment i of a series: `n` samples spread 10..10+n-1 us scaled by `scale`, plus `tail` samples at
// `tail_us`.
UsHistogram segment(int n, double scale, int tail = 0, std::uint64_t tail_us = 0) {
  UsHistogram h(1000);
  for (int i = 0; i < n; ++i) h.add_us(static_cast<std::uint64_t>(std::lround((10 + i) * scale)));
  h.add_us(tail_us, static_cast<std::uint64_t>(tail));
  return h;
}

TEST(BenchStats, RatioSpreadOfASeriesAgainstItselfIsOne) {
  std::vector<UsHistogram> a;
  for (int i = 0; i < 10; ++i) a.push_back(segment(200, 1.0 + 0.1 * i));
  const RatioSpread r = ratio_spread(a, a, 0.99, 500, 7);
  EXPECT_EQ(r.pooled, 1.0);
  EXPECT_EQ(r.segment_median, 1.0);
  EXPECT_EQ(r.segment_p25, 1.0);
  EXPECT_EQ(r.segment_p75, 1.0);
  EXPECT_EQ(r.pooled_ci_low, 1.0);
  EXPECT_EQ(r.pooled_ci_high, 1.0);
  EXPECT_EQ(r.segments, 10u);
  EXPECT_EQ(r.resamples, 500);
}

TEST(BenchStats, RatioSpreadPoolsLikeMergedHistogramsAndBracketsIt) {
  // b: the same segments every time; a: twice b's latencies in 3 of 12 segments, b's in the others.
  std::vector<UsHistogram> a, b;
  for (int i = 0; i < 12; ++i) {
    b.push_back(segment(300, 1.0));
    a.push_back(segment(300, i % 4 == 0 ? 2.0 : 1.0));
  }
  UsHistogram ma(1000), mb(1000);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma.merge(a[i]);
    mb.merge(b[i]);
  }
  const RatioSpread r = ratio_spread(a, b, 0.99, 1000, 3);
  EXPECT_DOUBLE_EQ(r.pooled, ma.percentile_us(0.99) / mb.percentile_us(0.99));
  EXPECT_GT(r.pooled, 1.5) << "the slow segments own the pooled tail";
  EXPECT_EQ(r.segment_median, 1.0) << "but not the median segment";
  EXPECT_EQ(r.segment_p25, 1.0);
  EXPECT_NEAR(r.segment_max, 2.0, 0.02);
  EXPECT_LE(r.pooled_ci_low, r.pooled);
  EXPECT_GE(r.pooled_ci_high, r.pooled);
  EXPECT_LT(r.pooled_ci_low, r.pooled_ci_high)
      << "resampling which segments were slow moves the pooled ratio";
  EXPECT_LT(r.pooled_ci_low, r.pooled) << "resamples with fewer slow segments";
  // Deterministic for a seed.
  const RatioSpread again = ratio_spread(a, b, 0.99, 1000, 3);
  EXPECT_EQ(again.pooled_ci_low, r.pooled_ci_low);
  EXPECT_EQ(again.pooled_ci_high, r.pooled_ci_high);
  EXPECT_EQ(again.median_ci_high, r.median_ci_high);
}

TEST(BenchStats, RatioSpreadHandlesOverflowEmptyAndMismatch) {
  // A tail in the overflow bucket: the quantile is the segment's maximum, as UsHistogram says.
  std::vector<UsHistogram> a = {segment(10, 1.0, 5, 5000)}, b = {segment(10, 1.0, 5, 2500)};
  const RatioSpread r = ratio_spread(a, b, 0.99, 100, 1);
  EXPECT_DOUBLE_EQ(r.pooled, a[0].percentile_us(0.99) / b[0].percentile_us(0.99));
  EXPECT_DOUBLE_EQ(r.pooled, 2.0);
  EXPECT_EQ(ratio_spread({}, {}, 0.99).segments, 0u);
  std::vector<UsHistogram> zero = {UsHistogram(1000)};
  EXPECT_EQ(ratio_spread(a, zero, 0.99, 10).segments, 0u) << "no ratio against an empty segment";
  EXPECT_THROW(ratio_spread(a, {}, 0.99), std::invalid_argument);
}

}  // namespace
