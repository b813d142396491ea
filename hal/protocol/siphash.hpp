#pragma once
// SipHash-2-4 (Aumasson and Bernstein, "SipHash: a fast short-input PRF", 2012): a keyed 64-bit
// pseudo-random function, used as the message authentication code of the host link
// (hal/protocol/host_link_auth.hpp).
//
// Written here rather than taken from a library so the firmware, which is also meant to build for a
// microcontroller without external libraries, has it: no allocation, no tables, no I/O, constant time in
// the key and data for a given length. Real-time safe; O(n) in the message length.
//
// Conventions of the reference implementation: the key is 16 bytes k0 || k1, each read little-endian;
// the 64-bit result is written little-endian when it goes on a wire.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace gk::proto {

using SipKey = std::array<std::uint8_t, 16>;

std::uint64_t siphash24(const SipKey& key, std::span<const std::uint8_t> message);

}  // namespace gk::proto
