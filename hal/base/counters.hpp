#pragma once
// Monotonic, saturating error counters. Never wrap, never allocate.

#include <cstdint>
#include <limits>

namespace gk {

class Counter {
 public:
  constexpr void inc(std::uint32_t n = 1) { value_ = (value_ > kMax - n) ? kMax : value_ + n; }
  constexpr std::uint32_t value() const { return value_; }
  constexpr operator std::uint32_t() const { return value_; }  // NOLINT implicit read

 private:
  static constexpr std::uint32_t kMax = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t value_ = 0;
};

}  // namespace gk
