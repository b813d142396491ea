#pragma once
// Fixed-size log-linear histogram of durations (ns) for per-tick timing statistics: count, min, max, mean
// and percentiles within 1/kSubBuckets of an octave (12.5 %), from 0 ns to ~1 s (above: the last bucket).
// Plain data (about 1.3 KB): copyable as a snapshot. record() is O(1), allocation-free, real-time safe.

#include <array>
#include <cstdint>
#include <limits>

#include "hal/base/time.hpp"

namespace gk::hal {

class LatencyHistogram {
 public:
  static constexpr int kSubBuckets = 8;
  static constexpr int kOctaves = 24;  // 64 ns << 24 = ~1.07 s
  static constexpr int kBuckets = 1 + kSubBuckets * kOctaves + 1;

  void record(DurationNs d) {
    if (d < 0) d = 0;
    ++count_;
    total_ += static_cast<std::uint64_t>(d);
    if (d > max_) max_ = d;
    if (d < min_) min_ = d;
    ++hist_[static_cast<std::size_t>(bucket_of(d))];
  }
  void reset() { *this = LatencyHistogram{}; }

  std::uint64_t count() const { return count_; }
  DurationNs max_ns() const { return count_ ? max_ : 0; }
  DurationNs min_ns() const { return count_ ? min_ : 0; }
  DurationNs mean_ns() const { return count_ ? static_cast<DurationNs>(total_ / count_) : 0; }
  // Upper (exclusive) edge of the bucket [lower, upper) holding the p-quantile (p in [0, 1]), capped at
  // max_ns(); 0 with no samples.
  DurationNs percentile_ns(double p) const {
    if (count_ == 0) return 0;
    if (p >= 1.0) return max_;
    const auto want = static_cast<std::uint64_t>(p * static_cast<double>(count_)) + 1;
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += hist_[static_cast<std::size_t>(b)];
      if (seen >= want) {
        const DurationNs up = upper_ns(b);
        return up < max_ ? up : max_;
      }
    }
    return max_;
  }

  static int bucket_of(DurationNs d) {
    if (d < 64) return 0;
    int octave = 0;
    auto v = static_cast<std::uint64_t>(d) >> 6;
    while (v >= 2 && octave < kOctaves) {
      v >>= 1;
      ++octave;
    }
    if (octave >= kOctaves) return kBuckets - 1;
    const DurationNs base = DurationNs{64} << octave;
    const int sub = static_cast<int>((d - base) * kSubBuckets / base);
    return 1 + octave * kSubBuckets + (sub < kSubBuckets ? sub : kSubBuckets - 1);
  }
  static DurationNs upper_ns(int bucket) {
    if (bucket <= 0) return 64;
    if (bucket >= kBuckets - 1) return std::numeric_limits<DurationNs>::max();
    const int octave = (bucket - 1) / kSubBuckets, sub = (bucket - 1) % kSubBuckets;
    const DurationNs base = DurationNs{64} << octave;
    return base + base * (sub + 1) / kSubBuckets;
  }

 private:
  std::uint64_t count_ = 0;
  std::uint64_t total_ = 0;
  DurationNs max_ = 0;
  DurationNs min_ = std::numeric_limits<DurationNs>::max();
  std::array<std::uint32_t, kBuckets> hist_{};
};

}  // namespace gk::hal
