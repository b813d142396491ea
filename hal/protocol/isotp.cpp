#include "hal/protocol/isotp.hpp"

#include <algorithm>
#include <cstring>

namespace gk::proto::isotp {

namespace {

constexpr std::uint8_t kPciSingle = 0x00;
constexpr std::uint8_t kPciFirst = 0x10;
constexpr std::uint8_t kPciConsecutive = 0x20;
constexpr std::uint8_t kPciFlowControl = 0x30;

// Makes a config memory-safe whatever the caller passed (validate() reports the problems).
Config sanitize(Config c) {
  if (!c.fd || c.frame_len < 8 || !hal::is_valid_fd_len(c.frame_len)) c.frame_len = 8;
  if (!c.fd) c.brs = false;
  c.max_rx_len = std::clamp<std::size_t>(c.max_rx_len, 1, kMaxMessageLen);
  return c;
}

bool matches(const hal::CanFrame& f, const Config& c) {
  return hal::is_well_formed(f) && !f.rtr && !f.error && f.extended == c.extended_id && f.id == c.rx_id;
}

// A frame on tx_id with `len` bytes pre-filled with the padding byte.
hal::CanFrame make(const Config& c, std::uint8_t len) {
  hal::CanFrame f;
  f.id = c.tx_id;
  f.extended = c.extended_id;
  f.fd = c.fd;
  f.brs = c.fd && c.brs;
  f.len = len;
  std::memset(f.data.data(), c.padding_byte, len);
  return f;
}

// Frame length for `used` payload bytes (PCI included).
std::uint8_t frame_len_for(const Config& c, std::size_t used) {
  const auto u = static_cast<std::uint8_t>(used);
  if (!c.fd) return c.padding ? std::uint8_t{8} : u;
  const std::uint8_t l = hal::fd_dlc_to_len(hal::len_to_fd_dlc(u));
  return (c.padding && l < 8) ? std::uint8_t{8} : l;
}

}  // namespace

Status validate(const Config& c) {
  const std::uint32_t mask = c.extended_id ? hal::kEffMask : hal::kSffMask;
  if (c.tx_id > mask || c.rx_id > mask || c.tx_id == c.rx_id) return Status::kInvalid;
  if (!c.fd && (c.frame_len != 8 || c.brs)) return Status::kInvalid;
  if (c.fd && (c.frame_len < 8 || !hal::is_valid_fd_len(c.frame_len))) return Status::kInvalid;
  if (c.max_rx_len < 1 || c.max_rx_len > kMaxMessageLen) return Status::kInvalid;
  if (c.n_cr_ns <= 0 || c.n_bs_ns <= 0 || c.wait_interval_ns <= 0) return Status::kInvalid;
  return Status::kOk;
}

FrameType frame_type(const hal::CanFrame& frame) {
  if (frame.len == 0 || frame.len > hal::kFdMaxLen) return FrameType::kInvalid;
  const std::uint8_t nibble = frame.data[0] >> 4;
  return nibble <= 3 ? static_cast<FrameType>(nibble) : FrameType::kInvalid;
}

Expected<FlowControl> decode_flow_control(const hal::CanFrame& frame) {
  if (frame_type(frame) != FrameType::kFlowControl || frame.len < 3) return Status::kMalformed;
  const std::uint8_t fs = frame.data[0] & 0x0F;
  if (fs > 2) return Status::kUnsupported;
  return FlowControl{static_cast<FlowStatus>(fs), frame.data[1], frame.data[2]};
}

hal::CanFrame encode_flow_control(const Config& config, const FlowControl& fc) {
  const Config c = sanitize(config);
  hal::CanFrame f = make(c, c.padding ? std::uint8_t{8} : std::uint8_t{3});
  f.data[0] = static_cast<std::uint8_t>(kPciFlowControl | static_cast<std::uint8_t>(fc.status));
  f.data[1] = fc.block_size;
  f.data[2] = fc.st_min;
  return f;
}

const char* to_string(TxResult r) {
  switch (r) {
    case TxResult::kNone:
      return "none";
    case TxResult::kInProgress:
      return "in-progress";
    case TxResult::kDone:
      return "done";
    case TxResult::kTimeoutBs:
      return "timeout-N_Bs";
    case TxResult::kOverflow:
      return "overflow";
    case TxResult::kWaitLimit:
      return "wait-limit";
    case TxResult::kInvalidFlowStatus:
      return "invalid-flow-status";
    case TxResult::kAborted:
      return "aborted";
  }
  return "unknown";
}

// ---------------------------------------------------------------- Sender

Sender::Sender(const Config& config) : config_(sanitize(config)) {}

Status Sender::start(const std::uint8_t* data, std::size_t len) {
  if (busy()) {
    counters_.busy_rejected.inc();
    return Status::kFull;
  }
  if (data == nullptr || len == 0 || len > kMaxMessageLen) return Status::kInvalid;
  std::memcpy(buf_, data, len);
  len_ = len;
  offset_ = 0;
  state_ = TxState::kSendFirst;
  result_ = TxResult::kInProgress;
  counters_.started.inc();
  return Status::kOk;
}

void Sender::fail(TxResult r) {
  state_ = TxState::kIdle;
  result_ = r;
}

void Sender::abort() {
  if (!busy()) return;
  counters_.aborted.inc();
  fail(TxResult::kAborted);
}

std::uint8_t Sender::tx_len(std::size_t used) const {
  return frame_len_for(config_, used);
}

bool Sender::poll(TimeNs now, hal::CanFrame& out) {
  const std::size_t fl = config_.frame_len;
  switch (state_) {
    case TxState::kIdle:
      return false;
    case TxState::kSendFirst: {
      if (len_ <= 7) {  // classic single frame (also used on FD links for short messages)
        out = make(config_, tx_len(1 + len_));
        out.data[0] = static_cast<std::uint8_t>(kPciSingle | len_);
        std::memcpy(&out.data[1], buf_, len_);
      } else if (config_.fd && fl > 8 && len_ <= fl - 2) {  // FD single frame with escaped length
        out = make(config_, tx_len(2 + len_));
        out.data[0] = kPciSingle;
        out.data[1] = static_cast<std::uint8_t>(len_);
        std::memcpy(&out.data[2], buf_, len_);
      } else {  // first frame, 12-bit length
        out = make(config_, static_cast<std::uint8_t>(fl));
        out.data[0] = static_cast<std::uint8_t>(kPciFirst | ((len_ >> 8) & 0x0F));
        out.data[1] = static_cast<std::uint8_t>(len_ & 0xFF);
        offset_ = fl - 2;
        std::memcpy(&out.data[2], buf_, offset_);
        sn_ = 1;
        block_count_ = 0;
        wait_count_ = 0;
        deadline_ = now + config_.n_bs_ns;
        state_ = TxState::kWaitFlowControl;
        return true;
      }
      state_ = TxState::kIdle;
      result_ = TxResult::kDone;
      counters_.completed.inc();
      return true;
    }
    case TxState::kWaitFlowControl:
      if (now >= deadline_) {
        counters_.timeout_bs.inc();
        fail(TxResult::kTimeoutBs);
      }
      return false;
    case TxState::kSendConsecutive: {
      if (now < next_cf_) return false;
      const std::size_t n = std::min(fl - 1, len_ - offset_);
      out = make(config_, tx_len(1 + n));
      out.data[0] = static_cast<std::uint8_t>(kPciConsecutive | sn_);
      std::memcpy(&out.data[1], buf_ + offset_, n);
      offset_ += n;
      sn_ = static_cast<std::uint8_t>((sn_ + 1) & 0x0F);
      if (offset_ >= len_) {
        state_ = TxState::kIdle;
        result_ = TxResult::kDone;
        counters_.completed.inc();
        return true;
      }
      if (block_size_ != 0 && ++block_count_ >= block_size_) {
        block_count_ = 0;
        wait_count_ = 0;
        deadline_ = now + config_.n_bs_ns;
        state_ = TxState::kWaitFlowControl;
      } else {
        next_cf_ = now + st_min_ns_;
      }
      return true;
    }
  }
  return false;
}

void Sender::on_frame(const hal::CanFrame& frame, TimeNs now) {
  if (!matches(frame, config_) || frame_type(frame) != FrameType::kFlowControl) return;
  if (frame.fd && !config_.fd) {
    counters_.unexpected_frame.inc();
    return;
  }
  if (frame.len < 3) {
    counters_.bad_length.inc();
    return;
  }
  if (state_ != TxState::kWaitFlowControl) {
    counters_.unexpected_frame.inc();
    return;
  }
  if (now >= deadline_) {
    counters_.timeout_bs.inc();
    fail(TxResult::kTimeoutBs);
    return;
  }
  switch (frame.data[0] & 0x0F) {
    case static_cast<std::uint8_t>(FlowStatus::kContinue):
      block_size_ = frame.data[1];
      st_min_ns_ = st_min_to_ns(frame.data[2]);
      block_count_ = 0;
      wait_count_ = 0;
      next_cf_ = now;  // the first CF of a block may follow the FC at once
      state_ = TxState::kSendConsecutive;
      return;
    case static_cast<std::uint8_t>(FlowStatus::kWait):
      counters_.wait_frames.inc();
      if (++wait_count_ > config_.max_wait_rx) {
        counters_.wait_limit.inc();
        fail(TxResult::kWaitLimit);
        return;
      }
      deadline_ = now + config_.n_bs_ns;
      return;
    case static_cast<std::uint8_t>(FlowStatus::kOverflow):
      counters_.overflow.inc();
      fail(TxResult::kOverflow);
      return;
    default:
      counters_.invalid_flow_status.inc();
      fail(TxResult::kInvalidFlowStatus);
      return;
  }
}

TimeNs Sender::next_action_ns() const {
  switch (state_) {
    case TxState::kIdle:
      return kNever;
    case TxState::kSendFirst:
      return 0;
    case TxState::kWaitFlowControl:
      return deadline_;
    case TxState::kSendConsecutive:
      return next_cf_;
  }
  return kNever;
}

// ---------------------------------------------------------------- Receiver

Receiver::Receiver(const Config& config) : config_(sanitize(config)) {}

void Receiver::abort() {
  state_ = RxState::kIdle;
  complete_ = false;
}

void Receiver::check_timeout(TimeNs now) {
  if (state_ == RxState::kReceiving && now >= deadline_) {
    counters_.timeout_cr.inc();
    state_ = RxState::kIdle;
  }
}

RxEvent Receiver::on_frame(const hal::CanFrame& frame, TimeNs now) {
  if (!matches(frame, config_)) return RxEvent::kIgnored;
  if (frame.fd && !config_.fd) {
    counters_.unexpected_frame.inc();
    return RxEvent::kRejected;
  }
  check_timeout(now);
  switch (frame_type(frame)) {
    case FrameType::kSingle:
      return on_single(frame);
    case FrameType::kFirst:
      return on_first(frame, now);
    case FrameType::kConsecutive:
      return on_consecutive(frame, now);
    case FrameType::kFlowControl:
      return RxEvent::kIgnored;  // belongs to this side's sender
    case FrameType::kInvalid:
      break;
  }
  counters_.invalid_pci.inc();
  return RxEvent::kRejected;
}

RxEvent Receiver::on_single(const hal::CanFrame& frame) {
  std::size_t sf_dl = 0;
  std::size_t offset = 1;
  if (frame.len <= 8) {
    sf_dl = frame.data[0] & 0x0F;
    if (sf_dl == 0 || sf_dl + 1 > frame.len) {
      counters_.bad_length.inc();
      return RxEvent::kRejected;
    }
  } else {
    if ((frame.data[0] & 0x0F) != 0) {
      counters_.bad_length.inc();
      return RxEvent::kRejected;
    }
    sf_dl = frame.data[1];
    offset = 2;
    if (sf_dl == 0 || sf_dl + 2 > frame.len) {
      counters_.bad_length.inc();
      return RxEvent::kRejected;
    }
  }
  if (sf_dl > config_.max_rx_len) {
    counters_.overflow.inc();
    return RxEvent::kRejected;
  }
  if (state_ != RxState::kIdle) counters_.interrupted.inc();
  std::memcpy(buf_, &frame.data[offset], sf_dl);
  len_ = sf_dl;
  received_ = sf_dl;
  complete_ = true;
  state_ = RxState::kIdle;
  counters_.single_frames.inc();
  counters_.completed.inc();
  return RxEvent::kComplete;
}

RxEvent Receiver::on_first(const hal::CanFrame& frame, TimeNs now) {
  const std::uint8_t len = frame.len;
  if (len < 8 || (len > 8 && !frame.fd)) {
    counters_.bad_length.inc();
    return RxEvent::kRejected;
  }
  std::size_t ff_dl = (static_cast<std::size_t>(frame.data[0] & 0x0F) << 8) | frame.data[1];
  std::size_t offset = 2;
  if (ff_dl == 0) {  // escape: 32-bit length, only legal above 4095 bytes
    ff_dl = (static_cast<std::size_t>(frame.data[2]) << 24) |
            (static_cast<std::size_t>(frame.data[3]) << 16) | (static_cast<std::size_t>(frame.data[4]) << 8) |
            frame.data[5];
    offset = 6;
    if (ff_dl <= kMaxMessageLen) {
      counters_.bad_length.inc();
      return RxEvent::kRejected;
    }
  }
  const std::size_t min_ff_dl = len == 8 ? 8 : static_cast<std::size_t>(len) - 1;
  if (ff_dl < min_ff_dl) {
    counters_.bad_length.inc();
    return RxEvent::kRejected;
  }
  if (state_ != RxState::kIdle) counters_.interrupted.inc();
  complete_ = false;
  counters_.first_frames.inc();
  if (ff_dl > config_.max_rx_len) {
    counters_.overflow.inc();
    state_ = RxState::kSendOverflow;
    return RxEvent::kRejected;
  }
  rx_dl_ = len;
  len_ = ff_dl;
  received_ = len - offset;
  std::memcpy(buf_, &frame.data[offset], received_);
  expected_sn_ = 1;
  block_count_ = 0;
  wait_count_ = 0;
  next_wait_ = now;
  state_ = RxState::kSendFlowControl;
  return RxEvent::kStarted;
}

RxEvent Receiver::on_consecutive(const hal::CanFrame& frame, TimeNs now) {
  if (state_ != RxState::kReceiving) {
    counters_.unexpected_frame.inc();
    return RxEvent::kRejected;
  }
  if ((frame.data[0] & 0x0F) != expected_sn_) {
    counters_.wrong_sequence.inc();
    state_ = RxState::kIdle;
    return RxEvent::kRejected;
  }
  const std::size_t remaining = len_ - received_;
  const std::size_t n = std::min<std::size_t>(rx_dl_ - 1, remaining);
  const bool last = n == remaining;
  if (frame.len < n + 1 || frame.len > rx_dl_ || (!last && frame.len != rx_dl_)) {
    counters_.bad_length.inc();
    state_ = RxState::kIdle;
    return RxEvent::kRejected;
  }
  std::memcpy(buf_ + received_, &frame.data[1], n);
  received_ += n;
  expected_sn_ = static_cast<std::uint8_t>((expected_sn_ + 1) & 0x0F);
  if (last) {
    complete_ = true;
    state_ = RxState::kIdle;
    counters_.completed.inc();
    return RxEvent::kComplete;
  }
  deadline_ = now + config_.n_cr_ns;
  if (config_.block_size != 0 && ++block_count_ >= config_.block_size) {
    block_count_ = 0;
    wait_count_ = 0;
    next_wait_ = now;
    state_ = RxState::kSendFlowControl;
  }
  return RxEvent::kProgress;
}

bool Receiver::poll(TimeNs now, hal::CanFrame& out) {
  check_timeout(now);
  switch (state_) {
    case RxState::kSendOverflow:
      out = encode_flow_control(config_, FlowControl{FlowStatus::kOverflow, 0, 0});
      state_ = RxState::kIdle;
      counters_.flow_controls_sent.inc();
      return true;
    case RxState::kSendFlowControl:
      if (hold_) {
        if (now < next_wait_) return false;
        if (wait_count_ >= config_.max_wait_tx) {
          counters_.wait_limit.inc();
          state_ = RxState::kIdle;
          return false;
        }
        out = encode_flow_control(config_, FlowControl{FlowStatus::kWait, 0, 0});
        ++wait_count_;
        next_wait_ = now + config_.wait_interval_ns;
        counters_.wait_sent.inc();
        counters_.flow_controls_sent.inc();
        return true;
      }
      out = encode_flow_control(config_,
                                FlowControl{FlowStatus::kContinue, config_.block_size, config_.st_min});
      block_count_ = 0;
      deadline_ = now + config_.n_cr_ns;
      state_ = RxState::kReceiving;
      counters_.flow_controls_sent.inc();
      return true;
    case RxState::kIdle:
    case RxState::kReceiving:
      return false;
  }
  return false;
}

TimeNs Receiver::next_action_ns() const {
  switch (state_) {
    case RxState::kIdle:
      return kNever;
    case RxState::kSendOverflow:
      return 0;
    case RxState::kSendFlowControl:
      return hold_ ? next_wait_ : 0;
    case RxState::kReceiving:
      return deadline_;
  }
  return kNever;
}

// ---------------------------------------------------------------- Endpoint

RxEvent Endpoint::on_frame(const hal::CanFrame& frame, TimeNs now) {
  if (frame_type(frame) == FrameType::kFlowControl) {
    sender_.on_frame(frame, now);
    return RxEvent::kIgnored;
  }
  return receiver_.on_frame(frame, now);
}

bool Endpoint::poll(TimeNs now, hal::CanFrame& out) {
  if (receiver_.poll(now, out)) return true;
  return sender_.poll(now, out);
}

TimeNs Endpoint::next_action_ns() const {
  return std::min(sender_.next_action_ns(), receiver_.next_action_ns());
}

}  // namespace gk::proto::isotp
