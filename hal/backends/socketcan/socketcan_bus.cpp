// SocketCanBus: CAN_RAW socket backend.
#include "hal/backends/socketcan/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "hal/backends/os/os_util.hpp"
#include "hal/backends/socketcan/kernel_frame.hpp"

namespace gk::hal::socketcan {

SocketCanBus::~SocketCanBus() {
  close();
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status SocketCanBus::fail(Status s, const char* what, int err) {
  os::format_os_error(error_text_, what, err);
  close();
  return s;
}

Status SocketCanBus::open(const SocketCanConfig& config) {
  close();
  error_text_[0] = '\0';
  error_ = {};
  counters_ = {};
  fd_enabled_ = false;
  if (config.iface.empty() || config.iface.size() >= IFNAMSIZ)
    return fail(Status::kInvalid, "interface name must have 1..15 characters", 0);
  const std::string_view name = config.name.empty() ? config.iface : config.name;
  if (name.size() > kMaxNameLen) return fail(Status::kInvalid, "bus name must have 1..31 characters", 0);
  std::memcpy(name_, name.data(), name.size());
  name_[name.size()] = '\0';
  char iface[IFNAMSIZ] = {};
  std::memcpy(iface, config.iface.data(), config.iface.size());

  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT)
      return fail(Status::kUnsupported, "AF_CAN not supported by this kernel (EAFNOSUPPORT)", 0);
    return fail(Status::kIoError, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", err);
  }
  const unsigned ifindex = ::if_nametoindex(iface);
  if (ifindex == 0) {
    std::snprintf(error_text_, sizeof error_text_, "no network interface '%s'", iface);
    close();
    return Status::kInvalid;
  }
  if (config.fd) {
    ifreq ifr{};
    std::memcpy(ifr.ifr_name, iface, sizeof iface);
    const int on = 1;
    if (::ioctl(fd_, SIOCGIFMTU, &ifr) == 0 && ifr.ifr_mtu == static_cast<int>(CANFD_MTU) &&
        ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) == 0) {
      fd_enabled_ = true;
    }
  }
  const can_err_mask_t err_mask = kDefaultErrorMask;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0)
    return fail(Status::kIoError, "setsockopt(CAN_RAW_ERR_FILTER)", errno);
  const int one = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0)
    return fail(Status::kIoError, "setsockopt(SO_TIMESTAMPNS)", errno);
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &config.rcvbuf_bytes, sizeof config.rcvbuf_bytes) != 0)
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &config.rcvbuf_bytes, sizeof config.rcvbuf_bytes);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    return fail(Status::kIoError, "bind(AF_CAN)", errno);
  return Status::kOk;
}

Status SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  if (fd_ < 0) return Status::kInvalid;
  if (filters.size() > kMaxFilters) return Status::kFull;
  can_filter k[kMaxFilters];
  std::size_t n = 0;
  for (const CanFilter& f : filters) k[n++] = to_kernel(f);
  if (n == 0) {  // zero kernel filters would receive nothing; the empty list accepts everything
    k[0] = can_filter{0, 0};
    n = 1;
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k, static_cast<socklen_t>(n * sizeof(can_filter))) != 0)
    return Status::kIoError;
  return Status::kOk;
}

Status SocketCanBus::send(const CanFrame& frame, TimeNs /*deadline_ns*/) {
  if (fd_ < 0) return Status::kInvalid;
  if (error_.state == BusErrorState::kBusOff) {
    counters_.tx_rejected.inc();
    return Status::kBusOff;
  }
  canfd_frame k;
  const std::size_t mtu = to_kernel(frame, k);
  if (mtu == 0 || (mtu == CANFD_MTU && !fd_enabled_)) {
    counters_.tx_rejected.inc();
    return Status::kInvalid;
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = ::send(fd_, &k, mtu, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(mtu)) {
      counters_.tx_frames.inc();
      return Status::kOk;
    }
    if (n < 0 && errno == EINTR) continue;
    counters_.tx_rejected.inc();
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) return Status::kFull;
    return Status::kIoError;
  }
  counters_.tx_rejected.inc();
  return Status::kIoError;
}

void SocketCanBus::apply_error_frame(const CanFrame& frame) {
  counters_.error_frames.inc();
  ErrorFrameInfo info;
  if (decode_error_frame(frame, info) != Status::kOk) return;
  if (info.has_counters) {
    error_.tec = info.tec;
    error_.rec = info.rec;
  }
  if (info.has_state) {
    if (info.state == BusErrorState::kBusOff && error_.state != BusErrorState::kBusOff)
      counters_.bus_off_events.inc();
    error_.state = info.state;
  }
}

Status SocketCanBus::receive(CanFrame& out) {
  if (fd_ < 0) return Status::kInvalid;
  for (int i = 0; i < kMaxReadsPerReceive; ++i) {
    canfd_frame k;
    iovec iov{&k, sizeof k};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = cmsg_buf_;
    msg.msg_controllen = sizeof cmsg_buf_;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return Status::kWouldBlock;
      if (errno == EINTR) continue;
      return Status::kIoError;
    }
    CanFrame frame;
    if (from_kernel(k, static_cast<std::size_t>(n), frame) != Status::kOk) {
      counters_.rx_malformed.inc();
      continue;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS &&
          c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        frame.timestamp_ns = static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
      }
    }
    if (frame.timestamp_ns == 0) frame.timestamp_ns = os::realtime_now_ns();
    if (frame.error) apply_error_frame(frame);
    counters_.rx_frames.inc();
    out = frame;
    return Status::kOk;
  }
  return Status::kWouldBlock;
}

}  // namespace gk::hal::socketcan
