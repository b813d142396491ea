#pragma once
// Time on the control path: int64 nanoseconds of a monotonic clock owned by the caller.
// Control code never reads a clock; it is handed a Tick.

#include <cstdint>

namespace gk {

using TimeNs = std::int64_t;      // monotonic nanoseconds
using DurationNs = std::int64_t;  // nanoseconds

constexpr DurationNs kNsPerUs = 1'000;
constexpr DurationNs kNsPerMs = 1'000'000;
constexpr DurationNs kNsPerS = 1'000'000'000;

constexpr DurationNs us(std::int64_t v) {
  return v * kNsPerUs;
}
constexpr DurationNs ms(std::int64_t v) {
  return v * kNsPerMs;
}
constexpr DurationNs seconds(std::int64_t v) {
  return v * kNsPerS;
}
constexpr double to_seconds(DurationNs d) {
  return static_cast<double>(d) * 1e-9;
}
constexpr DurationNs from_seconds(double s) {
  return static_cast<DurationNs>(s * 1e9);
}

// One step of a fixed-rate executive.
struct Tick {
  TimeNs now_ns = 0;         // time at the start of this tick
  DurationNs period_ns = 0;  // nominal period of the rate group
  std::uint64_t index = 0;   // ticks since configure

  constexpr double dt_s() const { return to_seconds(period_ns); }
};

}  // namespace gk
