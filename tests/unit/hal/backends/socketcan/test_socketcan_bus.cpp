// SocketCanBus on a real socket. Needs a kernel with AF_CAN and a vcan0 interface
// (`ip link add vcan0 type vcan && ip link set vcan0 mtu 72 up`); otherwise the tests skip with the reason.
#include <gtest/gtest.h>

#include <poll.h>

#include <cstring>

#include "hal/backends/socketcan/socketcan_bus.hpp"

namespace {

using gk::Status;
using gk::hal::CanFilter;
using gk::hal::CanFrame;
using gk::hal::socketcan::SocketCanBus;
using gk::hal::socketcan::SocketCanConfig;

// Opens `bus` on vcan0 or skips the calling test with the reason.
#define OPEN_OR_SKIP(bus)                                                                       \
  do {                                                                                          \
    SocketCanConfig cfg;                                                                        \
    cfg.iface = "vcan0";                                                                        \
    const Status s = (bus).open(cfg);                                                           \
    if (s == Status::kUnsupported || s == Status::kInvalid) GTEST_SKIP() << (bus).error_text(); \
    ASSERT_EQ(s, Status::kOk) << (bus).error_text();                                            \
  } while (0)

TEST(SocketCanBus, OpenReportsWhyItCannot) {
  SocketCanBus bus;
  SocketCanConfig cfg;
  cfg.iface = "gk-no-such-if";
  const Status s = bus.open(cfg);
  EXPECT_NE(s, Status::kOk);
  EXPECT_FALSE(bus.is_open());
  EXPECT_GT(std::strlen(bus.error_text()), 0u);
  if (s == Status::kUnsupported) {
    EXPECT_STREQ(bus.error_text(), "AF_CAN not supported by this kernel (EAFNOSUPPORT)");
    GTEST_SKIP() << bus.error_text();
  }
  EXPECT_EQ(s, Status::kInvalid) << bus.error_text();
  cfg.iface = "an-interface-name-too-long";
  EXPECT_EQ(bus.open(cfg), Status::kInvalid);
}

TEST(SocketCanBus, TwoSocketsOnVcanExchangeFrames) {
  SocketCanBus a, b;
  OPEN_OR_SKIP(a);
  OPEN_OR_SKIP(b);
  EXPECT_STREQ(a.name(), "vcan0");
  CanFrame f;
  f.id = 0x123;
  f.len = 2;
  f.data[0] = 0xAB;
  f.data[1] = 0xCD;
  ASSERT_EQ(a.send(f, 0), Status::kOk);
  pollfd p{b.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 1000), 1);
  CanFrame got;
  ASSERT_EQ(b.receive(got), Status::kOk);
  EXPECT_EQ(got, f);
  EXPECT_GT(got.timestamp_ns, 0);
  EXPECT_EQ(a.receive(got), Status::kWouldBlock);  // own frames are not received
  const CanFilter only_0x200[] = {{0x200, 0x7FF, false, true, false}};
  ASSERT_EQ(b.set_filters(only_0x200), Status::kOk);
  ASSERT_EQ(a.send(f, 0), Status::kOk);
  f.id = 0x200;
  ASSERT_EQ(a.send(f, 0), Status::kOk);
  ASSERT_EQ(::poll(&p, 1, 1000), 1);
  ASSERT_EQ(b.receive(got), Status::kOk);
  EXPECT_EQ(got.id, 0x200u);
  EXPECT_EQ(b.receive(got), Status::kWouldBlock);
  if (a.fd_enabled()) {
    CanFrame fd;
    fd.fd = fd.brs = true;
    fd.id = 0x200;
    fd.len = 64;
    ASSERT_EQ(a.send(fd, 0), Status::kOk);
    ASSERT_EQ(::poll(&p, 1, 1000), 1);
    ASSERT_EQ(b.receive(got), Status::kOk);
    EXPECT_EQ(got, fd);
  }
}

}  // namespace
