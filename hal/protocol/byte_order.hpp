#pragma once
// Byte packing for wire formats: little/big-endian integers and IEEE-754 floats, plus the
// saturating SI -> wire-integer conversions every codec uses. Header-only, constexpr, no allocation.
// Callers guarantee the pointed-to bytes exist (codecs check frame lengths first).

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "hal/api/can_frame.hpp"

namespace gk::proto {

constexpr std::uint16_t get_u16_le(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint16_t get_u16_be(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
constexpr std::int16_t get_i16_le(const std::uint8_t* p) {
  return static_cast<std::int16_t>(get_u16_le(p));
}
constexpr std::int16_t get_i16_be(const std::uint8_t* p) {
  return static_cast<std::int16_t>(get_u16_be(p));
}
constexpr std::uint32_t get_u32_le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
constexpr std::uint32_t get_u32_be(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}
constexpr std::int32_t get_i32_le(const std::uint8_t* p) {
  return static_cast<std::int32_t>(get_u32_le(p));
}
constexpr float get_f32_le(const std::uint8_t* p) {
  return std::bit_cast<float>(get_u32_le(p));
}
constexpr float get_f32_be(const std::uint8_t* p) {
  return std::bit_cast<float>(get_u32_be(p));
}

constexpr void put_u16_le(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_u16_be(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v & 0xFF);
}
constexpr void put_i16_le(std::uint8_t* p, std::int16_t v) {
  put_u16_le(p, static_cast<std::uint16_t>(v));
}
constexpr void put_i16_be(std::uint8_t* p, std::int16_t v) {
  put_u16_be(p, static_cast<std::uint16_t>(v));
}
constexpr void put_u32_le(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
constexpr void put_u32_be(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * (3 - i))) & 0xFF);
}
constexpr void put_i32_le(std::uint8_t* p, std::int32_t v) {
  put_u32_le(p, static_cast<std::uint32_t>(v));
}
constexpr void put_f32_le(std::uint8_t* p, float v) {
  put_u32_le(p, std::bit_cast<std::uint32_t>(v));
}
constexpr void put_f32_be(std::uint8_t* p, float v) {
  put_u32_be(p, std::bit_cast<std::uint32_t>(v));
}

// A classic data frame with an 11-bit id and `len` zeroed payload bytes.
constexpr hal::CanFrame make_frame(std::uint32_t id, std::uint8_t len) {
  hal::CanFrame f;
  f.id = id & hal::kSffMask;
  f.len = len;
  return f;
}

// A classic remote request frame.
constexpr hal::CanFrame make_rtr(std::uint32_t id, std::uint8_t requested_len = 0) {
  hal::CanFrame f = make_frame(id, requested_len);
  f.rtr = true;
  return f;
}

// True for a classic (non-FD, non-error) 11-bit data frame with exactly `len` bytes.
constexpr bool is_data(const hal::CanFrame& f, std::uint8_t len) {
  return !f.extended && !f.rtr && !f.error && !f.fd && f.len == len;
}
// Same, with len in [min_len, max_len].
constexpr bool is_data_between(const hal::CanFrame& f, std::uint8_t min_len, std::uint8_t max_len) {
  return !f.extended && !f.rtr && !f.error && !f.fd && f.len >= min_len && f.len <= max_len;
}

// Rounds to the nearest integer of T and saturates at T's range; NaN gives 0.
template <typename T>
inline T saturate_round(double v) {
  static_assert(std::numeric_limits<T>::is_integer);
  if (!(v == v)) return T{0};
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<T>::max());
  const double r = std::round(v);
  if (r <= lo) return std::numeric_limits<T>::min();
  if (r >= hi) return std::numeric_limits<T>::max();
  return static_cast<T>(r);
}

// True when v rounds to a value inside T's range (NaN and infinities are false).
template <typename T>
inline bool fits_round(double v) {
  if (!std::isfinite(v)) return false;
  const double r = std::round(v);
  return r >= static_cast<double>(std::numeric_limits<T>::min()) &&
         r <= static_cast<double>(std::numeric_limits<T>::max());
}

}  // namespace gk::proto
