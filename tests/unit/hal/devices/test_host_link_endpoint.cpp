// Host-link endpoint against a host written from the protocol (ISO-TP endpoint + codec): commands in,
// reports out (multi-frame both ways, the largest message included), malformed and wrong-direction
// messages counted and never queued, queue limits, a silent host, sequence gaps.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bus_fixture.hpp"
#include "fake_host.hpp"
#include "hal/devices/host_link_endpoint.hpp"

namespace gk::hal {
namespace {

namespace hl = proto::host_link;
namespace tp = proto::isotp;
using test::BusFixture;
using test::FakeHost;

hal::GraspCommand grasp(std::uint32_t id) {
  hal::GraspCommand g;
  g.id = id;
  g.grasp.position_m = {0.4, -0.1, 0.2};
  g.pre_grasp.position_m = {0.4, -0.1, 0.35};
  g.opening_m = 0.05;
  g.force_limit_n = 30.0;
  g.lift_height_m = 0.1;
  return g;
}

class HostLinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fx.add_device(host);
    ASSERT_EQ(link.configure({}, fx.fw_bus()), Status::kOk);
    ASSERT_EQ(link.add_routes(fx.dispatcher()), Status::kOk);
  }
  std::function<void(TimeNs)> stepper() {
    return [this](TimeNs now) { link.step(now); };
  }
  std::vector<HostCommand> drain() {
    std::vector<HostCommand> out;
    HostCommand c;
    while (link.receive(c)) out.push_back(c);
    return out;
  }

  BusFixture fx{"host"};
  FakeHost host{fx};
  HostLinkEndpoint link;
};

TEST_F(HostLinkTest, CommandsArriveDecodedInOrder) {
  host.send(grasp(7));
  hal::ExploreCommand e;
  e.count = 32;
  e.attractors_m[31] = {0.1, 0.2, 0.3};
  host.send(e);
  host.send(hal::ResetCommand{9});
  fx.run(ms(50), stepper());
  const auto cmds = drain();
  ASSERT_EQ(cmds.size(), 3u);
  const auto* g = std::get_if<GraspCommand>(&cmds[0]);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->id, 7u);
  EXPECT_NEAR(g->grasp.position_m[0], 0.4, 1e-6);
  EXPECT_NEAR(g->force_limit_n, 30.0, 1e-5);
  const auto* x = std::get_if<ExploreCommand>(&cmds[1]);
  ASSERT_NE(x, nullptr);
  EXPECT_EQ(x->count, 32);
  EXPECT_NEAR(x->attractors_m[31][2], 0.3, 1e-6);
  EXPECT_EQ(std::get<ResetCommand>(cmds[2]).token, 9u);
  EXPECT_EQ(link.counters().rx_messages, 3u);
  EXPECT_GT(link.health().last_rx_ns, 0);
  EXPECT_EQ(link.counters().sequence_gaps, 0u);
}

TEST_F(HostLinkTest, ReportsReachTheHostIncludingTheLargestMessage) {
  hal::StatusReport s;
  s.time_ns = 123;
  s.phase = SequencerPhase::kApproach;
  ASSERT_EQ(link.send(s), Status::kOk);
  hal::ContactStream c;
  c.count = kMaxContactsPerBatch;
  for (std::size_t i = 0; i < c.count; ++i) c.contacts[i].fingertip = static_cast<std::uint8_t>(i % 4);
  ASSERT_EQ(link.send(c), Status::kOk);
  hal::FaultReport f;
  f.code = 0x0201;
  ASSERT_EQ(link.send(f), Status::kOk);
  fx.run(ms(60), stepper());
  ASSERT_EQ(host.received.size(), 3u);
  EXPECT_EQ(std::get<hal::StatusReport>(host.received[0]).phase, SequencerPhase::kApproach);
  EXPECT_EQ(std::get<hal::ContactStream>(host.received[1]).count, kMaxContactsPerBatch);
  EXPECT_EQ(std::get<hal::FaultReport>(host.received[2]).code, 0x0201);
  EXPECT_EQ(link.counters().tx_messages, 3u);
  EXPECT_EQ(link.tx_queued(), 0u);
}

TEST_F(HostLinkTest, MalformedAndWrongDirectionMessagesAreCountedNotQueued) {
  host.send(grasp(1), /*corrupt=*/true);
  host.send(hal::StatusReport{});  // firmware -> host type sent by the host
  hal::GraspCommand bad = grasp(2);
  host.send(bad);
  fx.run(ms(40), stepper());
  const auto cmds = drain();
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(std::get<GraspCommand>(cmds[0]).id, 2u);
  EXPECT_EQ(link.counters().rejected[static_cast<std::size_t>(hl::Reject::kBadCrc)], 1u);
  EXPECT_EQ(link.last_reject(), hl::Reject::kBadCrc);
  EXPECT_EQ(link.counters().wrong_direction, 1u);
  EXPECT_EQ(link.health().rx_rejected, 2u);
}

TEST_F(HostLinkTest, ReceiveQueueOverflowIsCounted) {
  for (std::uint32_t i = 0; i < HostLinkEndpoint::kRxQueue + 3; ++i) host.send(hal::ResetCommand{i});
  fx.run(ms(80), stepper());
  EXPECT_EQ(link.counters().rx_overflow, 3u);
  const auto cmds = drain();
  ASSERT_EQ(cmds.size(), HostLinkEndpoint::kRxQueue);
  EXPECT_EQ(std::get<ResetCommand>(cmds[0]).token, 0u);  // the oldest are kept
}

TEST_F(HostLinkTest, SendQueueLimitsAndInvalidReports) {
  hal::Telemetry t;
  for (std::size_t i = 0; i < HostLinkEndpoint::kTxQueue; ++i) ASSERT_EQ(link.send(t), Status::kOk);
  EXPECT_EQ(link.send(t), Status::kFull);
  EXPECT_EQ(link.counters().tx_overflow, 1u);
  hal::ContactStream c;
  c.count = kMaxContactsPerBatch + 1;
  fx.run(ms(50), stepper());
  EXPECT_EQ(link.send(c), Status::kInvalid);
  t.gripper_force_n = NAN;
  EXPECT_EQ(link.send(t), Status::kInvalid);
  EXPECT_EQ(link.counters().tx_invalid, 2u);
}

TEST_F(HostLinkTest, SilentHostMakesMultiFrameTransfersFail) {
  host.listening = false;                               // no flow control comes back
  ASSERT_EQ(link.send(hal::Telemetry{}), Status::kOk);  // 72 bytes: first frame + consecutive frames
  fx.run(ms(1100), stepper());
  EXPECT_EQ(link.counters().tx_failed, 1u);  // N_Bs = 1 s
  EXPECT_GE(link.health().timeouts, 1u);
  host.listening = true;
  ASSERT_EQ(link.send(hal::StatusReport{}), Status::kOk);
  fx.run(ms(50), stepper());
  ASSERT_EQ(host.received.size(), 1u);  // the next report goes through
  EXPECT_NE(std::get_if<hal::StatusReport>(&host.received[0]), nullptr);
}

TEST_F(HostLinkTest, SequenceGapsAreCounted) {
  host.send(hal::ResetCommand{1});
  host.skip_sequence();
  host.send(hal::ResetCommand{2});
  fx.run(ms(30), stepper());
  EXPECT_EQ(link.counters().sequence_gaps, 1u);
  EXPECT_EQ(drain().size(), 2u);
}

}  // namespace
}  // namespace gk::hal
