#pragma once
// Run-cost statistics of one module (or the whole tick): count, last, max, mean and a log-linear
// histogram for percentiles (8 sub-buckets per power of two from 64 ns: percentiles within 12.5%).
// The last bucket collects everything above ~134 ms. Fixed size (about 700 bytes), no allocation; record() is
// O(1) and real-time safe.

#include <array>
#include <cstdint>

#include "hal/base/time.hpp"

namespace gk::fw {

class CostStats {
 public:
  static constexpr int kSubBuckets = 8;
  static constexpr int kOctaves = 21;                          // 64 ns .. ~134 ms, above: last bucket
  static constexpr int kBuckets = kSubBuckets * kOctaves + 1;  // + bucket 0 for < 64 ns

  void record(DurationNs cost_ns);
  void reset() { *this = CostStats{}; }

  std::uint64_t count() const { return count_; }
  DurationNs last_ns() const { return last_; }
  DurationNs max_ns() const { return max_; }
  DurationNs mean_ns() const { return count_ ? static_cast<DurationNs>(total_ / count_) : 0; }
  // Upper edge of the bucket holding the p-quantile (p in [0, 1]); 0 with no samples. max_ns() for p = 1.
  DurationNs percentile_ns(double p) const;

  static int bucket_of(DurationNs cost_ns);
  static DurationNs bucket_upper_ns(int bucket);

 private:
  std::uint64_t count_ = 0;
  std::uint64_t total_ = 0;
  DurationNs last_ = 0;
  DurationNs max_ = 0;
  std::array<std::uint32_t, kBuckets> hist_{};
};

}  // namespace gk::fw
