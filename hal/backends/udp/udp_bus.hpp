#pragma once
// UdpBus: the virtual CAN bus shared with python-can 4.1 (`interface='udp_multicast'`) over IPv4 multicast.
// Wire format: hal/backends/udp/datagram.hpp (one msgpack map per datagram).
//
// Sockets (opened once in open()):
//  - receive socket: SO_REUSEADDR, bound to GROUP:PORT, joined to GROUP on the loopback address,
//    IP_MULTICAST_ALL off, SO_RCVBUF enlarged, SO_TIMESTAMPNS, non-blocking;
//  - send socket: bound to 127.0.0.1 on an ephemeral port, IP_MULTICAST_IF pinned to 127.0.0.1,
//    IP_MULTICAST_TTL 1, multicast loop on (other local peers must hear us), non-blocking.
//    Multicast loop also delivers our own sends to our receive socket; those are recognised by their
//    source (127.0.0.1 : our send port) and dropped (counted in own_echoes()). python-can peers send from
//    PORT itself, so they are never mistaken for us; other gripkit buses use other ephemeral ports.
// Multicast never leaves the machine: IP_MULTICAST_IF is loopback and TTL is 1. Still, run tests and
// demos inside tests/support/netns.sh (a private network namespace), never in the host namespace.
//
// Transport is unreliable and unordered across senders (UDP): no arbitration, no bit timing, no ACK.
// Contract (real-time safe after open(): no allocation, no locks, never blocks):
//  - send(): encodes and sendto()s at once; the deadline is not used (nothing is ever queued here).
//    kInvalid for frames python-can would reject, kFull when the socket buffer is full (tx_rejected).
//  - receive(): drains at most kMaxDatagramsPerReceive datagrams per call; drops own echoes, undecodable
//    datagrams (rx_malformed) and filtered frames (rx_filtered); returns kWouldBlock when none is left.
//    frame.timestamp_ns = kernel receive time (SO_TIMESTAMPNS), CLOCK_REALTIME ns, as in candump and
//    python-can (the sender's timestamp is ignored).
//  - error_state() is always error-active (there is no physical layer).
// Not thread-safe: one thread uses a bus.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hal/api/can_bus.hpp"
#include "hal/backends/udp/datagram.hpp"
#include "hal/base/static_vector.hpp"

namespace gk::hal::udp {

inline constexpr std::string_view kDefaultGroup = "239.74.163.2";  // python-can DEFAULT_GROUP_IPv4
inline constexpr std::uint16_t kDefaultPort = 43113;               // python-can default port
inline constexpr std::size_t kMaxNameLen = 31;
inline constexpr int kMaxDatagramsPerReceive = 64;  // bound on work per receive() call

struct UdpBusConfig {
  std::string_view group = kDefaultGroup;  // IPv4 multicast group (224.0.0.0/4), dotted quad
  std::uint16_t port = kDefaultPort;
  std::string_view name = "udp0";  // interface column in logs; at most kMaxNameLen characters
  int rcvbuf_bytes = 4 << 20;      // requested SO_RCVBUF (the kernel may grant less)
};

class UdpBus final : public CanBus {
 public:
  UdpBus() = default;
  ~UdpBus() override;
  UdpBus(const UdpBus&) = delete;
  UdpBus& operator=(const UdpBus&) = delete;

  // Opens both sockets. kInvalid for a bad config, kIoError when a socket call fails; the reason is in
  // error_text(). Not real-time safe (configure time). Calling it twice closes the first sockets.
  Status open(const UdpBusConfig& config);
  void close();
  bool is_open() const { return rx_fd_ >= 0; }

  Status send(const CanFrame& frame, TimeNs deadline_ns) override;
  Status receive(CanFrame& out) override;
  Status set_filters(std::span<const CanFilter> filters) override;
  BusErrorCounters error_state() const override { return {}; }
  const CanBusCounters& counters() const override { return counters_; }
  const char* name() const override { return name_; }

  // File descriptor that becomes readable when a datagram arrives (for poll/epoll in executables).
  int fd() const { return rx_fd_; }
  // Source port of our sends (host order).
  std::uint16_t send_port() const { return tx_port_; }
  // SO_RCVBUF the kernel granted (bytes, as getsockopt reports it).
  int rcvbuf_bytes() const { return rcvbuf_bytes_; }
  // Own sends delivered back by multicast loopback and dropped.
  std::uint32_t own_echoes() const { return own_echoes_.value(); }
  // Reason of the last failed open() (empty when none).
  const char* error_text() const { return error_; }

 private:
  Status fail(Status s, const char* what, int err);

  int rx_fd_ = -1;
  int tx_fd_ = -1;
  std::uint32_t group_be_ = 0;    // network order
  std::uint16_t port_be_ = 0;     // network order
  std::uint16_t tx_port_ = 0;     // host order
  std::uint32_t tx_addr_be_ = 0;  // network order
  int rcvbuf_bytes_ = 0;
  char name_[kMaxNameLen + 1] = "udp0";
  char error_[192] = "";
  StaticVector<CanFilter, kMaxFilters> filters_;
  CanBusCounters counters_;
  Counter own_echoes_;
  alignas(8) std::uint8_t rx_buf_[2048];
  alignas(8) std::uint8_t tx_buf_[kMaxEncodedDatagram];
  alignas(8) std::uint8_t cmsg_buf_[128];
};

}  // namespace gk::hal::udp
