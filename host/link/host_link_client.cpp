#include "host/link/host_link_client.hpp"

#include <span>
#include <variant>

namespace gk::host::link {
namespace hl = proto::host_link;
namespace tp = proto::isotp;

namespace {

tp::Config isotp_config(const HostLinkClientConfig& c) {
  tp::Config t;
  t.tx_id = c.tx_id;
  t.rx_id = c.rx_id;
  return t;
}

bool is_failure(tp::TxResult r) {
  return r == tp::TxResult::kTimeoutBs || r == tp::TxResult::kOverflow || r == tp::TxResult::kWaitLimit ||
         r == tp::TxResult::kInvalidFlowStatus || r == tp::TxResult::kAborted;
}

}  // namespace

HostLinkClient::HostLinkClient(hal::CanBus& bus, const HostLinkClientConfig& config)
    : bus_(bus), config_(config), link_(isotp_config(config)) {}

bool HostLinkClient::send(const hal::HostCommand& command, std::string* error) {
  std::vector<std::uint8_t> bytes(hl::kMaxMessageBytes);
  const hl::Message m = hl::to_message(command);
  const hl::EncodeResult e = hl::encode(m, 0, {}, config_.key, bytes);
  if (!e.ok()) {
    if (error) *error = std::string("host link refuses the command: ") + hl::to_string(e.reject);
    return false;
  }
  pending_.push_back(m);
  return true;
}

bool HostLinkClient::start_transfer(TimeNs now) {
  tx_bytes_.resize(hl::kMaxMessageBytes);
  const hl::Freshness f{session_, counter_ + 1};
  const hl::EncodeResult e = hl::encode(pending_.front(), sequence_, f, config_.key, tx_bytes_);
  if (!e.ok() || link_.send(tx_bytes_.data(), e.bytes) != Status::kOk) return false;
  if (std::holds_alternative<hal::Heartbeat>(pending_.front())) ++counters_.heartbeats_sent;
  pending_.pop_front();
  ++sequence_;
  ++counter_;
  ++counters_.commands_sent;
  last_start_ns_ = now;
  return true;
}

void HostLinkClient::poll(TimeNs now) {
  hal::CanFrame f;
  for (std::size_t i = 0; i < config_.max_frames_per_poll && bus_.receive(f) == Status::kOk; ++i) {
    if (f.error || f.rtr || f.extended || f.id != config_.rx_id) continue;
    if (link_.on_frame(f, now) == tp::RxEvent::kComplete) {
      hl::Message m;
      const hl::DecodeResult d = hl::decode(
          std::span<const std::uint8_t>(link_.receiver().data(), link_.receiver().size()), config_.key, m);
      if (d.ok()) {
        on_message(m, d.header, now);
      } else {
        ++counters_.decode_rejects;
        if (d.reject == hl::Reject::kBadMac) ++counters_.bad_mac;
      }
    }
  }
  const tp::TxResult before = link_.sender().result();
  if (!muted_ && has_session_ && !link_.sender().busy() && !have_frame_) {
    if (pending_.empty() && config_.heartbeat_period_ns > 0 &&
        now - last_start_ns_ >= config_.heartbeat_period_ns) {
      pending_.push_back(hal::Heartbeat{});
    }
    if (!pending_.empty()) start_transfer(now);
  }
  for (std::size_t i = 0; i < config_.max_frames_per_poll; ++i) {
    if (!have_frame_ && !link_.poll(now, frame_)) break;
    have_frame_ = true;
    if (bus_.send(frame_, hal::kNoDeadline) != Status::kOk) {
      ++counters_.tx_refused;
      break;  // retried on the next poll
    }
    have_frame_ = false;
  }
  const tp::TxResult after = link_.sender().result();
  if (after != before && is_failure(after)) ++counters_.transfers_failed;
}

void HostLinkClient::on_message(const hl::Message& m, const hl::Header& h, TimeNs now) {
  const auto* status = std::get_if<hal::StatusReport>(&m);
  if (status && (!has_session_ || h.freshness.session != session_) &&
      status->session == h.freshness.session) {
    // First contact, or the firmware rebooted: its new session, counters from where it stands.
    has_session_ = true;
    session_ = h.freshness.session;
    counter_ = status->host_counter;
    report_counter_ = 0;
    ++counters_.sessions;
  }
  if (!has_session_) return;  // joined mid-stream: nothing is trusted before the first StatusReport
  if (h.freshness.session != session_) {
    ++counters_.wrong_session;
    return;
  }
  if (h.freshness.counter <= report_counter_) {
    ++counters_.stale_counter;
    return;
  }
  report_counter_ = h.freshness.counter;
  // Another host process on the link moved the counter on: continue above it.
  if (status && status->host_counter > counter_) counter_ = status->host_counter;
  if (const auto* s = status) {
    ++counters_.statuses;
    status_ = *s;
    status_rx_ns_ = now;
  } else if (const auto* t = std::get_if<hal::Telemetry>(&m)) {
    ++counters_.telemetry;
    telemetry_ = *t;
  } else if (const auto* fr = std::get_if<hal::FaultReport>(&m)) {
    ++counters_.fault_reports;
    if (faults_.size() < config_.max_faults_kept) faults_.push_back(*fr);
  } else if (const auto* cs = std::get_if<hal::ContactStream>(&m)) {
    ++counters_.contact_batches;
    counters_.contacts += cs->count;
    for (std::size_t i = 0; i < cs->count && contacts_.size() < config_.max_contacts_kept; ++i) {
      contacts_.push_back(cs->contacts[i]);
    }
  } else if (const auto* es = std::get_if<hal::ExploreStatus>(&m)) {
    ++counters_.explore_statuses;
    explore_status_ = *es;
  }
}

}  // namespace gk::host::link
