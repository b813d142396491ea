// Test helper for tests/interop/can/differential_decode.py: reads one hex-encoded datagram per line
// on stdin and prints, per line, what gk::hal::udp::decode_datagram() makes of it:
//   ok ID EXT RTR ERR FD BRS ESI LEN DATAHEX        (ID hex, flags 0/1, LEN decimal, DATAHEX of LEN bytes)
//   malformed REASON
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "hal/backends/udp/datagram.hpp"

int main() {
  std::string line;
  std::vector<std::uint8_t> bytes;
  while (std::getline(std::cin, line)) {
    bytes.clear();
    for (std::size_t i = 0; i + 1 < line.size(); i += 2)
      bytes.push_back(static_cast<std::uint8_t>(std::stoul(line.substr(i, 2), nullptr, 16)));
    gk::hal::CanFrame f;
    gk::hal::udp::DecodeError e;
    if (gk::hal::udp::decode_datagram(bytes, f, &e) != gk::Status::kOk) {
      std::printf("malformed %s\n", e.reason);
      continue;
    }
    std::printf("ok %X %d %d %d %d %d %d %u ", f.id, f.extended, f.rtr, f.error, f.fd, f.brs, f.esi, f.len);
    const unsigned n = f.rtr ? 0u : f.len;
    for (unsigned i = 0; i < n; ++i) std::printf("%02X", f.data[i]);
    std::printf("\n");
  }
  return 0;
}
