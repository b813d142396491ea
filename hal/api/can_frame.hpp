#pragma once
// One CAN frame, classic or FD, as every layer of gripkit sees it.
// Plain value type: fixed 64-byte payload, no allocation.

#include <array>
#include <cstdint>
#include <cstring>

#include "hal/base/time.hpp"

namespace gk::hal {

inline constexpr std::uint32_t kSffMask = 0x7FF;       // 11-bit identifier
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFF;  // 29-bit identifier
inline constexpr std::uint8_t kClassicMaxLen = 8;
inline constexpr std::uint8_t kFdMaxLen = 64;

struct CanFrame {
  std::uint32_t id = 0;   // 11 or 29 bits, no flag bits
  bool extended = false;  // 29-bit identifier
  bool rtr = false;       // remote request (classic only)
  bool error = false;     // error frame (id holds the CAN_ERR class bits)
  bool fd = false;        // CAN FD frame
  bool brs = false;       // FD bit-rate switch
  bool esi = false;       // FD error-state indicator
  std::uint8_t len = 0;   // payload bytes: 0..8 classic, FD one of 0..8,12,16,20,24,32,48,64
                          // (for RTR: the requested length, no data)
  std::array<std::uint8_t, kFdMaxLen> data{};
  TimeNs timestamp_ns = 0;  // receive time on the bus clock (0 when unset)

  // Equality of what goes on the wire (timestamp ignored).
  friend bool operator==(const CanFrame& a, const CanFrame& b) {
    return a.id == b.id && a.extended == b.extended && a.rtr == b.rtr && a.error == b.error && a.fd == b.fd &&
           a.brs == b.brs && a.esi == b.esi && a.len == b.len &&
           (a.rtr || std::memcmp(a.data.data(), b.data.data(), a.len) == 0);
  }
};

// FD length for a DLC code 0..15.
constexpr std::uint8_t fd_dlc_to_len(std::uint8_t dlc) {
  constexpr std::uint8_t kTable[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return dlc < 16 ? kTable[dlc] : 64;
}

// Smallest DLC code whose length holds `len` bytes (len <= 64).
constexpr std::uint8_t len_to_fd_dlc(std::uint8_t len) {
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) {
    if (fd_dlc_to_len(dlc) >= len) return dlc;
  }
  return 15;
}

// True when `len` is a length an FD frame can carry exactly.
constexpr bool is_valid_fd_len(std::uint8_t len) {
  return len <= 64 && fd_dlc_to_len(len_to_fd_dlc(len)) == len;
}

// True when the frame is internally consistent (id width, length for its kind, flag combinations).
constexpr bool is_well_formed(const CanFrame& f) {
  if (f.id > (f.extended ? kEffMask : kSffMask) && !f.error) return false;
  if (f.fd) {
    if (f.rtr) return false;
    if (!is_valid_fd_len(f.len)) return false;
  } else {
    if (f.brs || f.esi) return false;
    if (f.len > kClassicMaxLen) return false;
  }
  return true;
}

}  // namespace gk::hal
