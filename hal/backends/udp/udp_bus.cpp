// UdpBus: python-can udp_multicast compatible bus over IPv4 multicast on loopback.
#include "hal/backends/udp/udp_bus.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "hal/backends/os/os_util.hpp"

namespace gk::hal::udp {
namespace {

bool parse_ipv4(std::string_view text, std::uint32_t& be) {
  char buf[16];
  if (text.empty() || text.size() >= sizeof buf) return false;
  std::memcpy(buf, text.data(), text.size());
  buf[text.size()] = '\0';
  in_addr a{};
  if (::inet_pton(AF_INET, buf, &a) != 1) return false;
  be = a.s_addr;
  return true;
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

UdpBus::~UdpBus() {
  close();
}

void UdpBus::close() {
  close_fd(rx_fd_);
  close_fd(tx_fd_);
}

Status UdpBus::fail(Status s, const char* what, int err) {
  os::format_os_error(error_, what, err);
  close();
  return s;
}

Status UdpBus::open(const UdpBusConfig& config) {
  close();
  error_[0] = '\0';
  counters_ = CanBusCounters{};
  own_echoes_ = Counter{};
  filters_.clear();

  if (config.name.empty() || config.name.size() > kMaxNameLen)
    return fail(Status::kInvalid, "bus name must have 1..31 characters", 0);
  std::memcpy(name_, config.name.data(), config.name.size());
  name_[config.name.size()] = '\0';

  std::uint32_t group = 0;
  if (!parse_ipv4(config.group, group)) return fail(Status::kInvalid, "group is not an IPv4 address", 0);
  if ((ntohl(group) >> 28) != 0xE)
    return fail(Status::kInvalid, "group is not a multicast address (224.0.0.0/4)", 0);
  if (config.port == 0) return fail(Status::kInvalid, "port must be 1..65535", 0);
  group_be_ = group;
  port_be_ = htons(config.port);
  const std::uint32_t loopback = htonl(INADDR_LOOPBACK);

  // Receive socket.
  rx_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (rx_fd_ < 0) return fail(Status::kIoError, "socket(AF_INET, SOCK_DGRAM)", errno);
  const int one = 1, zero = 0;
  if (::setsockopt(rx_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0)
    return fail(Status::kIoError, "setsockopt(SO_REUSEADDR)", errno);
  // Ask for more than rmem_max first (permitted with CAP_NET_ADMIN), then the capped request.
  if (::setsockopt(rx_fd_, SOL_SOCKET, SO_RCVBUFFORCE, &config.rcvbuf_bytes, sizeof config.rcvbuf_bytes) != 0)
    (void)::setsockopt(rx_fd_, SOL_SOCKET, SO_RCVBUF, &config.rcvbuf_bytes, sizeof config.rcvbuf_bytes);
  socklen_t optlen = sizeof rcvbuf_bytes_;
  (void)::getsockopt(rx_fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf_bytes_, &optlen);
  if (::setsockopt(rx_fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0)
    return fail(Status::kIoError, "setsockopt(SO_TIMESTAMPNS)", errno);
  // Only the group we joined, even if another socket of this process joins other groups.
  (void)::setsockopt(rx_fd_, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero);
  sockaddr_in bind_addr{};
  bind_addr.sin_family = AF_INET;
  bind_addr.sin_port = port_be_;
  bind_addr.sin_addr.s_addr = group_be_;  // only datagrams sent to the group
  if (::bind(rx_fd_, reinterpret_cast<const sockaddr*>(&bind_addr), sizeof bind_addr) != 0)
    return fail(Status::kIoError, "bind(group:port)", errno);
  ip_mreq mreq{};
  mreq.imr_multiaddr.s_addr = group_be_;
  mreq.imr_interface.s_addr = loopback;
  if (::setsockopt(rx_fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0)
    return fail(Status::kIoError, "setsockopt(IP_ADD_MEMBERSHIP on 127.0.0.1)", errno);

  // Send socket.
  tx_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (tx_fd_ < 0) return fail(Status::kIoError, "socket(AF_INET, SOCK_DGRAM)", errno);
  in_addr ifaddr{};
  ifaddr.s_addr = loopback;
  if (::setsockopt(tx_fd_, IPPROTO_IP, IP_MULTICAST_IF, &ifaddr, sizeof ifaddr) != 0)
    return fail(Status::kIoError, "setsockopt(IP_MULTICAST_IF 127.0.0.1)", errno);
  const unsigned char ttl = 1, loop = 1;
  if (::setsockopt(tx_fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) != 0)
    return fail(Status::kIoError, "setsockopt(IP_MULTICAST_TTL)", errno);
  if (::setsockopt(tx_fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0)
    return fail(Status::kIoError, "setsockopt(IP_MULTICAST_LOOP)", errno);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = 0;
  local.sin_addr.s_addr = loopback;
  if (::bind(tx_fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0)
    return fail(Status::kIoError, "bind(127.0.0.1:0)", errno);
  socklen_t len = sizeof local;
  if (::getsockname(tx_fd_, reinterpret_cast<sockaddr*>(&local), &len) != 0)
    return fail(Status::kIoError, "getsockname", errno);
  tx_port_ = ntohs(local.sin_port);
  tx_addr_be_ = local.sin_addr.s_addr;
  return Status::kOk;
}

Status UdpBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) return Status::kFull;
  filters_.clear();
  for (const CanFilter& f : filters) filters_.push_back(f);
  return Status::kOk;
}

Status UdpBus::send(const CanFrame& frame, TimeNs /*deadline_ns*/) {
  if (tx_fd_ < 0) return Status::kInvalid;
  const Expected<std::size_t> n = encode_datagram(frame, tx_buf_);
  if (!n) {
    counters_.tx_rejected.inc();
    return n.status();
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = port_be_;
  to.sin_addr.s_addr = group_be_;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t sent =
        ::sendto(tx_fd_, tx_buf_, *n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    if (sent == static_cast<ssize_t>(*n)) {
      counters_.tx_frames.inc();
      return Status::kOk;
    }
    if (sent < 0 && errno == EINTR) continue;
    counters_.tx_rejected.inc();
    if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) return Status::kFull;
    return Status::kIoError;
  }
  counters_.tx_rejected.inc();
  return Status::kIoError;
}

Status UdpBus::receive(CanFrame& out) {
  if (rx_fd_ < 0) return Status::kInvalid;
  for (int i = 0; i < kMaxDatagramsPerReceive; ++i) {
    sockaddr_in from{};
    iovec iov{rx_buf_, sizeof rx_buf_};
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = cmsg_buf_;
    msg.msg_controllen = sizeof cmsg_buf_;
    const ssize_t n = ::recvmsg(rx_fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return Status::kWouldBlock;
      if (errno == EINTR) continue;
      return Status::kIoError;
    }
    if (from.sin_port == htons(tx_port_) && from.sin_addr.s_addr == tx_addr_be_) {
      own_echoes_.inc();
      continue;
    }
    if ((msg.msg_flags & MSG_TRUNC) != 0) {
      counters_.rx_malformed.inc();
      continue;
    }
    CanFrame frame;
    if (decode_datagram(std::span<const std::uint8_t>(rx_buf_, static_cast<std::size_t>(n)), frame) !=
        Status::kOk) {
      counters_.rx_malformed.inc();
      continue;
    }
    frame.timestamp_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS &&
          c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        frame.timestamp_ns = static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
      }
    }
    if (frame.timestamp_ns == 0) frame.timestamp_ns = os::realtime_now_ns();
    if (frame.error) counters_.error_frames.inc();
    if (!filters_accept(std::span<const CanFilter>(filters_.data(), filters_.size()), frame)) {
      counters_.rx_filtered.inc();
      continue;
    }
    counters_.rx_frames.inc();
    out = frame;
    return Status::kOk;
  }
  return Status::kWouldBlock;
}

}  // namespace gk::hal::udp
