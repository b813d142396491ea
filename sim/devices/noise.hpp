#pragma once
// Seeded noise for emulated sensors: the same seed gives the same stream on every platform (no
// std::random_device, no std:: distributions, whose output is implementation-defined).
// xoshiro256** (Blackman & Vigna) expanded from the seed with splitmix64; Gaussian samples by the
// Marsaglia polar method.

#include <cstdint>
#include <string_view>

#include "hal/base/prng.hpp"

namespace gk::sim {

// A seed for one named stream of a run: FNV-1a of `tag` mixed with `base` through splitmix64.
std::uint64_t derive_seed(std::uint64_t base, std::string_view tag);

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed = 0) { reseed(seed); }
  void reseed(std::uint64_t seed);
  std::uint64_t next() { return gen_.next(); }
  double uniform01() { return gen_.uniform01(); }  // [0, 1), 53 bits
  double gaussian(double stddev);                  // N(0, stddev^2); stddev <= 0 gives 0 without drawing

 private:
  Xoshiro256 gen_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace gk::sim
