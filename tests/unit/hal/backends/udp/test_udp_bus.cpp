// UdpBus over real sockets. Runs only inside tests/support/netns.sh (GK_IN_NETNS=1): multicast must
// never be sent in the host namespace, so outside it every test skips.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include "hal/backends/bus_factory.hpp"
#include "hal/backends/udp/udp_bus.hpp"
#include "tests/support/alloc_guard.hpp"

namespace {

using gk::Status;
using gk::hal::CanFilter;
using gk::hal::CanFrame;
using gk::hal::udp::UdpBus;
using gk::hal::udp::UdpBusConfig;

constexpr std::uint16_t kPort = 43113;

#define REQUIRE_NETNS()                                                                     \
  do {                                                                                      \
    if (std::getenv("GK_IN_NETNS") == nullptr)                                              \
      GTEST_SKIP() << "multicast test: run it through tests/support/netns.sh (ctest does)"; \
  } while (0)

bool wait_readable(int fd, int timeout_ms = 1000) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) == 1;
}

// Receives one frame, waiting up to a second. Returns the receive() status of the last attempt.
Status receive_wait(UdpBus& bus, CanFrame& out, int timeout_ms = 1000) {
  Status s = bus.receive(out);
  for (int i = 0; s == Status::kWouldBlock && i < 10 && wait_readable(bus.fd(), timeout_ms / 10); ++i)
    s = bus.receive(out);
  if (s == Status::kWouldBlock && wait_readable(bus.fd(), timeout_ms)) s = bus.receive(out);
  return s;
}

CanFrame make(std::uint32_t id, std::uint8_t len, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  return f;
}

void open_or_fail(UdpBus& bus, const char* name, std::uint16_t port = kPort,
                  std::string_view group = "239.74.163.2") {
  UdpBusConfig cfg;
  cfg.name = name;
  cfg.port = port;
  cfg.group = group;
  ASSERT_EQ(bus.open(cfg), Status::kOk) << bus.error_text();
}

// A raw sender: bound to `port` like python-can (which sends from its receive port), or ephemeral.
int raw_sender(std::uint16_t bind_port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(bind_port);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  return fd;
}

void raw_send(int fd, const std::vector<std::uint8_t>& bytes, std::uint16_t port = kPort,
              const char* group = "239.74.163.2") {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  ::inet_pton(AF_INET, group, &to.sin_addr);
  ASSERT_EQ(::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(bytes.size()));
}

gk::TimeNs realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return ts.tv_sec * gk::kNsPerS + ts.tv_nsec;
}

TEST(UdpBus, RejectsBadConfig) {
  UdpBus bus;
  UdpBusConfig cfg;
  cfg.group = "10.0.0.1";
  EXPECT_EQ(bus.open(cfg), Status::kInvalid);
  EXPECT_NE(std::strstr(bus.error_text(), "multicast"), nullptr) << bus.error_text();
  cfg.group = "239.74.163";
  EXPECT_EQ(bus.open(cfg), Status::kInvalid);
  cfg.group = "239.74.163.2";
  cfg.name = "a-name-that-is-much-longer-than-31-chars";
  EXPECT_EQ(bus.open(cfg), Status::kInvalid);
  cfg.name = "x";
  cfg.port = 0;
  EXPECT_EQ(bus.open(cfg), Status::kInvalid);
  EXPECT_FALSE(bus.is_open());
  CanFrame f;
  EXPECT_EQ(bus.receive(f), Status::kInvalid);
}

TEST(UdpBus, DeliversToPeersAndDropsOwnEchoes) {
  REQUIRE_NETNS();
  UdpBus a, b;
  open_or_fail(a, "a");
  open_or_fail(b, "b");
  EXPECT_STREQ(b.name(), "b");
  EXPECT_NE(a.send_port(), b.send_port());
  EXPECT_NE(a.send_port(), kPort);
  EXPECT_GE(b.rcvbuf_bytes(), 256 * 1024);

  const gk::TimeNs before = realtime_ns();
  const CanFrame sent[] = {make(0x123, 8), make(0x1ABCDE, 3, true), make(0x7FF, 0)};
  for (const CanFrame& f : sent) ASSERT_EQ(a.send(f, 0), Status::kOk);
  for (const CanFrame& f : sent) {
    CanFrame got;
    ASSERT_EQ(receive_wait(b, got), Status::kOk);
    EXPECT_EQ(got, f);
    EXPECT_GE(got.timestamp_ns, before - gk::ms(1));  // kernel receive time, realtime clock
    EXPECT_LE(got.timestamp_ns, realtime_ns() + gk::ms(1));
  }
  CanFrame none;
  ASSERT_TRUE(wait_readable(a.fd(), 200));          // the echoes did arrive at a...
  EXPECT_EQ(a.receive(none), Status::kWouldBlock);  // ...and were dropped
  EXPECT_EQ(a.own_echoes(), 3u);
  EXPECT_EQ(a.counters().rx_frames.value(), 0u);
  EXPECT_EQ(a.counters().tx_frames.value(), 3u);
  EXPECT_EQ(b.counters().rx_frames.value(), 3u);
  EXPECT_EQ(b.receive(none), Status::kWouldBlock);
}

TEST(UdpBus, ReceivesFromAPythonStyleSenderOnThePortItself) {
  REQUIRE_NETNS();
  UdpBus bus;
  open_or_fail(bus, "b");
  const int fd = raw_sender(kPort);  // python-can binds ("", port) and sends from it
  CanFrame f = make(0x123, 4);
  std::uint8_t buf[gk::hal::udp::kMaxEncodedDatagram];
  const auto n = gk::hal::udp::encode_datagram(f, buf);
  raw_send(fd, std::vector<std::uint8_t>(buf, buf + n.value()));
  CanFrame got;
  ASSERT_EQ(receive_wait(bus, got), Status::kOk);
  EXPECT_EQ(got, f);
  ::close(fd);
}

TEST(UdpBus, CountsAndDropsMalformedDatagrams) {
  REQUIRE_NETNS();
  UdpBus bus;
  open_or_fail(bus, "b");
  const int fd = raw_sender(0);
  raw_send(fd, {0x81, 0xA3, 'f', 'o', 'o', 0xC0});      // unknown key
  raw_send(fd, {0xDE, 0xAD, 0xBE, 0xEF});               // garbage
  raw_send(fd, std::vector<std::uint8_t>(3000, 0x8B));  // larger than the receive buffer: truncated
  raw_send(fd, {0x82, 0xA3, 'd', 'l', 'c', 0x01, 0xA4, 'd', 'a', 't', 'a', 0xC4, 0x00});  // dlc 1, no data
  std::uint8_t buf[gk::hal::udp::kMaxEncodedDatagram];
  const CanFrame good = make(0x42, 2);
  const auto n = gk::hal::udp::encode_datagram(good, buf);
  raw_send(fd, std::vector<std::uint8_t>(buf, buf + n.value()));
  CanFrame got;
  ASSERT_EQ(receive_wait(bus, got), Status::kOk);
  EXPECT_EQ(got, good);
  EXPECT_EQ(bus.counters().rx_malformed.value(), 4u);
  ::close(fd);
}

TEST(UdpBus, AppliesFilters) {
  REQUIRE_NETNS();
  UdpBus a, b;
  open_or_fail(a, "a");
  open_or_fail(b, "b");
  const CanFilter only_0x100[] = {{0x100, 0x700, false, true, false}};
  ASSERT_EQ(b.set_filters(only_0x100), Status::kOk);
  ASSERT_EQ(a.send(make(0x200, 1), 0), Status::kOk);
  ASSERT_EQ(a.send(make(0x100, 1, true), 0), Status::kOk);  // extended: rejected by match_extended
  ASSERT_EQ(a.send(make(0x1F5, 1), 0), Status::kOk);
  CanFrame got;
  ASSERT_EQ(receive_wait(b, got), Status::kOk);
  EXPECT_EQ(got.id, 0x1F5u);
  EXPECT_EQ(b.counters().rx_filtered.value(), 2u);
  std::vector<CanFilter> too_many(gk::hal::kMaxFilters + 1);
  EXPECT_EQ(b.set_filters(too_many), Status::kFull);
  ASSERT_EQ(b.set_filters({}), Status::kOk);
  ASSERT_EQ(a.send(make(0x200, 1), 0), Status::kOk);
  ASSERT_EQ(receive_wait(b, got), Status::kOk);
  EXPECT_EQ(got.id, 0x200u);
}

TEST(UdpBus, GroupsOnOnePortAreSeparateBuses) {
  REQUIRE_NETNS();
  UdpBus a1, b1, b2;
  open_or_fail(a1, "a1", kPort, "239.74.163.2");
  open_or_fail(b1, "b1", kPort, "239.74.163.2");
  open_or_fail(b2, "b2", kPort, "239.74.163.3");
  ASSERT_EQ(a1.send(make(0x1, 1), 0), Status::kOk);
  CanFrame got;
  ASSERT_EQ(receive_wait(b1, got), Status::kOk);
  EXPECT_FALSE(wait_readable(b2.fd(), 100));
  EXPECT_EQ(b2.receive(got), Status::kWouldBlock);
}

TEST(UdpBus, SendRefusesFramesPythonCanWouldReject) {
  REQUIRE_NETNS();
  UdpBus a;
  open_or_fail(a, "a");
  CanFrame bad = make(0x800, 1);  // 12-bit id in a standard frame
  EXPECT_EQ(a.send(bad, 0), Status::kInvalid);
  EXPECT_EQ(a.counters().tx_rejected.value(), 1u);
}

TEST(UdpBus, SendAndReceiveDoNotAllocate) {
  REQUIRE_NETNS();
  UdpBus a, b;
  open_or_fail(a, "a");
  open_or_fail(b, "b");
  CanFrame fd = make(0x321, 64);
  fd.fd = fd.brs = true;
  gk::test::AllocGuard guard;
  int received = 0;
  for (int i = 0; i < 200; ++i) {
    ASSERT_EQ(a.send(fd, 0), Status::kOk);
    CanFrame got;
    while (b.receive(got) == Status::kOk) ++received;
  }
  guard.disarm();
  EXPECT_EQ(guard.allocations(), 0u);
  CanFrame got;
  while (receive_wait(b, got, 100) == Status::kOk) ++received;
  EXPECT_EQ(received, 200);
}

TEST(UdpBus, OpensThroughTheFactory) {
  REQUIRE_NETNS();
  auto a = gk::hal::open_bus("udp://239.74.163.2:43113");
  ASSERT_TRUE(a) << a.error;
  EXPECT_STREQ(a.bus->name(), "udp0");
  gk::hal::BusOptions named;
  named.name = "arm";
  auto b = gk::hal::open_bus("udp://239.74.163.2", named);
  ASSERT_TRUE(b) << b.error;
  EXPECT_STREQ(b.bus->name(), "arm");
  ASSERT_GE(b.poll_fd, 0);
  ASSERT_EQ(a.bus->send(make(0x55, 1), 0), Status::kOk);
  ASSERT_TRUE(wait_readable(b.poll_fd));
  CanFrame got;
  ASSERT_EQ(b.bus->receive(got), Status::kOk);
  EXPECT_EQ(got, make(0x55, 1));
}

}  // namespace
