// libFuzzer target for ISO-TP reassembly and flow control.
// Input: 4 configuration bytes, then a stream of (time step byte, frame) pairs fed to an endpoint
// whose peer is the fuzzer; frames with the data id go to its receiver, flow control to its sender
// (which is kept busy with a message whose length comes from the input).
// Properties: no crash or sanitizer report; every frame the endpoint emits is well-formed, on its
// tx id, of the configured kind, and within the configured length; a completed message has a
// length in 1..max_rx_len; counters only grow; next_action_ns() never lies about pending output.
// A second phase replays a message through a real sender/receiver pair with losses chosen by the
// input: whatever completes has the sent length, and the sent bytes when nothing was lost.
#include <cstdint>
#include <cstring>

#include "hal/protocol/isotp.hpp"
#include "tests/fuzz/fuzz_frame_reader.hpp"

namespace {

using gk::TimeNs;
using gk::fuzz::require;
using gk::hal::CanFrame;
namespace tp = gk::proto::isotp;

constexpr std::uint32_t kData = 0x7E0;  // fuzzer -> endpoint (its rx id)
constexpr std::uint32_t kOut = 0x7E8;   // endpoint -> fuzzer

void check_out(const tp::Config& c, const CanFrame& f) {
  require(gk::hal::is_well_formed(f));
  require(f.id == c.tx_id && f.extended == c.extended_id && f.fd == c.fd && !f.rtr && !f.error);
  require(f.len >= 1 && f.len <= c.frame_len);
  require(tp::frame_type(f) != tp::FrameType::kInvalid);
}

void phase_endpoint(gk::fuzz::FrameReader& r, tp::Config& c) {
  tp::Endpoint e(c);
  std::uint8_t msg[tp::kMaxMessageLen];
  for (std::size_t i = 0; i < sizeof msg; ++i) msg[i] = static_cast<std::uint8_t>(i * 7);
  const std::size_t tx_len = 1 + ((static_cast<std::size_t>(r.byte()) << 4) % tp::kMaxMessageLen);
  require(e.send(msg, tx_len) == gk::Status::kOk);
  TimeNs now = 0;
  std::uint32_t completed_before = 0;
  CanFrame in;
  CanFrame out;
  for (int i = 0; i < 200 && r.remaining() > 0; ++i) {
    now += static_cast<TimeNs>(r.byte()) * gk::us(137);
    if (!r.next(in)) break;
    // Steer most frames to the data id so the state machines are exercised.
    if (!in.extended && (in.id & 1)) in.id = kData;
    const tp::RxEvent ev = e.on_frame(in, now);
    if (ev == tp::RxEvent::kComplete) {
      require(e.receiver().has_message());
      require(e.receiver().size() >= 1 && e.receiver().size() <= c.max_rx_len);
    }
    require(e.receiver().received_len() <= tp::kMaxMessageLen);
    require(e.receiver().counters().completed.value() >= completed_before);
    completed_before = e.receiver().counters().completed.value();
    for (int k = 0; k < 1000 && e.poll(now, out); ++k) check_out(c, out);
    // After polling, nothing may be due at `now` any more.
    require(e.next_action_ns() > now);
    if (!e.sender().busy() && (r.byte() & 1)) (void)e.send(msg, 1 + (i * 97) % tp::kMaxMessageLen);
  }
}

void phase_pair(gk::fuzz::FrameReader& r, const tp::Config& c) {
  tp::Config a = c;
  a.tx_id = kData;
  a.rx_id = kOut;
  tp::Config b = c;
  b.tx_id = kOut;
  b.rx_id = kData;
  tp::Sender tx(a);
  tp::Receiver rx(b);
  std::uint8_t msg[tp::kMaxMessageLen];
  const std::size_t len = 1 + ((static_cast<std::size_t>(r.byte()) << 5 | r.byte()) % tp::kMaxMessageLen);
  for (std::size_t i = 0; i < len; ++i) msg[i] = static_cast<std::uint8_t>(r.byte() ^ i);
  require(tx.start(msg, len) == gk::Status::kOk);
  TimeNs now = 0;
  CanFrame f;
  bool lost = false;
  for (int step = 0; step < 20000 && (tx.busy() || rx.state() != tp::RxState::kIdle); ++step) {
    const std::uint8_t loss = r.remaining() > 0 ? r.byte() : 0xFF;
    if (tx.poll(now, f)) {
      if ((loss & 0x1F) == 0) {
        lost = true;
      } else if (rx.on_frame(f, now) == tp::RxEvent::kComplete) {
        require(rx.size() == len);
        // Without losses the bytes must be the sender's. (Losing exactly 16k CFs keeps the 4-bit
        // sequence aligned and is undetectable by ISO-TP itself, so lossy runs check the length only.)
        if (!lost) require(std::memcmp(rx.data(), msg, len) == 0);
      }
    }
    if (rx.poll(now, f) && (loss & 0xE0) != 0) tx.on_frame(f, now);
    const TimeNs next = tx.next_action_ns() < rx.next_action_ns() ? tx.next_action_ns() : rx.next_action_ns();
    if (next == tp::kNever) break;
    now = next > now ? next : now + 1;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gk::fuzz::FrameReader r(data, size);
  tp::Config c;
  const std::uint8_t b0 = r.byte();
  c.tx_id = kOut;
  c.rx_id = kData;
  c.fd = (b0 & 0x01) != 0;
  c.frame_len = c.fd ? gk::hal::fd_dlc_to_len(static_cast<std::uint8_t>(8 + (b0 >> 1) % 8)) : 8;
  c.padding = (b0 & 0x10) != 0;
  c.block_size = r.byte() % 5;
  c.st_min = r.byte();
  c.max_rx_len = 1 + (static_cast<std::size_t>(r.byte()) << 4) % tp::kMaxMessageLen;
  c.max_wait_rx = 2;
  c.n_bs_ns = gk::ms(20);
  c.n_cr_ns = gk::ms(20);
  require(tp::validate(c) == gk::Status::kOk);
  if (b0 & 0x80) {
    phase_pair(r, c);
  } else {
    phase_endpoint(r, c);
  }
  return 0;
}
