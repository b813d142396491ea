// Fuzzes the host-link decoder. Property: decode never reads out of bounds, and whatever it accepts
// re-encodes (same sequence, freshness and key) to exactly the same bytes (so nothing accepted is
// ambiguous or partially parsed).
// Input byte 0 selects the mode: odd = the harness reseals the message (MAC under the fuzz key, then the
// CRC) so the fuzzer reaches the payload checks; even = bytes are decoded as given (the MAC must hold:
// practically never, which exercises the authentication reject).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "hal/protocol/host_link.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gk::proto::host_link;
  if (size < 1 || size > 4096) return 0;
  std::uint8_t buf[4096];
  const std::size_t n = size - 1;
  std::memcpy(buf, data + 1, n);
  if ((data[0] & 1) != 0) seal(std::span<std::uint8_t>(buf, n), kDefaultKey);
  Message msg;
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf, n), kDefaultKey, msg);
  if (!d.ok()) return 0;
  std::uint8_t again[kMaxMessageBytes];
  const EncodeResult e = encode(msg, d.header.sequence, d.header.freshness, kDefaultKey, again);
  if (!e.ok() || e.bytes != n || std::memcmp(again, buf, n) != 0) std::abort();
  return 0;
}
