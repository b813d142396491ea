// ISO-TP: frame layouts, 1..4095-byte transfers with block sizes and STmin, lost and reordered
// frames, WAIT, timeouts, overflow, padding, CAN FD and full duplex, over a simulated wire.
#include "hal/protocol/isotp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <functional>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::isotp {
namespace {

using test::text;

constexpr std::uint32_t kIdA = 0x7E0;  // A transmits here
constexpr std::uint32_t kIdB = 0x7E8;  // B transmits here

Config config_a() {
  Config c;
  c.tx_id = kIdA;
  c.rx_id = kIdB;
  return c;
}
Config config_b() {
  Config c;
  c.tx_id = kIdB;
  c.rx_id = kIdA;
  return c;
}
Config swap(Config c) {
  std::swap(c.tx_id, c.rx_id);
  return c;
}

std::vector<std::uint8_t> pattern(std::size_t n, std::uint32_t seed = 1) {
  std::vector<std::uint8_t> v(n);
  std::mt19937 rng(seed);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

struct Sent {
  TimeNs t;
  char from;  // 'A' or 'B'
  hal::CanFrame frame;
};

// Two endpoints on a wire with a fixed latency. Time jumps to the next thing that can happen,
// which also checks every next_action_ns() promise.
struct Wire {
  explicit Wire(const Config& a_cfg = config_a(), const Config& b_cfg = config_b()) : a(a_cfg), b(b_cfg) {}

  Endpoint a;
  Endpoint b;
  TimeNs now = 0;
  DurationNs latency = us(100);
  std::function<bool(const Sent&)> drop = [](const Sent&) { return false; };
  std::deque<std::pair<TimeNs, hal::CanFrame>> to_a, to_b;
  std::vector<Sent> log;
  std::vector<std::vector<std::uint8_t>> got_a, got_b;  // messages completed at A / B
  std::vector<RxEvent> events_b;

  void deliver(Endpoint& e, const hal::CanFrame& f, std::vector<std::vector<std::uint8_t>>& got, bool at_b) {
    const RxEvent ev = e.on_frame(f, now);
    if (at_b) events_b.push_back(ev);
    if (ev == RxEvent::kComplete) {
      got.emplace_back(e.receiver().data(), e.receiver().data() + e.receiver().size());
    }
  }

  bool step_now() {
    bool any = false;
    hal::CanFrame f;
    while (a.poll(now, f)) {
      any = true;
      log.push_back({now, 'A', f});
      if (!drop(log.back())) to_b.emplace_back(now + latency, f);
    }
    while (b.poll(now, f)) {
      any = true;
      log.push_back({now, 'B', f});
      if (!drop(log.back())) to_a.emplace_back(now + latency, f);
    }
    while (!to_b.empty() && to_b.front().first <= now) {
      const hal::CanFrame g = to_b.front().second;
      to_b.pop_front();
      deliver(b, g, got_b, true);
      any = true;
    }
    while (!to_a.empty() && to_a.front().first <= now) {
      const hal::CanFrame g = to_a.front().second;
      to_a.pop_front();
      deliver(a, g, got_a, false);
      any = true;
    }
    return any;
  }

  // Runs until nothing is pending or `until` passes.
  void run(TimeNs until = seconds(60)) {
    while (now <= until) {
      for (int guard = 0; step_now(); ++guard) ASSERT_LT(guard, 100000) << "no progress at " << now;
      TimeNs next = std::min(a.next_action_ns(), b.next_action_ns());
      if (!to_a.empty()) next = std::min(next, to_a.front().first);
      if (!to_b.empty()) next = std::min(next, to_b.front().first);
      if (next == kNever) return;
      ASSERT_GT(next, now) << "an endpoint promised work it did not do";
      now = next;
    }
  }

  std::size_t count(char from, FrameType type) const {
    return static_cast<std::size_t>(std::count_if(log.begin(), log.end(), [&](const Sent& s) {
      return s.from == from && frame_type(s.frame) == type;
    }));
  }
};

hal::CanFrame raw(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  return test::frame(id, bytes);
}

// ---------------------------------------------------------------- constants and layouts

TEST(IsoTpStMin, EncodingTable) {
  EXPECT_EQ(st_min_to_ns(0x00), 0);
  EXPECT_EQ(st_min_to_ns(0x01), ms(1));
  EXPECT_EQ(st_min_to_ns(0x7F), ms(127));
  EXPECT_EQ(st_min_to_ns(0xF1), us(100));
  EXPECT_EQ(st_min_to_ns(0xF9), us(900));
  for (const int reserved : {0x80, 0xA0, 0xF0, 0xFA, 0xFF}) {
    EXPECT_EQ(st_min_to_ns(static_cast<std::uint8_t>(reserved)), ms(127));
  }
  EXPECT_EQ(ns_to_st_min(0), 0x00);
  EXPECT_EQ(ns_to_st_min(us(100)), 0xF1);
  EXPECT_EQ(ns_to_st_min(us(250)), 0xF3);
  EXPECT_EQ(ns_to_st_min(us(950)), 0x01);
  EXPECT_EQ(ns_to_st_min(ms(5)), 0x05);
  EXPECT_EQ(ns_to_st_min(seconds(1)), 0x7F);
  for (int v = 0; v < 256; ++v) {
    const auto b = static_cast<std::uint8_t>(v);
    if (v <= 0x7F || (v >= 0xF1 && v <= 0xF9)) {
      EXPECT_EQ(ns_to_st_min(st_min_to_ns(b)), b) << v;
    }
  }
}

TEST(IsoTpConfig, Validation) {
  EXPECT_EQ(validate(config_a()), Status::kOk);
  Config c = config_a();
  c.rx_id = c.tx_id;
  EXPECT_EQ(validate(c), Status::kInvalid);
  c = config_a();
  c.tx_id = 0x800;
  EXPECT_EQ(validate(c), Status::kInvalid);
  c.extended_id = true;
  EXPECT_EQ(validate(c), Status::kOk);
  c = config_a();
  c.frame_len = 64;
  EXPECT_EQ(validate(c), Status::kInvalid);
  c.fd = true;
  EXPECT_EQ(validate(c), Status::kOk);
  c.frame_len = 40;
  EXPECT_EQ(validate(c), Status::kInvalid);
  c = config_a();
  c.max_rx_len = 4096;
  EXPECT_EQ(validate(c), Status::kInvalid);
  c = config_a();
  c.n_bs_ns = 0;
  EXPECT_EQ(validate(c), Status::kInvalid);
}

TEST(IsoTpFrames, SingleFrameWithAndWithoutPadding) {
  Sender s(config_a());
  const std::uint8_t msg[] = {1, 2, 3};
  ASSERT_EQ(s.start(msg, 3), Status::kOk);
  hal::CanFrame f;
  ASSERT_TRUE(s.poll(0, f));
  EXPECT_EQ(text(f), "7E0#03010203CCCCCCCC");
  EXPECT_EQ(s.result(), TxResult::kDone);
  EXPECT_FALSE(s.poll(0, f));
  Config np = config_a();
  np.padding = false;
  Sender s2(np);
  ASSERT_EQ(s2.start(msg, 3), Status::kOk);
  ASSERT_TRUE(s2.poll(0, f));
  EXPECT_EQ(text(f), "7E0#03010203");
}

TEST(IsoTpFrames, FirstConsecutiveAndFlowControlLayout) {
  Wire w;
  const auto msg = pattern(20);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  EXPECT_EQ(w.got_b[0], msg);
  ASSERT_EQ(w.log.size(), 4u);  // FF, FC, CF1, CF2
  EXPECT_EQ(w.log[0].frame.data[0], 0x10);
  EXPECT_EQ(w.log[0].frame.data[1], 20);
  EXPECT_EQ(w.log[0].frame.len, 8);
  EXPECT_EQ(text(w.log[1].frame), "7E8#300000CCCCCCCCCC");
  EXPECT_EQ(w.log[2].frame.data[0], 0x21);
  EXPECT_EQ(w.log[3].frame.data[0], 0x22);
  EXPECT_EQ(w.log[3].frame.len, 8);  // padded last CF: 20 = 6 + 7 + 7
}

TEST(IsoTpFrames, FlowControlCodec) {
  const auto fc = decode_flow_control(raw(kIdB, {0x31, 0x08, 0xF5}));
  ASSERT_TRUE(fc);
  EXPECT_EQ(fc->status, FlowStatus::kWait);
  EXPECT_EQ(fc->block_size, 8);
  EXPECT_EQ(fc->st_min, 0xF5);
  EXPECT_EQ(decode_flow_control(raw(kIdB, {0x30, 0x00})).status(), Status::kMalformed);
  EXPECT_EQ(decode_flow_control(raw(kIdB, {0x33, 0x00, 0x00})).status(), Status::kUnsupported);
  EXPECT_EQ(decode_flow_control(raw(kIdB, {0x21, 0x00, 0x00})).status(), Status::kMalformed);
  Config c = config_b();
  c.padding = false;
  EXPECT_EQ(text(encode_flow_control(c, {FlowStatus::kOverflow, 0, 0})), "7E8#320000");
  EXPECT_EQ(frame_type(raw(kIdA, {0x45})), FrameType::kInvalid);
  EXPECT_EQ(frame_type(raw(kIdA, {})), FrameType::kInvalid);
}

// ---------------------------------------------------------------- transfers

TEST(IsoTpTransfer, EverySizeFrom1To4095) {
  for (std::size_t n = 1; n <= kMaxMessageLen; ++n) {
    Wire w;
    const auto msg = pattern(n, static_cast<std::uint32_t>(n));
    ASSERT_EQ(w.a.send(msg.data(), n), Status::kOk);
    w.run();
    ASSERT_EQ(w.got_b.size(), 1u) << n;
    ASSERT_EQ(w.got_b[0], msg) << n;
    EXPECT_EQ(w.a.sender().result(), TxResult::kDone);
    const std::size_t cfs = n <= 7 ? 0 : (n - 6 + 6) / 7;
    ASSERT_EQ(w.count('A', FrameType::kConsecutive), cfs) << n;
    ASSERT_EQ(w.count('B', FrameType::kFlowControl), n <= 7 ? 0u : 1u) << n;
  }
}

TEST(IsoTpTransfer, SequenceNumbersWrapFifteenToZero) {
  Wire w;
  const auto msg = pattern(6 + 7 * 20);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  std::vector<int> sn;
  for (const Sent& s : w.log)
    if (s.from == 'A' && frame_type(s.frame) == FrameType::kConsecutive) sn.push_back(s.frame.data[0] & 0xF);
  ASSERT_EQ(sn.size(), 20u);
  for (std::size_t i = 0; i < sn.size(); ++i) EXPECT_EQ(sn[i], static_cast<int>((i + 1) % 16));
}

TEST(IsoTpTransfer, BlockSizesAndStMin) {
  struct Case {
    std::uint8_t bs;
    std::uint8_t st;
  };
  const Case cases[] = {{0, 0}, {1, 0}, {2, 0x01}, {8, 0xF3}, {15, 0x05}, {255, 0}, {3, 0xF9}};
  std::mt19937 rng(15765);
  for (const Case& c : cases) {
    Config b = config_b();
    b.block_size = c.bs;
    b.st_min = c.st;
    for (int rep = 0; rep < 12; ++rep) {
      const std::size_t n = rep == 0 ? kMaxMessageLen : 8 + rng() % 600;
      Wire w(config_a(), b);
      const auto msg = pattern(n, static_cast<std::uint32_t>(rep));
      ASSERT_EQ(w.a.send(msg.data(), n), Status::kOk);
      w.run();
      ASSERT_EQ(w.got_b.size(), 1u);
      ASSERT_EQ(w.got_b[0], msg);
      const std::size_t cfs = (n - 6 + 6) / 7;
      const std::size_t fcs = c.bs == 0 ? 1 : 1 + (cfs - 1) / c.bs;
      EXPECT_EQ(w.count('B', FrameType::kFlowControl), fcs) << "bs " << int(c.bs) << " n " << n;
      // Within a block, CFs are at least STmin apart.
      TimeNs last_cf = -1;
      bool after_fc = true;
      for (const Sent& s : w.log) {
        if (s.from == 'B') {
          after_fc = true;
          continue;
        }
        if (frame_type(s.frame) != FrameType::kConsecutive) continue;
        if (!after_fc) {
          EXPECT_GE(s.t - last_cf, st_min_to_ns(c.st));
        }
        last_cf = s.t;
        after_fc = false;
      }
    }
  }
}

TEST(IsoTpTransfer, StMinSetsTheTransferTime) {
  Config b = config_b();
  b.st_min = 0x0A;  // 10 ms
  Wire w(config_a(), b);
  const auto msg = pattern(6 + 7 * 10);  // 10 CFs
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  // FF at 0, FC at 100 us, CF1 at 200 us, CF10 nine STmin later, delivered 100 us after that.
  EXPECT_EQ(w.now, us(300) + 9 * ms(10));
}

TEST(IsoTpTransfer, FullDuplexBothDirectionsAtOnce) {
  Config a = config_a();
  a.block_size = 4;
  Config b = config_b();
  b.block_size = 3;
  b.st_min = 0xF2;
  Wire w(a, b);
  const auto m1 = pattern(1000, 1), m2 = pattern(777, 2);
  ASSERT_EQ(w.a.send(m1.data(), m1.size()), Status::kOk);
  ASSERT_EQ(w.b.send(m2.data(), m2.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  ASSERT_EQ(w.got_a.size(), 1u);
  EXPECT_EQ(w.got_b[0], m1);
  EXPECT_EQ(w.got_a[0], m2);
}

TEST(IsoTpTransfer, BackToBackMessagesAndBusy) {
  Wire w;
  const auto m1 = pattern(100, 1), m2 = pattern(5, 2);
  ASSERT_EQ(w.a.send(m1.data(), m1.size()), Status::kOk);
  EXPECT_EQ(w.a.send(m2.data(), m2.size()), Status::kFull);
  EXPECT_EQ(w.a.sender().counters().busy_rejected.value(), 1u);
  w.run();
  ASSERT_EQ(w.a.send(m2.data(), m2.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 2u);
  EXPECT_EQ(w.got_b[1], m2);
  EXPECT_EQ(w.a.send(m2.data(), 0), Status::kInvalid);
  std::vector<std::uint8_t> big(kMaxMessageLen + 1);
  EXPECT_EQ(w.a.send(big.data(), big.size()), Status::kInvalid);
}

TEST(IsoTpTransfer, NoPaddingGivesExactLengths) {
  Config a = config_a();
  a.padding = false;
  Config b = config_b();
  b.padding = false;
  Wire w(a, b);
  const auto msg = pattern(6 + 7 + 3);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  EXPECT_EQ(w.got_b[0], msg);
  EXPECT_EQ(w.log.back().frame.len, 4);  // last CF: PCI + 3 bytes
  EXPECT_EQ(w.log[1].frame.len, 3);      // FC unpadded
}

TEST(IsoTpTransfer, CanFdFramesUpTo64Bytes) {
  Config a = config_a();
  a.fd = true;
  a.brs = true;
  a.frame_len = 64;
  Config b = swap(a);
  b.block_size = 5;
  std::mt19937 rng(64);
  for (int rep = 0; rep < 200; ++rep) {
    const std::size_t n = rep < 70 ? static_cast<std::size_t>(rep + 1) : 1 + rng() % kMaxMessageLen;
    Wire w(a, b);
    const auto msg = pattern(n, static_cast<std::uint32_t>(rep));
    ASSERT_EQ(w.a.send(msg.data(), n), Status::kOk);
    w.run();
    ASSERT_EQ(w.got_b.size(), 1u) << n;
    ASSERT_EQ(w.got_b[0], msg) << n;
    for (const Sent& s : w.log) {
      EXPECT_TRUE(s.frame.fd);
      EXPECT_TRUE(hal::is_valid_fd_len(s.frame.len));
    }
    if (n <= 62) {
      EXPECT_EQ(w.log.size(), 1u) << n;  // one (escaped) single frame
    }
    if (n > 7 && n <= 62) {
      EXPECT_EQ(w.log[0].frame.data[0], 0x00);
      EXPECT_EQ(w.log[0].frame.data[1], n);
    }
  }
}

// ---------------------------------------------------------------- errors

TEST(IsoTpErrors, LostConsecutiveFrameIsDetected) {
  Wire w;
  int cf_seen = 0;
  w.drop = [&](const Sent& s) {
    return s.from == 'A' && frame_type(s.frame) == FrameType::kConsecutive && ++cf_seen == 3;
  };
  const auto msg = pattern(100);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  EXPECT_TRUE(w.got_b.empty());
  EXPECT_EQ(w.b.receiver().counters().wrong_sequence.value(), 1u);
  // The rest of the CFs then arrive while idle.
  EXPECT_GT(w.b.receiver().counters().unexpected_frame.value(), 0u);
  EXPECT_EQ(w.b.receiver().counters().completed.value(), 0u);
}

TEST(IsoTpErrors, LostCfWithBlockSizeEndsInSenderTimeout) {
  Config b = config_b();
  b.block_size = 4;
  Wire w(config_a(), b);
  int cf_seen = 0;
  w.drop = [&](const Sent& s) {
    return s.from == 'A' && frame_type(s.frame) == FrameType::kConsecutive && ++cf_seen == 2;
  };
  const auto msg = pattern(200);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  EXPECT_TRUE(w.got_b.empty());
  EXPECT_EQ(w.b.receiver().counters().wrong_sequence.value(), 1u);
  EXPECT_EQ(w.a.sender().result(), TxResult::kTimeoutBs);
  EXPECT_EQ(w.a.sender().counters().timeout_bs.value(), 1u);
}

TEST(IsoTpErrors, ReorderedConsecutiveFramesAreRejected) {
  Receiver r(config_b());
  const auto msg = pattern(30);
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 30, 1, 2, 3, 4, 5, 6}), 0), RxEvent::kStarted);
  hal::CanFrame fc;
  ASSERT_TRUE(r.poll(0, fc));
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x22, 1, 2, 3, 4, 5, 6, 7}), 10), RxEvent::kRejected);
  EXPECT_EQ(r.counters().wrong_sequence.value(), 1u);
  EXPECT_EQ(r.state(), RxState::kIdle);
}

TEST(IsoTpErrors, SenderTimesOutWithoutFlowControl) {
  Config a = config_a();
  a.n_bs_ns = ms(250);
  Sender s(a);
  const auto msg = pattern(50);
  ASSERT_EQ(s.start(msg.data(), msg.size()), Status::kOk);
  hal::CanFrame f;
  ASSERT_TRUE(s.poll(ms(1), f));
  EXPECT_EQ(s.next_action_ns(), ms(251));
  EXPECT_FALSE(s.poll(ms(250), f));
  EXPECT_TRUE(s.busy());
  EXPECT_FALSE(s.poll(ms(251), f));
  EXPECT_FALSE(s.busy());
  EXPECT_EQ(s.result(), TxResult::kTimeoutBs);
  EXPECT_EQ(s.counters().timeout_bs.value(), 1u);
  // A late FC is counted as unexpected and changes nothing.
  s.on_frame(raw(kIdB, {0x30, 0, 0}), ms(300));
  EXPECT_EQ(s.counters().unexpected_frame.value(), 1u);
  EXPECT_EQ(s.result(), TxResult::kTimeoutBs);
}

TEST(IsoTpErrors, ReceiverTimesOutWhenConsecutiveFramesStop) {
  Config b = config_b();
  b.n_cr_ns = ms(150);
  Wire w(config_a(), b);
  int cf_seen = 0;
  w.drop = [&](const Sent& s) {
    return s.from == 'A' && frame_type(s.frame) == FrameType::kConsecutive && ++cf_seen > 2;
  };
  const auto msg = pattern(100);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  EXPECT_TRUE(w.got_b.empty());
  EXPECT_EQ(w.b.receiver().counters().timeout_cr.value(), 1u);
  EXPECT_EQ(w.b.receiver().state(), RxState::kIdle);
  // Timed out exactly N_Cr after the second CF arrived.
  const auto second_cf = std::find_if(w.log.begin(), w.log.end(), [](const Sent& s) {
    return s.from == 'A' && frame_type(s.frame) == FrameType::kConsecutive && (s.frame.data[0] & 0xF) == 2;
  });
  ASSERT_NE(second_cf, w.log.end());
  EXPECT_EQ(w.now, second_cf->t + w.latency + ms(150));
}

TEST(IsoTpErrors, OverflowWhenTheMessageIsTooLong) {
  Config b = config_b();
  b.max_rx_len = 100;
  Wire w(config_a(), b);
  const auto msg = pattern(101);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  EXPECT_TRUE(w.got_b.empty());
  EXPECT_EQ(w.a.sender().result(), TxResult::kOverflow);
  EXPECT_EQ(w.a.sender().counters().overflow.value(), 1u);
  EXPECT_EQ(w.b.receiver().counters().overflow.value(), 1u);
  ASSERT_EQ(w.log.size(), 2u);
  EXPECT_EQ(w.log[1].frame.data[0], 0x32);
  // A message that fits still goes through afterwards.
  const auto ok_msg = pattern(100);
  ASSERT_EQ(w.a.send(ok_msg.data(), ok_msg.size()), Status::kOk);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  // An escaped 32-bit FF length beyond 4095 is answered with OVERFLOW as well.
  Receiver r(config_b());
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 0x00, 0x00, 0x01, 0x00, 0x00, 0xAA, 0xBB}), 0), RxEvent::kRejected);
  hal::CanFrame fc;
  ASSERT_TRUE(r.poll(0, fc));
  EXPECT_EQ(fc.data[0], 0x32);
}

TEST(IsoTpErrors, WaitFramesThenContinue) {
  Wire w;
  w.b.receiver().set_hold(true);
  const auto msg = pattern(300);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run(ms(350));  // WAIT at ~0.1, 100.1, 200.1, 300.1 ms
  EXPECT_TRUE(w.got_b.empty());
  EXPECT_EQ(w.b.receiver().counters().wait_sent.value(), 4u);
  EXPECT_EQ(w.a.sender().counters().wait_frames.value(), 4u);
  EXPECT_TRUE(w.a.sender().busy());
  w.b.receiver().set_hold(false);
  w.run();
  ASSERT_EQ(w.got_b.size(), 1u);
  EXPECT_EQ(w.got_b[0], msg);
  EXPECT_EQ(w.a.sender().result(), TxResult::kDone);
}

TEST(IsoTpErrors, SenderAbortsAfterTooManyWaits) {
  Config a = config_a();
  a.max_wait_rx = 2;
  Wire w(a, config_b());
  w.b.receiver().set_hold(true);
  const auto msg = pattern(300);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  EXPECT_EQ(w.a.sender().result(), TxResult::kWaitLimit);
  EXPECT_EQ(w.a.sender().counters().wait_limit.value(), 1u);
  EXPECT_EQ(w.a.sender().counters().wait_frames.value(), 3u);
}

TEST(IsoTpErrors, ReceiverGivesUpAfterItsWaitBudget) {
  Config b = config_b();
  b.max_wait_tx = 3;
  Wire w(config_a(), b);
  w.b.receiver().set_hold(true);
  const auto msg = pattern(300);
  ASSERT_EQ(w.a.send(msg.data(), msg.size()), Status::kOk);
  w.run();
  EXPECT_EQ(w.b.receiver().counters().wait_sent.value(), 3u);
  EXPECT_EQ(w.b.receiver().counters().wait_limit.value(), 1u);
  EXPECT_EQ(w.b.receiver().state(), RxState::kIdle);
  EXPECT_EQ(w.a.sender().result(), TxResult::kTimeoutBs);
}

TEST(IsoTpErrors, InvalidFlowStatusAborts) {
  Sender s(config_a());
  const auto msg = pattern(50);
  ASSERT_EQ(s.start(msg.data(), msg.size()), Status::kOk);
  hal::CanFrame f;
  ASSERT_TRUE(s.poll(0, f));
  s.on_frame(raw(kIdB, {0x35, 0, 0}), 10);
  EXPECT_EQ(s.result(), TxResult::kInvalidFlowStatus);
  EXPECT_EQ(s.counters().invalid_flow_status.value(), 1u);
  // Short FC, and FC while idle.
  s.on_frame(raw(kIdB, {0x30, 0}), 20);
  EXPECT_EQ(s.counters().bad_length.value(), 1u);
  s.on_frame(raw(kIdB, {0x30, 0, 0}), 20);
  EXPECT_EQ(s.counters().unexpected_frame.value(), 1u);
}

TEST(IsoTpErrors, BadLengthsAreCountedAndIgnored) {
  Receiver r(config_b());
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x05, 1, 2, 3}), 0), RxEvent::kRejected);              // SF_DL 5 > 3 bytes
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x00, 1, 2, 3, 4, 5, 6, 7}), 0), RxEvent::kRejected);  // SF_DL 0 classic
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 0x07, 1, 2, 3, 4, 5, 6}), 0), RxEvent::kRejected);  // FF_DL 7
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 0x20, 1, 2, 3, 4, 5}), 0), RxEvent::kRejected);     // FF DLC 7
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 0x00, 0, 0, 0x0F, 0xFF, 1, 2}), 0),
            RxEvent::kRejected);  // escape <= 4095
  EXPECT_EQ(r.counters().bad_length.value(), 5u);
  // A short CF that is not the last aborts the reception.
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 30, 1, 2, 3, 4, 5, 6}), 0), RxEvent::kStarted);
  hal::CanFrame fc;
  ASSERT_TRUE(r.poll(0, fc));
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x21, 1, 2, 3}), 1), RxEvent::kRejected);
  EXPECT_EQ(r.counters().bad_length.value(), 6u);
  EXPECT_EQ(r.state(), RxState::kIdle);
  // Unknown PCI, remote frames, other ids.
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x40, 1}), 2), RxEvent::kRejected);
  EXPECT_EQ(r.counters().invalid_pci.value(), 1u);
  hal::CanFrame rtr = raw(kIdA, {});
  rtr.rtr = true;
  EXPECT_EQ(r.on_frame(rtr, 3), RxEvent::kIgnored);
  EXPECT_EQ(r.on_frame(raw(0x123, {0x01, 1}), 3), RxEvent::kIgnored);
  EXPECT_EQ(r.counters().completed.value(), 0u);
}

TEST(IsoTpErrors, UnexpectedAndInterruptingFrames) {
  Receiver r(config_b());
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x21, 1, 2, 3, 4, 5, 6, 7}), 0), RxEvent::kRejected);
  EXPECT_EQ(r.counters().unexpected_frame.value(), 1u);
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x10, 30, 1, 2, 3, 4, 5, 6}), 0), RxEvent::kStarted);
  // A CF before our FC went out is unexpected too.
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x21, 1, 2, 3, 4, 5, 6, 7}), 0), RxEvent::kRejected);
  EXPECT_EQ(r.counters().unexpected_frame.value(), 2u);
  hal::CanFrame fc;
  ASSERT_TRUE(r.poll(0, fc));
  // A new SF interrupts the running reception and is delivered.
  EXPECT_EQ(r.on_frame(raw(kIdA, {0x02, 0xAB, 0xCD}), 1), RxEvent::kComplete);
  EXPECT_EQ(r.counters().interrupted.value(), 1u);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.data()[1], 0xCD);
  // FD frames on a classic link are rejected.
  hal::CanFrame fd = raw(kIdA, {0x01, 0x55});
  fd.fd = true;
  EXPECT_EQ(r.on_frame(fd, 2), RxEvent::kRejected);
  EXPECT_EQ(r.counters().unexpected_frame.value(), 3u);
}

TEST(IsoTpErrors, SenderAbortAndResultNames) {
  Sender s(config_a());
  const auto msg = pattern(40);
  ASSERT_EQ(s.start(msg.data(), msg.size()), Status::kOk);
  s.abort();
  EXPECT_EQ(s.result(), TxResult::kAborted);
  EXPECT_EQ(s.counters().aborted.value(), 1u);
  EXPECT_STREQ(to_string(TxResult::kTimeoutBs), "timeout-N_Bs");
}

TEST(IsoTpFuzzLike, RandomFrameStreamsNeverBreakInvariants) {
  std::mt19937 rng(0xF00D);
  Endpoint e(config_b());
  for (int i = 0; i < 200000; ++i) {
    hal::CanFrame f;
    f.id = (rng() & 3) ? kIdA : kIdB;
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (std::uint8_t k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
    if (f.len > 0 && (rng() & 1)) f.data[0] = static_cast<std::uint8_t>((rng() % 4) << 4 | (f.data[0] & 0xF));
    const TimeNs t = static_cast<TimeNs>(i) * us(50);
    if (e.on_frame(f, t) == RxEvent::kComplete) {
      ASSERT_GE(e.receiver().size(), 1u);
      ASSERT_LE(e.receiver().size(), kMaxMessageLen);
    }
    hal::CanFrame out;
    while (e.poll(t, out)) ASSERT_TRUE(hal::is_well_formed(out));
    ASSERT_LE(e.receiver().received_len(), kMaxMessageLen);
  }
}

TEST(IsoTpAllocation, TransfersDoNotAllocate) {
  Config b = config_b();
  b.block_size = 8;
  // Two endpoints wired directly (no containers), one frame at a time.
  const auto msg = pattern(kMaxMessageLen);
  Endpoint tx(config_a()), rx(b);
  gk::test::AllocGuard guard;
  ASSERT_EQ(tx.send(msg.data(), msg.size()), Status::kOk);
  hal::CanFrame f;
  TimeNs now = 0;
  bool done = false;
  for (int i = 0; i < 10000 && !done; ++i, now += us(10)) {
    while (tx.poll(now, f)) done = rx.on_frame(f, now) == RxEvent::kComplete || done;
    while (rx.poll(now, f)) tx.on_frame(f, now);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  guard.disarm();
  EXPECT_TRUE(done);
  EXPECT_TRUE(std::equal(msg.begin(), msg.end(), rx.receiver().data()));
}

}  // namespace
}  // namespace gk::proto::isotp
