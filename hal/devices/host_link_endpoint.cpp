#include "hal/devices/host_link_endpoint.hpp"

#include <variant>

namespace gk::hal {
namespace {
namespace hl = proto::host_link;
namespace tp = proto::isotp;
}  // namespace

Status HostLinkEndpoint::configure(const HostLinkEndpointConfig& config, CanBus& bus) {
  tp::Config c;
  c.tx_id = config.tx_id;
  c.rx_id = config.rx_id;
  c.n_bs_ns = config.n_bs_ns;
  c.n_cr_ns = config.n_cr_ns;
  c.max_rx_len = hl::kMaxMessageBytes;
  if (config.rx_id == config.tx_id || config.max_frames_per_step == 0 || tp::validate(c) != Status::kOk)
    return Status::kInvalid;
  config_ = config;
  bus_ = &bus;
  isotp_ = tp::Endpoint(c);
  rx_.clear();
  tx_.clear();
  transfer_active_ = false;
  have_pending_frame_ = false;
  tx_sequence_ = 0;
  tx_counter_ = 0;
  guard_ = hl::ReplayGuard(config.session);
  have_rx_sequence_ = false;
  last_reject_ = hl::Reject::kNone;
  counters_ = HostLinkCounters{};
  health_ = DeviceHealth{};
  health_.state = DeviceState::kOperational;
  return Status::kOk;
}

void HostLinkEndpoint::on_message(const std::uint8_t* data, std::size_t len, TimeNs now) {
  hl::Message msg;
  const hl::DecodeResult d = hl::decode(std::span<const std::uint8_t>(data, len), config_.key, msg);
  if (!d.ok()) {
    counters_.rejected[static_cast<std::size_t>(d.reject)].inc();
    last_reject_ = d.reject;
    ++health_.rx_rejected;
    health_.error_code = static_cast<std::uint16_t>(d.reject);
    return;
  }
  HostCommand cmd;
  if (!hl::to_command(msg, cmd)) {
    counters_.wrong_direction.inc();
    ++health_.rx_rejected;
    return;
  }
  const hl::Verdict v = guard_.accept(d.header.freshness);
  if (v != hl::Verdict::kFresh) {
    (v == hl::Verdict::kWrongSession ? counters_.wrong_session : counters_.stale_counter).inc();
    ++health_.rx_rejected;
    return;
  }
  if (have_rx_sequence_ && d.header.sequence != static_cast<std::uint16_t>(rx_sequence_ + 1)) {
    counters_.sequence_gaps.inc();
  }
  have_rx_sequence_ = true;
  rx_sequence_ = d.header.sequence;
  health_.last_rx_ns = now;
  if (std::holds_alternative<Heartbeat>(cmd)) {
    counters_.heartbeats.inc();
    return;
  }
  if (!rx_.push(cmd)) {
    counters_.rx_overflow.inc();
    return;
  }
  counters_.rx_messages.inc();
}

void HostLinkEndpoint::on_frame(const CanFrame& frame, TimeNs now) {
  ++health_.rx_frames;
  const tp::RxEvent ev = isotp_.on_frame(frame, now);
  if (ev == tp::RxEvent::kRejected) ++health_.rx_rejected;
  if (ev == tp::RxEvent::kComplete) on_message(isotp_.receiver().data(), isotp_.receiver().size(), now);
}

void HostLinkEndpoint::step(TimeNs now) {
  if (!bus_) return;
  // A finished transfer: count its outcome.
  if (transfer_active_ && !isotp_.sender().busy()) {
    transfer_active_ = false;
    if (isotp_.sender().result() == tp::TxResult::kDone) {
      counters_.tx_messages.inc();
    } else {
      counters_.tx_failed.inc();
      ++health_.timeouts;
    }
  }
  if (!transfer_active_ && !tx_.empty()) {
    Encoded e;
    tx_.pop(e);
    if (isotp_.send(e.bytes.data(), e.len) == Status::kOk) {
      transfer_active_ = true;
    } else {
      counters_.tx_failed.inc();
    }
  }
  for (std::uint8_t i = 0; i < config_.max_frames_per_step; ++i) {
    if (!have_pending_frame_) {
      if (!isotp_.poll(now, pending_frame_)) break;
      have_pending_frame_ = true;
    }
    if (send_counted(*bus_, pending_frame_, now, config_.n_bs_ns, health_) != Status::kOk)
      break;  // retry next step
    have_pending_frame_ = false;
  }
  const BusErrorCounters bus_state = bus_->error_state();
  health_.bus_state = bus_state.state;
  health_.rx_age_ns = health_.last_rx_ns == 0 ? now : now - health_.last_rx_ns;
  health_.state = bus_state.state == BusErrorState::kBusOff ? DeviceState::kFault : DeviceState::kOperational;
}

bool HostLinkEndpoint::receive(HostCommand& out) {
  return rx_.pop(out);
}

HostLinkAuth HostLinkEndpoint::auth() const {
  HostLinkAuth a;
  a.session = guard_.session();
  a.host_counter = guard_.last_counter();
  a.bad_mac =
      static_cast<std::uint32_t>(counters_.rejected[static_cast<std::size_t>(hl::Reject::kBadMac)].value());
  a.stale_counter = static_cast<std::uint32_t>(counters_.stale_counter.value());
  a.wrong_session = static_cast<std::uint32_t>(counters_.wrong_session.value());
  return a;
}

Status HostLinkEndpoint::send(const FirmwareReport& report) {
  if (tx_.full()) {
    counters_.tx_overflow.inc();
    return Status::kFull;
  }
  Encoded e;
  const hl::Freshness f{config_.session, tx_counter_ + 1};
  const hl::EncodeResult r = hl::encode(hl::to_message(report), tx_sequence_, f, config_.key, e.bytes);
  if (!r.ok()) {
    counters_.tx_invalid.inc();
    return Status::kInvalid;
  }
  ++tx_sequence_;
  ++tx_counter_;
  e.len = static_cast<std::uint16_t>(r.bytes);
  tx_.push(e);
  return Status::kOk;
}

}  // namespace gk::hal
