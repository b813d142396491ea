#include "sim/lockstep/host_link_client.hpp"

#include <span>
#include <variant>

namespace gk::sim {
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

const char* to_string(hal::ExplorePhase p) {
  switch (p) {
    case hal::ExplorePhase::kIdle:
      return "idle";
    case hal::ExplorePhase::kExploring:
      return "exploring";
    case hal::ExplorePhase::kSmallReconfiguration:
      return "small-reconfiguration";
    case hal::ExplorePhase::kLargeReconfiguration:
      return "large-reconfiguration";
    case hal::ExplorePhase::kExhausted:
      return "exhausted";
    case hal::ExplorePhase::kApproach:
      return "approach";
    case hal::ExplorePhase::kClose:
      return "close";
    case hal::ExplorePhase::kLift:
      return "lift";
    case hal::ExplorePhase::kHold:
      return "hold";
  }
  return "unknown";
}

const char* to_string(hal::ExploreOutcome o) {
  switch (o) {
    case hal::ExploreOutcome::kNone:
      return "none";
    case hal::ExploreOutcome::kHeld:
      return "held";
    case hal::ExploreOutcome::kLost:
      return "lost";
    case hal::ExploreOutcome::kFailed:
      return "failed";
    case hal::ExploreOutcome::kRejected:
      return "rejected";
    case hal::ExploreOutcome::kStopped:
      return "stopped";
  }
  return "unknown";
}

const char* to_string(hal::ExploreReason r) {
  switch (r) {
    case hal::ExploreReason::kNone:
      return "none";
    case hal::ExploreReason::kBoxNonFinite:
      return "box-non-finite";
    case hal::ExploreReason::kBoxBadOrientation:
      return "box-bad-orientation";
    case hal::ExploreReason::kBoxEmpty:
      return "box-empty";
    case hal::ExploreReason::kBoxInverted:
      return "box-inverted";
    case hal::ExploreReason::kBoxOutsideWorkspace:
      return "box-outside-workspace";
    case hal::ExploreReason::kHandNotReady:
      return "hand-not-ready";
    case hal::ExploreReason::kNoFieldStarted:
      return "no-field-started";
    case hal::ExploreReason::kNoFingerAssigned:
      return "no-finger-assigned";
    case hal::ExploreReason::kTargetOutsideWorkspace:
      return "target-outside-workspace";
    case hal::ExploreReason::kApproachTimeout:
      return "approach-timeout";
    case hal::ExploreReason::kCloseTimeout:
      return "close-timeout";
    case hal::ExploreReason::kLiftFailed:
      return "lift-failed";
    case hal::ExploreReason::kSafetyStop:
      return "safety-stop";
    case hal::ExploreReason::kInvalidInput:
      return "invalid-input";
    case hal::ExploreReason::kTargetUnreachable:
      return "target-unreachable";
  }
  return "unknown";
}

const char* to_string(hal::GraspOutcome o) {
  switch (o) {
    case hal::GraspOutcome::kNone:
      return "none";
    case hal::GraspOutcome::kStable:
      return "stable";
    case hal::GraspOutcome::kBlocked:
      return "blocked";
    case hal::GraspOutcome::kReached:
      return "reached";
    case hal::GraspOutcome::kEmpty:
      return "empty";
    case hal::GraspOutcome::kLost:
      return "lost";
    case hal::GraspOutcome::kTimeout:
      return "timeout";
    case hal::GraspOutcome::kAborted:
      return "aborted";
    case hal::GraspOutcome::kCollision:
      return "collision";
    case hal::GraspOutcome::kRejected:
      return "rejected";
    case hal::GraspOutcome::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(hal::SequencerPhase p) {
  switch (p) {
    case hal::SequencerPhase::kIdle:
      return "idle";
    case hal::SequencerPhase::kPreGrasp:
      return "pre-grasp";
    case hal::SequencerPhase::kApproach:
      return "approach";
    case hal::SequencerPhase::kServo:
      return "servo";
    case hal::SequencerPhase::kClose:
      return "close";
    case hal::SequencerPhase::kLift:
      return "lift";
    case hal::SequencerPhase::kVerify:
      return "verify";
    case hal::SequencerPhase::kHome:
      return "home";
    case hal::SequencerPhase::kReverify:
      return "reverify";
    case hal::SequencerPhase::kDone:
      return "done";
    case hal::SequencerPhase::kExplore:
      return "explore";
    case hal::SequencerPhase::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(hal::DeviceId d) {
  switch (d) {
    case hal::DeviceId::kFirmware:
      return "firmware";
    case hal::DeviceId::kArm:
      return "arm";
    case hal::DeviceId::kGripper:
      return "gripper";
    case hal::DeviceId::kHand:
      return "hand";
    case hal::DeviceId::kFtSensor:
      return "ft";
    case hal::DeviceId::kHostLink:
      return "host-link";
  }
  return "unknown";
}

bool is_final(hal::GraspOutcome o) {
  return o != hal::GraspOutcome::kNone && o != hal::GraspOutcome::kBlocked &&
         o != hal::GraspOutcome::kReached;
}

}  // namespace gk::sim
