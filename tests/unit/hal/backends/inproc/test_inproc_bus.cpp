#include <gtest/gtest.h>

#include <bit>
#include <memory>
#include <string>
#include <vector>

#include "hal/api/can_timing.hpp"
#include "hal/backends/inproc/inproc_bus.hpp"
#include "hal/protocol/candump.hpp"
#include "tests/support/alloc_guard.hpp"

namespace gk::hal::inproc {
namespace {

CanFrame sff(std::uint32_t id, std::uint8_t len = 8, std::uint8_t fill = 0) {
  CanFrame f;
  f.id = id;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

CanFrame eff(std::uint32_t id, std::uint8_t len = 8) {
  CanFrame f = sff(0, len);
  f.id = id;
  f.extended = true;
  return f;
}

struct StringLog final : BusLogSink {
  std::string text;
  std::size_t lines = 0;
  void write_line(std::string_view line) override {
    text.append(line);
    text += '\n';
    ++lines;
  }
};

std::vector<CanFrame> drain(InprocEndpoint& ep) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (ep.receive(f) == Status::kOk) out.push_back(f);
  return out;
}

// ------------------------------------------------------------------------------------ arbitration

TEST(InprocArbitration, LowestIdentifierWins) {
  InprocBus bus;
  InprocEndpoint a(bus, {.name = "a"}), b(bus, {.name = "b"}), c(bus, {.name = "c"}), rx(bus, {.name = "rx"});
  ASSERT_EQ(a.send(sff(0x300), kNoDeadline), Status::kOk);
  ASSERT_EQ(b.send(sff(0x100), kNoDeadline), Status::kOk);
  ASSERT_EQ(c.send(sff(0x200), kNoDeadline), Status::kOk);
  ASSERT_EQ(bus.advance_to(ms(1)), Status::kOk);
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x100u);
  EXPECT_EQ(got[1].id, 0x200u);
  EXPECT_EQ(got[2].id, 0x300u);
  // Nobody hears its own frame without loopback.
  EXPECT_EQ(drain(b).size(), 2u);
}

TEST(InprocArbitration, StandardBeatsExtendedWithTheSameBase) {
  InprocBus bus;
  InprocEndpoint a(bus), b(bus), c(bus), d(bus), rx(bus);
  CanFrame rtr = sff(0x123, 0);
  rtr.rtr = true;
  ASSERT_EQ(a.send(eff(0x123u << 18), kNoDeadline), Status::kOk);              // base 0x123, extended
  ASSERT_EQ(b.send(rtr, kNoDeadline), Status::kOk);                            // base 0x123, SFF remote
  ASSERT_EQ(c.send(eff((0x122u << 18) | 0x3FFFF), kNoDeadline), Status::kOk);  // lower base wins first
  ASSERT_EQ(d.send(sff(0x123), kNoDeadline), Status::kOk);                     // SFF data beats SFF remote
  ASSERT_EQ(bus.advance_to(ms(2)), Status::kOk);
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_TRUE(got[0].extended);
  EXPECT_EQ(got[0].id, (0x122u << 18) | 0x3FFFF);
  EXPECT_FALSE(got[1].extended);
  EXPECT_FALSE(got[1].rtr);
  EXPECT_TRUE(got[2].rtr);
  EXPECT_TRUE(got[3].extended);
  EXPECT_EQ(got[3].id, 0x123u << 18);
}

TEST(InprocArbitration, ClassicBeatsFdWithTheSameId) {
  InprocBus bus;
  InprocEndpoint a(bus), b(bus), rx(bus);
  CanFrame fd = sff(0x0AB, 12);
  fd.fd = true;
  ASSERT_EQ(a.send(fd, kNoDeadline), Status::kOk);
  ASSERT_EQ(b.send(sff(0x0AB), kNoDeadline), Status::kOk);
  bus.advance_to(ms(1));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_FALSE(got[0].fd);
  EXPECT_TRUE(got[1].fd);
}

TEST(InprocArbitration, FifoKeepsOrderPriorityReorders) {
  for (const TxOrder order : {TxOrder::kFifo, TxOrder::kPriority}) {
    InprocBus bus;
    InprocEndpoint tx(bus, {.tx_order = order}), rx(bus);
    ASSERT_EQ(tx.send(sff(0x300), kNoDeadline), Status::kOk);
    ASSERT_EQ(tx.send(sff(0x100), kNoDeadline), Status::kOk);
    ASSERT_EQ(tx.send(sff(0x200), kNoDeadline), Status::kOk);
    bus.advance_to(ms(1));
    const auto got = drain(rx);
    ASSERT_EQ(got.size(), 3u);
    if (order == TxOrder::kFifo) {
      EXPECT_EQ(got[0].id, 0x300u);
      EXPECT_EQ(got[1].id, 0x100u);
      EXPECT_EQ(got[2].id, 0x200u);
    } else {
      EXPECT_EQ(got[0].id, 0x100u);
      EXPECT_EQ(got[1].id, 0x200u);
      EXPECT_EQ(got[2].id, 0x300u);
    }
  }
}

TEST(InprocArbitration, FrameQueuedDuringTransmissionWaitsForTheEnd) {
  InprocBus bus;
  InprocEndpoint a(bus), b(bus), rx(bus);
  ASSERT_EQ(a.send(sff(0x500), kNoDeadline), Status::kOk);
  bus.advance_to(us(10));
  EXPECT_TRUE(bus.busy());
  ASSERT_EQ(b.send(sff(0x001), kNoDeadline), Status::kOk);  // higher priority, but too late
  bus.advance_to(ms(1));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x500u);
  EXPECT_EQ(got[0].timestamp_ns, us(135));
  EXPECT_EQ(got[1].id, 0x001u);
  EXPECT_EQ(got[1].timestamp_ns, us(270));
}

TEST(InprocArbitration, IdleBusStartsAtTheSendTime) {
  InprocBus bus;
  InprocEndpoint a(bus), rx(bus);
  bus.advance_to(ms(5));
  ASSERT_EQ(a.send(sff(0x10), kNoDeadline), Status::kOk);
  bus.advance_to(ms(6));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].timestamp_ns, ms(5) + us(135));
}

// ----------------------------------------------------------------------------------------- timing

TEST(InprocTiming, ThreeClassicFramesAtOneMegabit) {
  InprocBus bus;  // 1 Mbit/s
  InprocEndpoint tx(bus), rx(bus);
  for (std::uint32_t id : {0x10u, 0x11u, 0x12u}) ASSERT_EQ(tx.send(sff(id), kNoDeadline), Status::kOk);
  bus.advance_to(us(135) - 1);
  EXPECT_EQ(rx.rx_pending(), 0u);
  bus.advance_to(us(135));
  EXPECT_EQ(rx.rx_pending(), 1u);
  bus.advance_to(ms(1));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].timestamp_ns, us(135));
  EXPECT_EQ(got[1].timestamp_ns, us(270));
  EXPECT_EQ(got[2].timestamp_ns, us(405));
  EXPECT_EQ(tx.counters().tx_frames.value(), 3u);
  EXPECT_EQ(rx.counters().rx_frames.value(), 3u);
}

TEST(InprocTiming, RemoteExtendedAndSlowerBitrate) {
  {
    InprocBus bus;
    InprocEndpoint tx(bus), rx(bus);
    CanFrame rtr = sff(0x80, 8);
    rtr.rtr = true;  // no data on the wire: 55 bits
    tx.send(rtr, kNoDeadline);
    tx.send(eff(0x18FF1234), kNoDeadline);  // 160 bits
    bus.advance_to(ms(1));
    const auto got = drain(rx);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].timestamp_ns, us(55));
    EXPECT_EQ(got[1].timestamp_ns, us(55 + 160));
  }
  {
    InprocBus bus({.rates = {.nominal_bps = 500'000, .data_bps = 500'000}});
    InprocEndpoint tx(bus), rx(bus);
    tx.send(sff(0x1, 6), kNoDeadline);  // 115 bits at 2 us
    bus.advance_to(ms(1));
    const auto got = drain(rx);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].timestamp_ns, us(230));
  }
}

TEST(InprocTiming, FdWithBitRateSwitch) {
  InprocBus bus({.rates = {.nominal_bps = 1'000'000, .data_bps = 5'000'000}});
  InprocEndpoint tx(bus), rx(bus);
  CanFrame fd = sff(0x123, 64);
  fd.fd = true;
  fd.brs = true;
  // Arbitration phase 19 + 13 = 32 bits at 1 Mbit/s; data phase 1+4+512 stuffed to 646, CRC field 25
  // with 7 fixed stuff bits = 678 bits at 5 Mbit/s (135.6 us). Total 167.6 us (reference: ~169 us).
  ASSERT_EQ(tx.send(fd, kNoDeadline), Status::kOk);
  fd.brs = false;  // the same frame without BRS: all 710 bits at 1 Mbit/s
  ASSERT_EQ(tx.send(fd, kNoDeadline), Status::kOk);
  bus.advance_to(ms(2));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].timestamp_ns, 167'600);
  EXPECT_TRUE(got[0].brs);
  EXPECT_EQ(got[1].timestamp_ns, 167'600 + 710'000);
  EXPECT_EQ(got[0].len, 64);
  EXPECT_EQ(got[0].data[63], 63);
}

TEST(InprocTiming, ClassicOnlyBusRejectsFd) {
  InprocBus bus({.fd_capable = false});
  InprocEndpoint tx(bus);
  CanFrame fd = sff(0x1, 8);
  fd.fd = true;
  EXPECT_EQ(tx.send(fd, kNoDeadline), Status::kUnsupported);
  EXPECT_EQ(tx.counters().tx_rejected.value(), 1u);
}

// --------------------------------------------------------------------------- filters, loopback, send

TEST(InprocEndpoint, FiltersAndCounters) {
  InprocBus bus;
  InprocEndpoint tx(bus), rx(bus), inv(bus), ext_only(bus);
  const CanFilter f1[] = {{.id = 0x100, .mask = 0x700}};
  ASSERT_EQ(rx.set_filters(f1), Status::kOk);
  const CanFilter f2[] = {{.id = 0x100, .mask = 0x700, .invert = true}};
  ASSERT_EQ(inv.set_filters(f2), Status::kOk);
  const CanFilter f3[] = {{.id = 0, .mask = 0, .extended = true, .match_extended = true}};
  ASSERT_EQ(ext_only.set_filters(f3), Status::kOk);
  tx.send(sff(0x123), kNoDeadline);
  tx.send(sff(0x223), kNoDeadline);
  tx.send(eff(0x1ABCD), kNoDeadline);
  bus.advance_to(ms(1));
  const auto a = drain(rx);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].id, 0x123u);
  EXPECT_EQ(rx.counters().rx_filtered.value(), 2u);
  const auto b = drain(inv);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].id, 0x223u);
  const auto c = drain(ext_only);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_TRUE(c[0].extended);

  std::vector<CanFilter> too_many(kMaxFilters + 1);
  EXPECT_EQ(rx.set_filters(too_many), Status::kInvalid);
  EXPECT_EQ(rx.set_filters({}), Status::kOk);  // empty accepts everything
}

TEST(InprocEndpoint, LoopbackDeliversOwnFrames) {
  InprocBus bus;
  InprocEndpoint tx(bus, {.loopback = true}), rx(bus);
  tx.send(sff(0x42), kNoDeadline);
  bus.advance_to(ms(1));
  const auto own = drain(tx);
  ASSERT_EQ(own.size(), 1u);
  EXPECT_EQ(own[0].id, 0x42u);
  EXPECT_EQ(own[0].timestamp_ns, us(135));
  EXPECT_EQ(drain(rx).size(), 1u);
  tx.set_loopback(false);
  tx.send(sff(0x42), kNoDeadline);
  bus.advance_to(ms(2));
  EXPECT_TRUE(drain(tx).empty());
}

TEST(InprocEndpoint, SendValidation) {
  InprocBus bus;
  InprocEndpoint tx(bus);
  CanFrame bad = sff(0x800);  // 12-bit id in a standard frame
  EXPECT_EQ(tx.send(bad, kNoDeadline), Status::kInvalid);
  CanFrame err = sff(0x80);
  err.error = true;
  EXPECT_EQ(tx.send(err, kNoDeadline), Status::kInvalid);
  EXPECT_EQ(tx.counters().tx_rejected.value(), 2u);
  bus.advance_to(ms(1));
  EXPECT_EQ(tx.send(sff(0x1), ms(1) - 1), Status::kTimeout);
  EXPECT_EQ(tx.counters().tx_deadline_miss.value(), 1u);
  EXPECT_EQ(tx.send(sff(0x1), ms(1)), Status::kOk);  // a deadline of now is still in time
  CanFrame out;
  EXPECT_EQ(tx.receive(out), Status::kWouldBlock);
  EXPECT_STREQ(tx.name(), "node");
  EXPECT_EQ(bus.advance_to(0), Status::kInvalid);  // time only moves forward
}

TEST(InprocEndpoint, TransmitQueueOverflow) {
  InprocBus bus;
  InprocEndpoint tx(bus), rx(bus);
  for (std::size_t i = 0; i < kTxQueueDepth; ++i) ASSERT_EQ(tx.send(sff(0x100), kNoDeadline), Status::kOk);
  EXPECT_EQ(tx.send(sff(0x100), kNoDeadline), Status::kFull);
  EXPECT_EQ(tx.counters().tx_rejected.value(), 1u);
  EXPECT_EQ(tx.tx_pending(), kTxQueueDepth);
  bus.advance_to(us(135) * kTxQueueDepth);
  EXPECT_EQ(tx.tx_pending(), 0u);
  EXPECT_EQ(rx.rx_pending(), kTxQueueDepth);
}

TEST(InprocEndpoint, ReceiveQueueOverflow) {
  InprocBus bus;
  InprocEndpoint tx(bus), rx(bus), reader(bus);
  std::size_t sent = 0;
  while (sent < kRxQueueDepth + 5) {
    while (sent < kRxQueueDepth + 5 &&
           tx.send(sff(0x100, 8, static_cast<std::uint8_t>(sent)), kNoDeadline) == Status::kOk) {
      ++sent;
    }
    bus.advance_by(ms(1));
    drain(reader);
  }
  bus.advance_by(ms(5));
  EXPECT_EQ(rx.rx_pending(), kRxQueueDepth);
  EXPECT_EQ(rx.counters().rx_overflow.value(), 5u);
  const auto got = drain(rx);
  EXPECT_EQ(got.front().data[0], 0);  // the oldest are kept, the newest dropped (socket semantics)
  EXPECT_EQ(reader.counters().rx_overflow.value(), 0u);
}

TEST(InprocEndpoint, DeadlinePassedWhileQueuedIsDropped) {
  InprocBus bus;
  InprocEndpoint hog(bus), late(bus), rx(bus);
  for (int i = 0; i < 3; ++i) hog.send(sff(0x001), kNoDeadline);
  // Would start at 405 us behind the three higher-priority frames; must start by 300 us.
  ASSERT_EQ(late.send(sff(0x700), us(300)), Status::kOk);
  ASSERT_EQ(late.send(sff(0x701), us(405)), Status::kOk);  // exactly in time
  bus.advance_to(ms(1));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[3].id, 0x701u);
  EXPECT_EQ(late.counters().tx_deadline_miss.value(), 1u);
  EXPECT_EQ(late.counters().tx_frames.value(), 1u);
  EXPECT_EQ(late.tx_pending(), 0u);
}

TEST(InprocEndpoint, EndpointLimitAndLifetimes) {
  InprocBus bus;
  std::vector<std::unique_ptr<InprocEndpoint>> eps;
  for (std::size_t i = 0; i < kMaxEndpoints; ++i) eps.push_back(std::make_unique<InprocEndpoint>(bus));
  InprocEndpoint extra(bus);
  EXPECT_FALSE(extra.attached());
  EXPECT_EQ(extra.send(sff(1), kNoDeadline), Status::kUnsupported);
  EXPECT_EQ(bus.endpoint_count(), kMaxEndpoints);
  // Destroy the sender while its frame is on the wire: the frame still completes for the others.
  eps[0]->send(sff(0x5), kNoDeadline);
  bus.advance_to(us(50));
  eps[0].reset();
  bus.advance_to(ms(1));
  EXPECT_EQ(eps[1]->rx_pending(), 1u);
  EXPECT_EQ(bus.endpoint_count(), kMaxEndpoints - 1);
  InprocEndpoint again(bus);
  EXPECT_TRUE(again.attached());
  EXPECT_EQ(again.index(), 0);
  // An endpoint may outlive its bus.
  auto lone_bus = std::make_unique<InprocBus>();
  InprocEndpoint orphan(*lone_bus);
  lone_bus.reset();
  EXPECT_FALSE(orphan.attached());
  EXPECT_EQ(orphan.send(sff(1), kNoDeadline), Status::kUnsupported);
}

// ----------------------------------------------------------------------------------------- faults

TEST(InprocFaults, DropOneReceiverOnly) {
  InprocBus bus;
  InprocEndpoint tx(bus), b(bus), c(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kDrop, .target = b.index()}));
  tx.send(sff(0x10), kNoDeadline);
  bus.advance_to(ms(1));
  EXPECT_EQ(b.rx_pending(), 0u);
  EXPECT_EQ(c.rx_pending(), 1u);
  EXPECT_EQ(bus.stats().dropped.value(), 1u);
}

TEST(InprocFaults, DropProbability) {
  InprocBus bus({.seed = 11});
  InprocEndpoint tx(bus), rx(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kDrop, .probability = 0.25}));
  std::size_t got = 0;
  for (int i = 0; i < 4000; ++i) {
    tx.send(sff(0x10), kNoDeadline);
    bus.advance_by(us(200));
    got += drain(rx).size();
  }
  EXPECT_EQ(got + bus.stats().dropped.value(), 4000u);
  EXPECT_GT(got, 2800u);  // expected 3000, sigma ~27
  EXPECT_LT(got, 3200u);
}

TEST(InprocFaults, BurstLossWindow) {
  InprocBus bus;
  InprocEndpoint tx(bus), rx(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kBurstLoss, .start_ns = ms(1), .stop_ns = ms(2)}));
  std::vector<TimeNs> times;
  for (int i = 0; i < 30; ++i) {
    tx.send(sff(0x10), kNoDeadline);
    bus.advance_by(us(100));
    for (const CanFrame& f : drain(rx)) times.push_back(f.timestamp_ns);
  }
  ASSERT_FALSE(times.empty());
  for (TimeNs t : times) EXPECT_TRUE(t < ms(1) || t >= ms(2)) << t;
  EXPECT_EQ(times.size() + bus.stats().dropped.value(), tx.counters().tx_frames.value());
  EXPECT_GE(bus.stats().dropped.value(), 7u);  // 1 ms of 135-us frames
}

TEST(InprocFaults, DelayAndJitter) {
  InprocBus bus;
  InprocEndpoint tx(bus), b(bus), c(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kDelay, .target = b.index(), .delay_ns = us(50)}));
  tx.send(sff(0x10), kNoDeadline);
  bus.advance_to(us(135));
  EXPECT_EQ(c.rx_pending(), 1u);
  EXPECT_EQ(b.rx_pending(), 0u);
  bus.advance_to(us(185) - 1);
  EXPECT_EQ(b.rx_pending(), 0u);
  bus.advance_to(us(185));
  const auto got = drain(b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].timestamp_ns, us(185));
  EXPECT_EQ(drain(c)[0].timestamp_ns, us(135));

  bus.clear_faults();
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kDelay, .delay_ns = us(10), .jitter_ns = us(500)}));
  std::vector<TimeNs> lateness;
  for (int i = 0; i < 200; ++i) {
    const TimeNs start = bus.now();
    tx.send(sff(0x10), kNoDeadline);
    bus.advance_by(ms(1));
    for (const CanFrame& f : drain(b)) lateness.push_back(f.timestamp_ns - start - us(135));
  }
  ASSERT_EQ(lateness.size(), 200u);
  TimeNs lo = lateness[0], hi = lateness[0];
  for (TimeNs l : lateness) {
    EXPECT_GE(l, us(10));
    EXPECT_LE(l, us(510));
    lo = std::min(lo, l);
    hi = std::max(hi, l);
  }
  EXPECT_GT(hi - lo, us(300));  // the jitter is really spread
  EXPECT_EQ(bus.stats().delayed.value(), 1u + 2 * 200u);
}

TEST(InprocFaults, DelayLetsLaterFramesOvertake) {
  InprocBus bus({.seed = 3});
  InprocEndpoint tx(bus), rx(bus);
  const FaultId id = *bus.add_fault({.kind = FaultKind::kDelay, .delay_ns = us(300)});
  tx.send(sff(0x10), kNoDeadline);  // delivered at 435 us
  bus.advance_to(us(140));
  ASSERT_EQ(bus.remove_fault(id), Status::kOk);
  tx.send(sff(0x11), kNoDeadline);  // 140..275 us, not delayed
  bus.advance_to(ms(1));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x11u);
  EXPECT_EQ(got[1].id, 0x10u);
  EXPECT_EQ(got[1].timestamp_ns, us(435));
}

TEST(InprocFaults, Duplicate) {
  InprocBus bus;
  InprocEndpoint tx(bus), rx(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kDuplicate}));
  tx.send(sff(0x10), kNoDeadline);
  bus.advance_to(ms(1));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], got[1]);
  EXPECT_EQ(got[0].timestamp_ns, got[1].timestamp_ns);
  EXPECT_EQ(bus.stats().duplicated.value(), 1u);
}

TEST(InprocFaults, CorruptFlipsPayloadBitsOfOneReceiver) {
  InprocBus bus({.seed = 5});
  InprocEndpoint tx(bus), b(bus), c(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kCorrupt, .target = b.index(), .bit_flips = 1}));
  StringLog log;
  bus.set_log_sink(&log);
  for (int i = 0; i < 50; ++i) {
    const CanFrame sent = sff(0x10, 8, static_cast<std::uint8_t>(i));
    tx.send(sent, kNoDeadline);
    bus.advance_by(us(200));
    const auto bad = drain(b);
    const auto good = drain(c);
    ASSERT_EQ(bad.size(), 1u);
    ASSERT_EQ(good.size(), 1u);
    EXPECT_EQ(good[0], sent);
    int flipped = 0;
    for (int k = 0; k < 8; ++k)
      flipped += std::popcount(static_cast<unsigned>(bad[0].data[k] ^ sent.data[k]));
    EXPECT_EQ(flipped, 1);
    EXPECT_EQ(bad[0].id, sent.id);
  }
  EXPECT_EQ(bus.stats().corrupted.value(), 50u);
  EXPECT_NE(log.text.find("010#0001020304050607"), std::string::npos);  // the wire carried the original
}

TEST(InprocFaults, ErrorFramesDriveTheTransmitterToBusOffAndBack) {
  InprocBus bus;
  InprocEndpoint tx(bus, {.name = "tx", .receive_error_frames = true}), rx(bus);
  StringLog log;
  bus.set_log_sink(&log);
  // Every transmission of tx fails until 5 ms.
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kErrorFrames, .target = tx.index(), .stop_ns = ms(5)}));
  ASSERT_EQ(tx.send(sff(0x10), kNoDeadline), Status::kOk);
  const DurationNs attempt = us(135 + 7);  // frame + error flag/delimiter instead of EOF
  bus.advance_to(attempt * 11);
  EXPECT_EQ(tx.error_state().tec, 88u);
  EXPECT_EQ(tx.error_state().state, BusErrorState::kErrorActive);
  bus.advance_to(attempt * 12);
  EXPECT_EQ(tx.error_state().tec, 96u);
  EXPECT_EQ(tx.error_state().state, BusErrorState::kErrorWarning);
  bus.advance_to(attempt * 16);
  EXPECT_EQ(tx.error_state().state, BusErrorState::kErrorPassive);
  EXPECT_EQ(rx.error_state().rec, 16u);
  bus.advance_to(attempt * 32 - 1);
  EXPECT_EQ(tx.error_state().tec, 248u);
  bus.advance_to(attempt * 32);
  const TimeNs off_at = attempt * 32;  // 4544 us
  EXPECT_EQ(tx.error_state().state, BusErrorState::kBusOff);
  EXPECT_EQ(tx.counters().bus_off_events.value(), 1u);
  EXPECT_EQ(tx.send(sff(0x11), kNoDeadline), Status::kBusOff);
  EXPECT_EQ(rx.error_state().rec, 32u);
  EXPECT_EQ(rx.counters().error_frames.value(), 32u);
  EXPECT_EQ(bus.stats().error_attempts.value(), 32u);
  // Recovery: 128 x 11 recessive bits of idle bus = 1408 us at 1 Mbit/s.
  bus.advance_to(off_at + us(1408) - 1);
  EXPECT_EQ(tx.error_state().state, BusErrorState::kBusOff);
  bus.advance_to(off_at + us(1408));
  EXPECT_EQ(tx.error_state().state, BusErrorState::kErrorActive);
  EXPECT_EQ(tx.error_state().tec, 0u);
  // The frame stayed queued and goes out now (the fault ended at 5 ms).
  bus.advance_to(ms(8));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].timestamp_ns, off_at + us(1408) + us(135));
  EXPECT_EQ(rx.error_state().rec, 31u);
  // Error frames tx saw: 32 bus errors, warning, passive, bus-off, restarted.
  const auto errs = drain(tx);
  ASSERT_EQ(errs.size(), 36u);
  int bus_off = 0, restarted = 0, warning = 0, passive = 0;
  for (const CanFrame& e : errs) {
    ASSERT_TRUE(e.error);
    if (e.id & 0x040) ++bus_off;
    if (e.id & 0x100) ++restarted;
    if ((e.id & 0x004) && (e.data[1] & 0x08)) ++warning;
    if ((e.id & 0x004) && (e.data[1] & 0x20)) ++passive;
  }
  EXPECT_EQ(bus_off, 1);
  EXPECT_EQ(restarted, 1);
  EXPECT_EQ(warning, 1);
  EXPECT_EQ(passive, 1);
  // The log shows 32 error frames and then the frame.
  EXPECT_EQ(log.lines, 33u);
  EXPECT_NE(log.text.find("(0000000000.000142) can0 20000288#0000010000000800"), std::string::npos)
      << log.text;
  EXPECT_NE(log.text.find("(0000000000.006087) can0 010#0001020304050607"), std::string::npos) << log.text;
}

TEST(InprocFaults, ForcedBusOffRecoversAfter128x11IdleBits) {
  InprocBus bus;
  InprocEndpoint a(bus), b(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kBusOff, .target = a.index(), .start_ns = ms(1)}));
  bus.advance_to(ms(1) - 1);
  EXPECT_EQ(a.error_state().state, BusErrorState::kErrorActive);
  bus.advance_to(ms(1));
  EXPECT_EQ(a.error_state().state, BusErrorState::kBusOff);
  EXPECT_EQ(a.error_state().tec, 256u);
  EXPECT_EQ(a.send(sff(1), kNoDeadline), Status::kBusOff);
  EXPECT_EQ(a.counters().tx_rejected.value(), 1u);
  b.send(sff(2), kNoDeadline);  // a bus-off node receives nothing (and the 11-bit tail counts once)
  bus.advance_to(ms(2));
  EXPECT_EQ(a.rx_pending(), 0u);
  // 135 us of frame (one sequence) + idle: 127 sequences of 11 us idle after 1135 us.
  bus.advance_to(us(1135) + us(127 * 11) - 1);
  EXPECT_EQ(a.error_state().state, BusErrorState::kBusOff);
  bus.advance_to(us(1135) + us(127 * 11));
  EXPECT_EQ(a.error_state().state, BusErrorState::kErrorActive);
  EXPECT_EQ(a.send(sff(1), kNoDeadline), Status::kOk);
}

TEST(InprocFaults, BusOffRecoveryOnABusyBusCountsFrameTails) {
  InprocBus bus;
  InprocEndpoint a(bus), b(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kBusOff, .target = a.index(), .start_ns = ms(1)}));
  // b keeps the wire busy back to back: frames end at 135 us * k.
  TimeNs recovered_at = -1;
  while (bus.now() < ms(30)) {
    while (b.send(sff(0x100), kNoDeadline) == Status::kOk) {
    }
    bus.advance_by(us(5));
    if (recovered_at < 0 && bus.now() > ms(1) && a.error_state().state == BusErrorState::kErrorActive) {
      recovered_at = bus.now();
    }
  }
  // Bus-off at 1000 us during the frame ending at 1080 us; that frame is the first of 128.
  const TimeNs expected = us(1080) + 127 * us(135);
  EXPECT_GE(recovered_at, expected);
  EXPECT_LT(recovered_at, expected + us(5));
  EXPECT_DOUBLE_EQ(bus.load_total(), 1.0);
}

TEST(InprocFaults, RestartWithoutAutoRecovery) {
  InprocBus bus;
  InprocEndpoint a(bus, {.auto_bus_off_recovery = false}), b(bus);
  EXPECT_EQ(a.restart(), Status::kInvalid);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kBusOff, .target = a.index()}));
  bus.advance_to(ms(50));
  EXPECT_EQ(a.error_state().state, BusErrorState::kBusOff);
  EXPECT_EQ(a.restart(), Status::kOk);
  EXPECT_EQ(a.error_state().state, BusErrorState::kErrorActive);
  EXPECT_EQ(a.counters().bus_off_events.value(), 1u);
}

TEST(InprocFaults, PhantomBabblerStarvesTheBusForItsWindow) {
  InprocBus bus({.seed = 9});
  InprocEndpoint a(bus), rx(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kBabble, .start_ns = ms(1), .stop_ns = ms(2)}));
  for (int i = 0; i < 10; ++i)
    ASSERT_EQ(a.send(sff(0x100, 8, static_cast<std::uint8_t>(i)), kNoDeadline), Status::kOk);
  bus.advance_to(ms(4));
  const auto got = drain(rx);
  // a: 8 frames by 1080 us (the 8th was on the wire when the babble began); babble 1080..2025 us
  // (7 frames, the last one starting before 2 ms); then a's last two at 2160 and 2295 us.
  ASSERT_EQ(got.size(), 17u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(got[i].id, 0x100u);
  for (int i = 8; i < 15; ++i) {
    EXPECT_EQ(got[i].id, 0x000u);
    EXPECT_EQ(got[i].timestamp_ns, us(1080) + (i - 7) * us(135));
  }
  EXPECT_EQ(got[15].timestamp_ns, us(2160));
  EXPECT_EQ(got[16].timestamp_ns, us(2295));
  EXPECT_NE(got[8].data, got[9].data);  // payload drawn from the seeded stream
  EXPECT_EQ(bus.stats().babble_frames.value(), 7u);
}

TEST(InprocFaults, BabblingEndpointStallsItsQueueAndBeatsOthers) {
  InprocBus bus;
  InprocEndpoint babbler(bus), other(bus), rx(bus);
  ASSERT_TRUE(bus.add_fault(
      {.kind = FaultKind::kBabble, .target = babbler.index(), .stop_ns = ms(1), .babble_id = 0x050}));
  babbler.send(sff(0x010), kNoDeadline);  // stalled behind its own babble
  other.send(sff(0x020), kNoDeadline);    // beats the babble id
  other.send(sff(0x060), kNoDeadline);    // loses to it
  bus.advance_to(ms(3));
  const auto got = drain(rx);
  ASSERT_GE(got.size(), 4u);
  EXPECT_EQ(got[0].id, 0x020u);
  std::size_t babble = 0;
  for (const CanFrame& f : got) babble += f.id == 0x050 ? 1 : 0;
  EXPECT_EQ(babble, bus.stats().babble_frames.value());
  EXPECT_EQ(got[got.size() - 2].id, 0x010u);  // after the window, by priority
  EXPECT_EQ(got.back().id, 0x060u);
  EXPECT_EQ(babbler.counters().tx_frames.value(), 1u);
}

TEST(InprocFaults, SilentNodeIsSwallowed) {
  InprocBus bus;
  InprocEndpoint a(bus), rx(bus);
  StringLog log;
  bus.set_log_sink(&log);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kSilent, .target = a.index(), .stop_ns = ms(1)}));
  for (int i = 0; i < 5; ++i) a.send(sff(0x10), kNoDeadline);
  bus.advance_to(ms(1));
  EXPECT_EQ(rx.rx_pending(), 0u);
  EXPECT_EQ(a.counters().tx_frames.value(), 5u);
  EXPECT_EQ(a.tx_pending(), 0u);
  EXPECT_EQ(bus.stats().swallowed.value(), 5u);
  EXPECT_EQ(bus.busy_ns(), 0);
  EXPECT_TRUE(log.text.empty());
  a.send(sff(0x10), kNoDeadline);  // the fault is over
  bus.advance_to(ms(2));
  EXPECT_EQ(rx.rx_pending(), 1u);
}

TEST(InprocFaults, ScheduledStopAndValidation) {
  InprocBus bus;
  InprocEndpoint a(bus), rx(bus);
  const auto id = bus.add_fault({.kind = FaultKind::kDrop});
  ASSERT_TRUE(id);
  ASSERT_EQ(bus.stop_fault(*id, us(500)), Status::kOk);
  for (int i = 0; i < 8; ++i) a.send(sff(0x10), kNoDeadline);
  bus.advance_to(ms(2));
  EXPECT_EQ(rx.rx_pending(), 5u);  // frames ending at 135/270/405 us lost, from 540 us kept
  EXPECT_EQ(bus.stats().dropped.value(), 3u);

  EXPECT_EQ(bus.add_fault({.probability = 1.5}).status(), Status::kInvalid);
  EXPECT_EQ(bus.add_fault({.target = 40}).status(), Status::kInvalid);
  EXPECT_EQ(bus.add_fault({.start_ns = ms(5), .stop_ns = ms(4)}).status(), Status::kInvalid);
  EXPECT_EQ(bus.add_fault({.kind = FaultKind::kCorrupt, .bit_flips = 0}).status(), Status::kInvalid);
  EXPECT_EQ(bus.add_fault({.kind = FaultKind::kBabble, .babble_id = 0x800}).status(), Status::kInvalid);
  EXPECT_EQ(bus.stop_fault(15, ms(1)), Status::kInvalid);
  bus.clear_faults();
  for (std::size_t i = 0; i < kMaxFaults; ++i) ASSERT_TRUE(bus.add_fault({.probability = 0.0}));
  EXPECT_EQ(bus.add_fault({}).status(), Status::kFull);
}

// ------------------------------------------------------------------------------------- load, log

TEST(InprocLoad, LongIdleJumpIsCheapAndExact) {
  InprocBus bus({.load_window_ns = us(10)});
  InprocEndpoint a(bus, {.name = "a"}), b(bus);
  ASSERT_TRUE(bus.add_fault({.kind = FaultKind::kBusOff, .target = a.index()}));
  b.send(sff(0x1), kNoDeadline);
  ASSERT_EQ(bus.advance_to(seconds(3600)), Status::kOk);  // 3.6e8 windows: must not walk them one by one
  EXPECT_EQ(bus.windows_completed(), 360'000'000u);
  EXPECT_EQ(bus.busy_ns(), us(135));
  EXPECT_DOUBLE_EQ(bus.load_peak_window(), 1.0);
  EXPECT_DOUBLE_EQ(bus.load_last_window(), 0.0);
  EXPECT_EQ(a.error_state().state, BusErrorState::kErrorActive);  // recovered during the idle hour
  b.send(sff(0x2), kNoDeadline);
  bus.advance_by(ms(1));
  ASSERT_EQ(a.rx_pending(), 1u);
  CanFrame f;
  a.receive(f);
  EXPECT_EQ(f.timestamp_ns, seconds(3600) + us(135));
}

TEST(InprocLoad, MeasuredLoadMatchesComputedLoad) {
  InprocBus bus({.load_window_ns = ms(100)});
  InprocEndpoint a(bus), b(bus), rx(bus);
  const CanFrame f1 = sff(0x100, 8), f2 = sff(0x101, 8), f3 = sff(0x200, 6);
  const Bitrates rates{};
  const double computed = static_cast<double>(frame_duration_ns(f1, rates) + frame_duration_ns(f2, rates) +
                                              frame_duration_ns(f3, rates)) /
                          static_cast<double>(ms(1));
  EXPECT_DOUBLE_EQ(computed, 0.385);
  for (int period = 0; period < 300; ++period) {
    a.send(f1, kNoDeadline);
    a.send(f2, kNoDeadline);
    b.send(f3, kNoDeadline);
    bus.advance_by(ms(1));
    drain(rx);
  }
  EXPECT_DOUBLE_EQ(bus.load_total(), computed);
  EXPECT_DOUBLE_EQ(bus.load_last_window(), computed);
  EXPECT_DOUBLE_EQ(bus.load_peak_window(), computed);
  EXPECT_EQ(bus.windows_completed(), 3u);
  // Then an idle half window.
  bus.advance_by(ms(50));
  EXPECT_DOUBLE_EQ(bus.load_current_window(), 0.0);
  EXPECT_DOUBLE_EQ(bus.load_total(), computed * 300.0 / 350.0);
  // A frame straddling a window boundary is split between the windows.
  bus.advance_to(ms(400) - us(35));
  a.send(f1, kNoDeadline);
  bus.advance_to(ms(500));
  EXPECT_EQ(bus.windows_completed(), 5u);
  EXPECT_DOUBLE_EQ(bus.load_last_window(), static_cast<double>(us(100)) / static_cast<double>(ms(100)));
}

TEST(InprocLog, CandumpLinesWithDeliveryTimes) {
  InprocBus bus({.name = "arm bus"});  // blank sanitised for the log column
  InprocEndpoint a(bus), rx(bus);
  StringLog log;
  bus.set_log_sink(&log);
  a.send(sff(0x123, 2, 0xAA), kNoDeadline);
  CanFrame fd = sff(0x7FF, 12);
  fd.fd = true;
  fd.brs = true;
  a.send(fd, kNoDeadline);
  CanFrame rtr = eff(0x1ABCDEF, 3);
  rtr.rtr = true;
  a.send(rtr, kNoDeadline);
  bus.advance_to(seconds(2));
  const Bitrates r{};
  const TimeNs t1 = frame_duration_ns(sff(0x123, 2), r);
  const TimeNs t2 = t1 + frame_duration_ns(fd, r);
  const TimeNs t3 = t2 + frame_duration_ns(rtr, r);
  std::string expected;
  char buf[proto::kMaxLogLine];
  for (auto [f, t] : {std::pair{sff(0x123, 2, 0xAA), t1}, std::pair{fd, t2}, std::pair{rtr, t3}}) {
    f.timestamp_ns = t;
    expected.append(buf, proto::format_log_line(f, "arm_bus", buf, sizeof buf));
    expected += '\n';
  }
  EXPECT_EQ(log.text, expected);
  EXPECT_EQ(log.text.substr(0, 36), "(0000000000.000075) arm_bus 123#AAAB");
  EXPECT_EQ(bus.stats().log_failures.value(), 0u);
  // Every line parses back (candump -L compatible).
  std::size_t pos = 0;
  while (pos < log.text.size()) {
    const std::size_t nl = log.text.find('\n', pos);
    proto::LogLine line;
    ASSERT_EQ(proto::parse_log_line(std::string_view(log.text).substr(pos, nl - pos), line), Status::kOk);
    EXPECT_STREQ(line.iface, "arm_bus");
    pos = nl + 1;
  }
}

TEST(InprocLog, DigestAndRing) {
  InprocBus bus;
  InprocEndpoint a(bus), rx(bus);
  LogDigest digest;
  LogRing<4> ring;
  StringLog text;
  struct Tee final : BusLogSink {
    std::vector<BusLogSink*> sinks;
    void write_line(std::string_view l) override {
      for (BusLogSink* s : sinks) s->write_line(l);
    }
  } tee;
  tee.sinks = {&digest, &ring, &text};
  bus.set_log_sink(&tee);
  for (int i = 0; i < 6; ++i) a.send(sff(0x100 + static_cast<std::uint32_t>(i)), kNoDeadline);
  bus.advance_to(ms(1));
  EXPECT_EQ(digest.lines(), 6u);
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (const char c : text.text) h = (h ^ static_cast<std::uint8_t>(c)) * 0x100000001B3ull;
  EXPECT_EQ(digest.digest(), h);
  ASSERT_EQ(ring.size(), 4u);
  EXPECT_EQ(ring.overwritten(), 2u);
  EXPECT_EQ(ring.line(0).substr(20), "can0 102#0001020304050607");
  EXPECT_EQ(ring.line(3).substr(20), "can0 105#0001020304050607");
}

// ------------------------------------------------------------------------------------ determinism

struct RunResult {
  std::string log;
  std::vector<std::uint64_t> rx_digests;
};

// Three nodes with periodic traffic under every fault kind at once.
RunResult run_scenario(std::uint64_t seed, int ticks) {
  InprocBus bus({.seed = seed});
  InprocEndpoint arm(bus, {.name = "arm"}), hand(bus, {.name = "hand"}), host(bus, {.name = "host"});
  InprocEndpoint logger(bus, {.name = "logger", .receive_error_frames = true});
  StringLog log;
  bus.set_log_sink(&log);
  bus.add_fault({.kind = FaultKind::kErrorFrames, .probability = 0.05});
  bus.add_fault({.kind = FaultKind::kDrop, .target = hand.index(), .probability = 0.1});
  bus.add_fault(
      {.kind = FaultKind::kDelay, .target = host.index(), .probability = 0.2, .jitter_ns = us(400)});
  bus.add_fault({.kind = FaultKind::kDuplicate, .probability = 0.05});
  bus.add_fault({.kind = FaultKind::kCorrupt, .target = logger.index(), .probability = 0.1, .bit_flips = 2});
  bus.add_fault({.kind = FaultKind::kBabble, .start_ns = ms(20), .stop_ns = ms(21), .babble_id = 0x001});
  bus.add_fault({.kind = FaultKind::kBusOff, .target = hand.index(), .start_ns = ms(30)});
  bus.add_fault({.kind = FaultKind::kSilent, .target = host.index(), .start_ns = ms(40), .stop_ns = ms(45)});
  std::vector<std::uint64_t> digests(4, 0xCBF29CE484222325ull);
  InprocEndpoint* eps[] = {&arm, &hand, &host, &logger};
  for (int t = 0; t < ticks; ++t) {
    arm.send(sff(0x181, 8, static_cast<std::uint8_t>(t)), TimeNs{bus.now() + ms(1)});
    if (t % 3 == 0) hand.send(sff(0x200, 6, static_cast<std::uint8_t>(t)), kNoDeadline);
    if (t % 7 == 0) host.send(eff(0x18FF0000u | static_cast<std::uint32_t>(t & 0xFF), 8), kNoDeadline);
    bus.advance_by(us(500));
    for (std::size_t i = 0; i < 4; ++i) {
      for (const CanFrame& f : drain(*eps[i])) {
        char buf[proto::kMaxLogLine];
        const std::size_t n = proto::format_log_line(f, "x", buf, sizeof buf);
        for (std::size_t k = 0; k < n; ++k)
          digests[i] = (digests[i] ^ static_cast<std::uint8_t>(buf[k])) * 0x100000001B3ull;
      }
    }
  }
  return {log.text, digests};
}

TEST(InprocDeterminism, SameSeedSameLogDifferentSeedDifferentLog) {
  const RunResult a = run_scenario(1234, 200);
  const RunResult b = run_scenario(1234, 200);
  const RunResult c = run_scenario(1235, 200);
  ASSERT_GT(a.log.size(), 1000u);
  EXPECT_EQ(a.log, b.log);  // bit-identical
  EXPECT_EQ(a.rx_digests, b.rx_digests);
  EXPECT_NE(a.log, c.log);
  EXPECT_NE(a.rx_digests, c.rx_digests);
  // The faults really fired.
  EXPECT_NE(a.log.find("20000288#"), std::string::npos);  // error frames
  EXPECT_NE(a.log.find(" 001#"), std::string::npos);      // babble
}

TEST(InprocDeterminism, NoAllocationOnTheTickPath) {
  InprocBus bus({.seed = 77});
  InprocEndpoint a(bus), b(bus, {.receive_error_frames = true}), c(bus, {.tx_order = TxOrder::kPriority});
  LogDigest digest;
  bus.set_log_sink(&digest);
  bus.add_fault({.kind = FaultKind::kErrorFrames, .probability = 0.05});
  bus.add_fault({.kind = FaultKind::kDelay, .probability = 0.3, .jitter_ns = us(300)});
  bus.add_fault({.kind = FaultKind::kCorrupt, .probability = 0.1});
  bus.add_fault({.kind = FaultKind::kDuplicate, .probability = 0.1});
  bus.add_fault({.kind = FaultKind::kBabble, .start_ns = ms(100), .stop_ns = ms(110)});
  bus.add_fault({.kind = FaultKind::kBusOff, .target = c.index(), .start_ns = ms(200)});
  CanFrame f;
  gk::test::AllocGuard guard;
  for (int t = 0; t < 10'000; ++t) {
    a.send(sff(0x100, 8, static_cast<std::uint8_t>(t)), bus.now() + ms(1));
    c.send(eff(0x1000 + static_cast<std::uint32_t>(t % 50)), kNoDeadline);
    bus.advance_by(us(500));
    while (a.receive(f) == Status::kOk) {
    }
    while (b.receive(f) == Status::kOk) {
    }
    while (c.receive(f) == Status::kOk) {
    }
  }
  const std::uint64_t allocations = guard.allocations();
  guard.disarm();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(digest.lines(), 10'000u);
}

}  // namespace
}  // namespace gk::hal::inproc
