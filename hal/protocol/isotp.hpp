#pragma once
// ISO-TP (ISO 15765-2) segmentation over CAN: normal addressing, one id pair per link, messages
// of 1..4095 bytes, classic 8-byte frames or CAN FD frames up to 64 bytes.
//   N_PCI high nibble: 0 single frame (SF), 1 first frame (FF, 12-bit length), 2 consecutive
//   frame (CF, 4-bit sequence number, first CF = 1, wraps 15 -> 0), 3 flow control (FC:
//   status 0 CTS / 1 WAIT / 2 OVERFLOW, block size, STmin).
// Allocation-free state machines with fixed 4095-byte buffers. No clock reads: every call gets
// the caller's monotonic time `now` (ns), so lockstep simulation and real time run the same code.
// Real-time safe; bounded work per call (one frame in, at most one frame out).
//
// Roles on a link with ids A (this side sends) and B (this side listens):
//   Sender    sends SF/FF/CF on A, consumes FC arriving on B.
//   Receiver  consumes SF/FF/CF arriving on B, sends FC on A.
//   Endpoint  both, dispatching frames on B by PCI type (full duplex).
// Timeouts: N_Bs (sender waits for FC), N_Cr (receiver waits for CF). N_As/N_Ar (transmit
// confirmation) are not modelled: a frame handed out by poll() counts as sent.

#include <cstddef>
#include <cstdint>
#include <limits>

#include "hal/api/can_frame.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::proto::isotp {

inline constexpr std::size_t kMaxMessageLen = 4095;
inline constexpr TimeNs kNever = std::numeric_limits<TimeNs>::max();

enum class FrameType : std::uint8_t {
  kSingle = 0,
  kFirst = 1,
  kConsecutive = 2,
  kFlowControl = 3,
  kInvalid = 4
};
enum class FlowStatus : std::uint8_t { kContinue = 0, kWait = 1, kOverflow = 2 };

// STmin byte -> minimum separation time. 0x00..0x7F = 0..127 ms, 0xF1..0xF9 = 100..900 us,
// reserved values are treated as 127 ms (ISO 15765-2).
constexpr DurationNs st_min_to_ns(std::uint8_t v) {
  if (v <= 0x7F) return ms(v);
  if (v >= 0xF1 && v <= 0xF9) return us(100 * (v - 0xF0));
  return ms(127);
}
// Smallest STmin byte whose time is >= d (d > 127 ms gives 0x7F).
constexpr std::uint8_t ns_to_st_min(DurationNs d) {
  if (d <= 0) return 0x00;
  if (d <= us(900)) {
    const DurationNs hundreds = (d + us(100) - 1) / us(100);
    return static_cast<std::uint8_t>(0xF0 + hundreds);
  }
  const DurationNs millis = (d + ms(1) - 1) / ms(1);
  return millis >= 127 ? std::uint8_t{0x7F} : static_cast<std::uint8_t>(millis);
}

struct Config {
  std::uint32_t tx_id = 0;     // id this side transmits on
  std::uint32_t rx_id = 0;     // id this side listens to
  bool extended_id = false;    // 29-bit ids
  bool fd = false;             // CAN FD frames (frame_len may then exceed 8)
  bool brs = false;            // FD bit-rate switch on transmitted frames
  std::uint8_t frame_len = 8;  // TX_DL: 8 for classic; a valid FD length 8..64 when fd
  bool padding = true;         // pad transmitted frames to 8 bytes (FD: to the next valid length)
  std::uint8_t padding_byte = 0xCC;
  // Receiver: what this side advertises in its flow control frames.
  std::uint8_t block_size = 0;              // CFs per FC, 0 = all remaining CFs without further FC
  std::uint8_t st_min = 0;                  // STmin byte the peer must respect between CFs
  std::size_t max_rx_len = kMaxMessageLen;  // a longer FF is answered with FC OVERFLOW
  DurationNs n_cr_ns = ms(1000);            // receiver: max gap before the next CF
  DurationNs wait_interval_ns = ms(100);    // receiver: FC WAIT repeat period while held (< peer N_Bs)
  std::uint8_t max_wait_tx = 8;             // receiver: N_WFTmax, WAIT frames sent in a row before giving up
  // Sender.
  DurationNs n_bs_ns = ms(1000);  // sender: max wait for a flow control frame
  std::uint8_t max_wait_rx = 16;  // sender: WAIT frames accepted in a row before aborting
};
// kInvalid when ids, frame length, limits or timeouts are inconsistent.
Status validate(const Config& config);

// PCI type of a frame's first byte (kInvalid for an empty frame or nibble > 3).
FrameType frame_type(const hal::CanFrame& frame);

struct FlowControl {
  FlowStatus status = FlowStatus::kContinue;
  std::uint8_t block_size = 0;
  std::uint8_t st_min = 0;
};
// kMalformed for a non-FC frame or one shorter than 3 bytes, kUnsupported for a reserved flow status.
Expected<FlowControl> decode_flow_control(const hal::CanFrame& frame);
hal::CanFrame encode_flow_control(const Config& config, const FlowControl& fc);

// ---- Sender ----
enum class TxState : std::uint8_t { kIdle, kSendFirst, kWaitFlowControl, kSendConsecutive };
enum class TxResult : std::uint8_t {
  kNone,  // nothing sent yet
  kInProgress,
  kDone,
  kTimeoutBs,          // no FC within N_Bs
  kOverflow,           // receiver answered FC OVERFLOW
  kWaitLimit,          // more than max_wait_rx WAIT frames in a row
  kInvalidFlowStatus,  // FC with a reserved flow status
  kAborted,            // abort() by the caller
};
const char* to_string(TxResult r);

struct SenderCounters {
  Counter started;
  Counter completed;
  Counter busy_rejected;  // start() while a transfer was running
  Counter timeout_bs;
  Counter wait_frames;  // WAIT frames received
  Counter wait_limit;
  Counter overflow;
  Counter invalid_flow_status;
  Counter unexpected_frame;  // FC while not waiting for one
  Counter bad_length;        // FC shorter than 3 bytes
  Counter aborted;
};

class Sender {
 public:
  explicit Sender(const Config& config);
  // Copies `len` bytes and queues the transfer. kFull while busy, kInvalid for len 0 or too long.
  Status start(const std::uint8_t* data, std::size_t len);
  // Emits the next frame due at `now` (at most one per call); true when `out` was written.
  // Also detects the N_Bs timeout.
  bool poll(TimeNs now, hal::CanFrame& out);
  // Feeds a frame received on rx_id; anything but a flow control frame is ignored.
  void on_frame(const hal::CanFrame& frame, TimeNs now);
  void abort();

  bool busy() const { return state_ != TxState::kIdle; }
  TxState state() const { return state_; }
  TxResult result() const { return result_; }
  // When poll() next has work (a frame due or a timeout); kNever when idle. 0 = now.
  TimeNs next_action_ns() const;
  const SenderCounters& counters() const { return counters_; }
  const Config& config() const { return config_; }

 private:
  void fail(TxResult r);
  std::uint8_t tx_len(std::size_t used) const;

  Config config_;
  std::uint8_t buf_[kMaxMessageLen] = {};
  std::size_t len_ = 0;
  std::size_t offset_ = 0;
  std::uint8_t sn_ = 0;
  std::uint8_t block_size_ = 0;
  std::uint8_t block_count_ = 0;
  std::uint8_t wait_count_ = 0;
  DurationNs st_min_ns_ = 0;
  TimeNs deadline_ = 0;
  TimeNs next_cf_ = 0;
  TxState state_ = TxState::kIdle;
  TxResult result_ = TxResult::kNone;
  SenderCounters counters_;
};

// ---- Receiver ----
enum class RxEvent : std::uint8_t {
  kIgnored,   // not for this receiver (other id, flow control, remote/error frame)
  kStarted,   // a first frame was accepted
  kProgress,  // a consecutive frame was accepted
  kComplete,  // a message is ready: data()/size() until the next SF/FF arrives
  kRejected,  // a protocol error was detected and counted (reception aborted or frame dropped)
};

struct ReceiverCounters {
  Counter single_frames;
  Counter first_frames;
  Counter completed;
  Counter flow_controls_sent;
  Counter wait_sent;
  Counter wait_limit;        // gave up after max_wait_tx WAITs
  Counter unexpected_frame;  // CF while not receiving, FC on the data id, FD frame on a classic link
  Counter wrong_sequence;
  Counter timeout_cr;
  Counter overflow;     // FF longer than max_rx_len (answered with FC OVERFLOW)
  Counter bad_length;   // SF/FF/CF whose length fields disagree with the frame
  Counter interrupted;  // new SF/FF while a reception was running
  Counter invalid_pci;
};

enum class RxState : std::uint8_t { kIdle, kSendFlowControl, kReceiving, kSendOverflow };

class Receiver {
 public:
  explicit Receiver(const Config& config);
  RxEvent on_frame(const hal::CanFrame& frame, TimeNs now);
  // Emits a due flow control frame (CTS, WAIT or OVERFLOW); detects the N_Cr timeout.
  bool poll(TimeNs now, hal::CanFrame& out);
  // While held, first frames and block ends are answered with WAIT (repeated every
  // wait_interval_ns, at most max_wait_tx in a row) instead of CTS.
  void set_hold(bool hold) { hold_ = hold; }
  void abort();

  bool has_message() const { return complete_; }
  const std::uint8_t* data() const { return buf_; }
  std::size_t size() const { return complete_ ? len_ : 0; }
  RxState state() const { return state_; }
  std::size_t expected_len() const { return len_; }
  std::size_t received_len() const { return received_; }
  TimeNs next_action_ns() const;
  const ReceiverCounters& counters() const { return counters_; }
  const Config& config() const { return config_; }

 private:
  RxEvent on_single(const hal::CanFrame& frame);
  RxEvent on_first(const hal::CanFrame& frame, TimeNs now);
  RxEvent on_consecutive(const hal::CanFrame& frame, TimeNs now);
  void check_timeout(TimeNs now);

  Config config_;
  std::uint8_t buf_[kMaxMessageLen] = {};
  std::size_t len_ = 0;
  std::size_t received_ = 0;
  std::uint8_t rx_dl_ = 8;
  std::uint8_t expected_sn_ = 1;
  std::uint8_t block_count_ = 0;
  std::uint8_t wait_count_ = 0;
  TimeNs deadline_ = 0;
  TimeNs next_wait_ = 0;
  bool hold_ = false;
  bool complete_ = false;
  RxState state_ = RxState::kIdle;
  ReceiverCounters counters_;
};

// ---- Endpoint: sender + receiver on one id pair ----
class Endpoint {
 public:
  explicit Endpoint(const Config& config) : sender_(config), receiver_(config) {}
  Status send(const std::uint8_t* data, std::size_t len) { return sender_.start(data, len); }
  // Frames on rx_id: flow control goes to the sender, SF/FF/CF to the receiver.
  RxEvent on_frame(const hal::CanFrame& frame, TimeNs now);
  // The receiver's flow control first (the peer waits on it), then the sender's next frame.
  bool poll(TimeNs now, hal::CanFrame& out);
  TimeNs next_action_ns() const;
  Sender& sender() { return sender_; }
  Receiver& receiver() { return receiver_; }
  const Sender& sender() const { return sender_; }
  const Receiver& receiver() const { return receiver_; }

 private:
  Sender sender_;
  Receiver receiver_;
};

}  // namespace gk::proto::isotp
