// The firmware's host-link endpoint refuses what is not authentic and fresh: a bit-flipped command (CRC
// made valid again), a command under another key, a counter not above the last accepted one, and a
// command recorded in an earlier boot (another session). None is queued, none feeds the host watchdog
// (health().last_rx_ns), each is counted by reason. Heartbeats feed the watchdog and are not queued.
#include <gtest/gtest.h>

#include <vector>

#include "bus_fixture.hpp"
#include "fake_host.hpp"
#include "hal/devices/host_link_endpoint.hpp"
#include "hal/protocol/byte_order.hpp"

namespace gk::hal {
namespace {

namespace hl = proto::host_link;
using test::BusFixture;
using test::FakeHost;

constexpr std::uint32_t kSession = 0x2468ACE0;
constexpr hl::LinkKey kCellKey = {0x3c, 0x9a, 0x5e, 0x0f, 0x7b, 0x1d, 0x48, 0xc6,
                                  0xa2, 0xe4, 0xf0, 0x8d, 0x59, 0xb7, 0x13, 0x6e};

GraspCommand grasp(std::uint32_t id) {
  GraspCommand g;
  g.id = id;
  g.grasp.position_m = {0.4, -0.1, 0.2};
  g.pre_grasp.position_m = {0.4, -0.1, 0.35};
  g.opening_m = 0.05;
  g.force_limit_n = 30.0;
  return g;
}

std::vector<std::uint8_t> sealed(const hl::Message& m, const hl::Freshness& f, const hl::LinkKey& key) {
  std::vector<std::uint8_t> b(hl::kMaxMessageBytes);
  const hl::EncodeResult e = hl::encode(m, 0, f, key, b);
  EXPECT_TRUE(e.ok());
  b.resize(e.bytes);
  return b;
}

class HostLinkSecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fx.add_device(host);
    HostLinkEndpointConfig c;
    c.key = kCellKey;
    c.session = kSession;
    ASSERT_EQ(link.configure(c, fx.fw_bus()), Status::kOk);
    ASSERT_EQ(link.add_routes(fx.dispatcher()), Status::kOk);
    host.key = kCellKey;
    host.session = kSession;
  }
  void run(DurationNs d) {
    fx.run(d, [this](TimeNs now) { link.step(now); });
  }
  std::vector<HostCommand> drain() {
    std::vector<HostCommand> out;
    HostCommand c;
    while (link.receive(c)) out.push_back(c);
    return out;
  }
  std::uint32_t bad_mac() const {
    return link.counters().rejected[static_cast<std::size_t>(hl::Reject::kBadMac)];
  }

  BusFixture fx{"host"};
  FakeHost host{fx};
  HostLinkEndpoint link;
};

TEST_F(HostLinkSecurityTest, AuthenticFreshCommandsAreAccepted) {
  host.send(grasp(1));
  host.send(ResetCommand{2});
  run(ms(40));
  EXPECT_EQ(drain().size(), 2u);
  EXPECT_EQ(link.auth().session, kSession);
  EXPECT_EQ(link.auth().host_counter, 2u);
  EXPECT_GT(link.health().last_rx_ns, 0);
}

TEST_F(HostLinkSecurityTest, BitFlippedCommandIsRefused) {
  std::vector<std::uint8_t> b = sealed(hl::Message{grasp(1)}, {kSession, 1}, kCellKey);
  b[hl::kHeaderBytes + 60] ^= 0x04;  // the opening, say
  proto::put_u16_le(&b[b.size() - 2], hl::crc16_ccitt(std::span<const std::uint8_t>(b.data(), b.size() - 2)));
  host.send_bytes(b);
  run(ms(40));
  EXPECT_TRUE(drain().empty());
  EXPECT_EQ(bad_mac(), 1u);
  EXPECT_EQ(link.auth().bad_mac, 1u);
  EXPECT_EQ(link.last_reject(), hl::Reject::kBadMac);
  EXPECT_EQ(link.health().last_rx_ns, 0);  // a forgery does not feed the host watchdog
  EXPECT_EQ(link.auth().host_counter, 0u);
}

TEST_F(HostLinkSecurityTest, WrongKeyIsRefusedBothWays) {
  host.key = hl::kDefaultKey;
  host.send(grasp(1));
  host.send(Heartbeat{});
  run(ms(40));
  EXPECT_TRUE(drain().empty());
  EXPECT_EQ(link.auth().bad_mac, 2u);
  EXPECT_EQ(link.counters().heartbeats, 0u);
  EXPECT_EQ(link.health().last_rx_ns, 0);
  // The firmware's reports do not authenticate under the wrong key either.
  ASSERT_EQ(link.send(StatusReport{}), Status::kOk);
  run(ms(40));
  EXPECT_EQ(host.bad_mac, 1u);
  EXPECT_EQ(host.statuses, 0u);
  host.key = kCellKey;
  ASSERT_EQ(link.send(StatusReport{}), Status::kOk);
  run(ms(40));
  EXPECT_EQ(host.statuses, 1u);
}

TEST_F(HostLinkSecurityTest, CounterNotAboveTheLastAcceptedIsRefused) {
  const std::vector<std::uint8_t> five = sealed(hl::Message{grasp(5)}, {kSession, 5}, kCellKey);
  host.send_bytes(five);
  host.send_bytes(five);                                                          // duplicate
  host.send_bytes(sealed(hl::Message{grasp(3)}, {kSession, 3}, kCellKey));        // older
  host.send_bytes(sealed(hl::Message{ResetCommand{}}, {kSession, 5}, kCellKey));  // equal
  host.send_bytes(sealed(hl::Message{grasp(6)}, {kSession, 6}, kCellKey));
  run(ms(80));
  const auto cmds = drain();
  ASSERT_EQ(cmds.size(), 2u);
  EXPECT_EQ(std::get<GraspCommand>(cmds[0]).id, 5u);
  EXPECT_EQ(std::get<GraspCommand>(cmds[1]).id, 6u);
  EXPECT_EQ(link.counters().stale_counter, 3u);
  EXPECT_EQ(link.auth().stale_counter, 3u);
  EXPECT_EQ(link.auth().host_counter, 6u);
  EXPECT_EQ(link.health().rx_rejected, 3u);
}

// A session recorded in an earlier boot, replayed into this one: authentic, but not fresh.
TEST_F(HostLinkSecurityTest, CommandsOfAnEarlierBootAreRefused) {
  for (std::uint32_t c = 1; c <= 4; ++c) {
    host.send_bytes(sealed(hl::Message{ResetCommand{c}}, {kSession - 1, c}, kCellKey));
  }
  host.send_bytes(sealed(hl::Message{Heartbeat{}}, {kSession - 1, 5}, kCellKey));
  run(ms(80));
  EXPECT_TRUE(drain().empty());
  EXPECT_EQ(link.counters().wrong_session, 5u);
  EXPECT_EQ(link.auth().wrong_session, 5u);
  EXPECT_EQ(link.auth().host_counter, 0u);
  EXPECT_EQ(link.health().last_rx_ns, 0);
  EXPECT_EQ(link.counters().rx_messages, 0u);
}

TEST_F(HostLinkSecurityTest, HeartbeatsFeedTheWatchdogAndAreNotQueued) {
  host.send(Heartbeat{});
  run(ms(20));
  const TimeNs first = link.health().last_rx_ns;
  EXPECT_GT(first, 0);
  host.send(Heartbeat{});
  run(ms(20));
  EXPECT_GT(link.health().last_rx_ns, first);
  EXPECT_TRUE(drain().empty());
  EXPECT_EQ(link.counters().heartbeats, 2u);
  EXPECT_EQ(link.auth().host_counter, 2u);
}

}  // namespace
}  // namespace gk::hal
