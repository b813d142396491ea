#pragma once
// Opens a CanBus from a URI. For executables and tools (configure time: allocates, not real-time).
//
//   udp://GROUP:PORT    python-can udp_multicast bus (hal/backends/udp); GROUP an IPv4 multicast address
//   udp://GROUP         port 43113                    udp://  group 239.74.163.2, port 43113
//   socketcan://IFACE   Linux SocketCAN interface (hal/backends/socketcan), e.g. socketcan://can0
//   inproc:NAME         the in-process bus (hal/backends/inproc): it exists only inside one process, so
//                       open_bus() refuses it; processes such as `gripkit run` create it themselves.
//
// Default bus names (the interface column of candump logs): udp://..:43113+N -> "udpN" (N < 100, else
// "udp<port>"), socketcan://IFACE -> IFACE, inproc:NAME -> NAME.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "hal/api/can_bus.hpp"
#include "hal/base/status.hpp"

namespace gk::hal {

struct BusUri {
  enum class Kind : std::uint8_t { kUdp, kSocketCan, kInproc };
  Kind kind = Kind::kUdp;
  std::string group;       // kUdp: dotted-quad IPv4 multicast group
  std::uint16_t port = 0;  // kUdp
  std::string iface;       // kSocketCan: interface name; kInproc: bus name
};

// Parses `uri`. On failure returns false and sets `error` to one line naming the problem.
bool parse_bus_uri(std::string_view uri, BusUri& out, std::string& error);

// The name a bus gets when none is given (see above).
std::string default_bus_name(const BusUri& uri);

struct BusOptions {
  std::string name;  // interface column in logs; empty: default_bus_name()
};

struct OpenedBus {
  std::unique_ptr<CanBus> bus;  // null on failure
  int poll_fd = -1;             // readable when frames may be pending (poll/epoll), -1 if none
  Status status = Status::kOk;  // kInvalid (bad URI or options), kUnsupported, kIoError, ...
  std::string error;            // one line naming the problem, empty on success
  explicit operator bool() const { return bus != nullptr; }
};

// Parses `uri` and opens the bus it names.
OpenedBus open_bus(std::string_view uri, const BusOptions& options = {});

}  // namespace gk::hal
