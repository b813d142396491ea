#include "hal/backends/inproc/inproc_bus.hpp"

#include <algorithm>

#include "hal/protocol/candump.hpp"

namespace gk::hal::inproc {
namespace {

// SocketCAN error classes (linux/can/error.h) used for the error frames we emit.
constexpr std::uint32_t kErrCrtl = 0x004;
constexpr std::uint32_t kErrProt = 0x008;
constexpr std::uint32_t kErrBusOff = 0x040;
constexpr std::uint32_t kErrBusError = 0x080;
constexpr std::uint32_t kErrRestarted = 0x100;
constexpr std::uint32_t kErrCnt = 0x200;
constexpr std::uint8_t kErrProtBit = 0x01;
constexpr std::uint8_t kErrProtTx = 0x80;
constexpr std::uint8_t kErrCrtlRxWarning = 0x04;
constexpr std::uint8_t kErrCrtlTxWarning = 0x08;
constexpr std::uint8_t kErrCrtlRxPassive = 0x10;
constexpr std::uint8_t kErrCrtlTxPassive = 0x20;
constexpr std::uint8_t kErrCrtlActive = 0x40;

// Bus-off recovery: 128 sequences of 11 recessive bits. Progress is counted in bits x 1e9 so that idle
// time (ns x bit/s) and whole sequences add up exactly.
constexpr std::int64_t kRecoveryUnit = 11 * kNsPerS;
constexpr std::int64_t kRecoveryTarget = 128 * kRecoveryUnit;

constexpr std::uint32_t kErrorExtraBits = 7;  // error flag (6) + delimiter (8) + IFS (3) - EOF (7) - IFS (3)

// Bitwise arbitration key; the lower key wins. Bits from the top: 11-bit base id, RTR (SFF) or SRR (EFF,
// recessive), IDE, then for EFF the 18 extension bits and RTR, then FDF (FD frames have RRS = dominant).
constexpr std::uint64_t arbitration_key(const CanFrame& f) {
  const std::uint64_t rtr = (f.rtr && !f.fd) ? 1u : 0u;
  const std::uint64_t fdf = f.fd ? 1u : 0u;
  if (!f.extended) {
    return (static_cast<std::uint64_t>(f.id & kSffMask) << 22) | (rtr << 21) | (fdf << 19);
  }
  const std::uint64_t base = (f.id >> 18) & kSffMask;
  const std::uint64_t ext = f.id & 0x3FFFF;
  return (base << 22) | (1ull << 21) | (1ull << 20) | (ext << 2) | (rtr << 1) | fdf;
}

constexpr DurationNs bits_ns(std::uint32_t bits, std::uint32_t bps) {
  return static_cast<DurationNs>(bits) * kNsPerS / bps;
}

CanFrame error_frame(std::uint32_t classes, TimeNs at, std::uint32_t tec, std::uint32_t rec) {
  CanFrame f;
  f.error = true;
  f.id = classes | kErrCnt;
  f.len = 8;
  f.data[6] = static_cast<std::uint8_t>(std::min<std::uint32_t>(tec, 255));
  f.data[7] = static_cast<std::uint8_t>(std::min<std::uint32_t>(rec, 255));
  f.timestamp_ns = at;
  return f;
}

void copy_name(std::string_view in, std::array<char, kMaxNameLen + 1>& out, std::size_t& len, bool sanitize) {
  len = std::min(in.size(), kMaxNameLen);
  for (std::size_t i = 0; i < len; ++i) {
    const char c = in[i];
    out[i] = (sanitize && !(c > ' ' && c < 0x7F)) ? '_' : c;
  }
  out[len] = '\0';
}

}  // namespace

// ---------------------------------------------------------------------------------------------- bus

InprocBus::InprocBus(const InprocBusConfig& config) : config_(config) {
  if (config_.rates.nominal_bps == 0) config_.rates.nominal_bps = Bitrates{}.nominal_bps;
  if (config_.rates.data_bps == 0) config_.rates.data_bps = config_.rates.nominal_bps;
  copy_name(config_.name.empty() ? std::string_view("can0") : config_.name, name_, name_len_, true);
  config_.name = std::string_view(name_.data(), name_len_);
  if (config_.load_window_ns > 0) window_end_ = config_.load_window_ns;
}

InprocBus::~InprocBus() {
  for (InprocEndpoint*& ep : eps_) {
    if (ep != nullptr) {
      ep->bus_ = nullptr;
      ep->index_ = kAllEndpoints;
      ep = nullptr;
    }
  }
}

Expected<std::uint8_t> InprocBus::attach(InprocEndpoint* ep) {
  for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
    if (eps_[i] == nullptr) {
      eps_[i] = ep;
      ++attached_;
      return static_cast<std::uint8_t>(i);
    }
  }
  return Status::kFull;
}

void InprocBus::detach(std::uint8_t index) {
  InprocEndpoint* ep = eps_[index];
  if (ep == nullptr) return;
  if (ep->bus_off()) --bus_off_count_;
  eps_[index] = nullptr;
  --attached_;
  if (flight_.active && flight_.sender == index) flight_.sender = kNoSender;  // completes as an orphan
  for (std::size_t k = 0; k < delayed_.size();) {
    if (delayed_[k].target == index) {
      delayed_.erase(k);
    } else {
      ++k;
    }
  }
  next_delayed_ = kForever;
  for (const Delayed& d : delayed_) next_delayed_ = std::min(next_delayed_, d.at);
}

Status InprocBus::advance_to(TimeNs t) {
  if (t < now_) return Status::kInvalid;
  enum class Event { kNone, kComplete, kDelayed, kFaultEdge, kRecovery, kArbitrate };
  while (true) {
    TimeNs next = kForever;
    Event event = Event::kNone;
    if (flight_.active) {
      next = flight_.end;
      event = Event::kComplete;
    }
    if (next_delayed_ < next) {
      next = next_delayed_;
      event = Event::kDelayed;
    }
    if (!tx_faults_.empty()) {
      const TimeNs edge = next_fault_edge();
      if (edge < next) {
        next = edge;
        event = Event::kFaultEdge;
      }
    }
    if (!flight_.active) {
      if (bus_off_count_ > 0) {
        const TimeNs rec = next_recovery(cur_);
        if (rec < next) {
          next = rec;
          event = Event::kRecovery;
        }
      }
      if (cur_ < next && !stalled_ && anything_to_send(cur_)) {
        next = cur_;
        event = Event::kArbitrate;
      }
    }
    if (event == Event::kNone || next > t) break;
    pass_time(next);
    switch (event) {
      case Event::kComplete:
        complete_flight();
        break;
      case Event::kDelayed:
        fire_delayed(next);
        break;
      case Event::kFaultEdge:
        fire_fault_edges(next);
        break;
      case Event::kRecovery:
        recover_due(next);
        break;
      case Event::kArbitrate:
        start_arbitration(next);
        break;
      case Event::kNone:
        break;
    }
  }
  pass_time(t);
  now_ = t;
  return Status::kOk;
}

void InprocBus::pass_time(TimeNs to) {
  while (cur_ < to) {
    const TimeNs seg_end = std::min(to, window_end_);
    const DurationNs d = seg_end - cur_;
    if (flight_.active) {
      busy_total_ns_ += d;
      window_busy_ns_ += d;
    } else if (bus_off_count_ > 0) {
      pass_idle_recovery(d);
    }
    cur_ = seg_end;
    if (cur_ == window_end_) {
      last_window_load_ = static_cast<double>(window_busy_ns_) / static_cast<double>(config_.load_window_ns);
      peak_window_load_ = std::max(peak_window_load_, last_window_load_);
      ++windows_completed_;
      window_busy_ns_ = 0;
      window_end_ += config_.load_window_ns;
      // Idle wire: skip whole empty windows at once (long idle jumps stay O(1)).
      if (!flight_.active && to - cur_ >= config_.load_window_ns) {
        const std::int64_t skip = (to - cur_) / config_.load_window_ns;
        windows_completed_ += static_cast<std::uint64_t>(skip);
        last_window_load_ = 0.0;
        if (bus_off_count_ > 0) pass_idle_recovery(skip * config_.load_window_ns);
        cur_ += skip * config_.load_window_ns;
        window_end_ += skip * config_.load_window_ns;
      }
    }
  }
}

void InprocBus::pass_idle_recovery(DurationNs d) {
  const std::int64_t bps = config_.rates.nominal_bps;
  for (InprocEndpoint* ep : eps_) {
    if (ep == nullptr || !ep->bus_off() || !ep->config_.auto_bus_off_recovery) continue;
    const std::int64_t missing = kRecoveryTarget - ep->recovery_progress_;
    if (missing <= 0) continue;
    const DurationNs need = (missing + bps - 1) / bps;
    ep->recovery_progress_ = d >= need ? kRecoveryTarget : ep->recovery_progress_ + d * bps;
  }
}

double InprocBus::load_total() const {
  return now_ > 0 ? static_cast<double>(busy_total_ns_) / static_cast<double>(now_) : 0.0;
}

double InprocBus::load_current_window() const {
  if (config_.load_window_ns <= 0) return load_total();
  const DurationNs elapsed = now_ - (window_end_ - config_.load_window_ns);
  return elapsed > 0 ? static_cast<double>(window_busy_ns_) / static_cast<double>(elapsed) : 0.0;
}

InprocBus::FaultSlot* InprocBus::babble_for(std::uint8_t index, TimeNs t) {
  for (const std::uint8_t slot : tx_faults_) {
    FaultSlot& f = faults_[slot];
    if (f.spec.kind == FaultKind::kBabble && f.spec.target == index && fault_active(f, t)) return &f;
  }
  return nullptr;
}

bool InprocBus::silent(std::uint8_t index, TimeNs t) const {
  for (const std::uint8_t slot : tx_faults_) {
    const FaultSlot& f = faults_[slot];
    if (f.spec.kind == FaultKind::kSilent && targets(f, index) && fault_active(f, t)) return true;
  }
  return false;
}

bool InprocBus::anything_to_send(TimeNs at) {
  for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
    const InprocEndpoint* ep = eps_[i];
    if (ep == nullptr || ep->bus_off()) continue;
    if (!ep->tx_.empty()) return true;
    if (!tx_faults_.empty() && babble_for(static_cast<std::uint8_t>(i), at) != nullptr) return true;
  }
  return !tx_faults_.empty() && babble_for(kAllEndpoints, at) != nullptr;
}

CanFrame InprocBus::babble_frame(const FaultSpec& spec) {
  CanFrame f;
  f.id = spec.babble_id;
  f.extended = spec.babble_extended;
  f.len = spec.babble_len;
  return f;
}

bool InprocBus::start_arbitration(TimeNs at) {
  std::uint64_t best_key = ~0ull;
  std::uint8_t best_sender = kNoSender;
  std::uint8_t best_pos = 0;
  FaultSlot* best_babble = nullptr;

  for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
    InprocEndpoint* ep = eps_[i];
    if (ep == nullptr || ep->bus_off()) continue;
    const auto index = static_cast<std::uint8_t>(i);
    if (!tx_faults_.empty()) {
      if (FaultSlot* b = babble_for(index, at); b != nullptr) {
        const std::uint64_t key = arbitration_key(babble_frame(b->spec));
        if (key < best_key) {
          best_key = key;
          best_sender = index;
          best_babble = b;
        }
        continue;
      }
      if (silent(index, at)) {
        InprocEndpoint::TxEntry gone;
        while (ep->tx_.pop(gone)) {
          ep->counters_.tx_frames.inc();
          stats_.swallowed.inc();
        }
        continue;
      }
    }
    auto& q = ep->tx_;
    std::uint64_t key = ~0ull;
    std::size_t pos = 0;
    bool found = false;
    for (std::size_t k = 0; k < q.size();) {
      if (q[k].deadline < at) {
        ep->remove_tx(k);
        ep->counters_.tx_deadline_miss.inc();
        continue;
      }
      const std::uint64_t kk = arbitration_key(q[k].frame);
      if (!found || kk < key) {
        key = kk;
        pos = k;
        found = true;
      }
      if (ep->config_.tx_order == TxOrder::kFifo) break;
      ++k;
    }
    if (found && key < best_key) {
      best_key = key;
      best_sender = index;
      best_pos = static_cast<std::uint8_t>(pos);
      best_babble = nullptr;
    }
  }
  // Phantom babblers (not attached) compete after the endpoints: on equal keys an endpoint wins.
  for (const std::uint8_t slot : tx_faults_) {
    FaultSlot& f = faults_[slot];
    if (f.spec.kind != FaultKind::kBabble || f.spec.target != kAllEndpoints || !fault_active(f, at)) continue;
    const std::uint64_t key = arbitration_key(babble_frame(f.spec));
    if (key < best_key) {
      best_key = key;
      best_sender = static_cast<std::uint8_t>(kMaxEndpoints + slot);
      best_babble = &f;
    }
  }
  if (best_sender == kNoSender) {
    stalled_ = true;
    return false;
  }

  Flight& fl = flight_;
  fl.active = true;
  fl.sender = best_sender;
  fl.queue_pos = best_pos;
  fl.babble = best_babble != nullptr;
  if (best_babble != nullptr) {
    fl.frame = babble_frame(best_babble->spec);
    for (std::size_t k = 0; k < fl.frame.len; k += 8) {
      std::uint64_t r = best_babble->rng.next();
      for (std::size_t b = k; b < k + 8 && b < fl.frame.len; ++b, r >>= 8) {
        fl.frame.data[b] = static_cast<std::uint8_t>(r);
      }
    }
  } else {
    fl.frame = eps_[best_sender]->tx_[best_pos].frame;
  }
  fl.error = false;
  for (const std::uint8_t slot : tx_faults_) {
    FaultSlot& f = faults_[slot];
    if (f.spec.kind != FaultKind::kErrorFrames || !fault_active(f, at)) continue;
    if (f.spec.target != kAllEndpoints && f.spec.target != best_sender) continue;
    if (f.rng.bernoulli(f.spec.probability)) fl.error = true;  // every stream draws: streams stay aligned
  }
  fl.start = at;
  fl.end = at + frame_duration_ns(fl.frame, config_.rates) +
           (fl.error ? bits_ns(kErrorExtraBits, config_.rates.nominal_bps) : 0);
  return true;
}

void InprocBus::complete_flight() {
  const Flight fl = flight_;
  flight_.active = false;
  const TimeNs at = fl.end;
  InprocEndpoint* tx = fl.sender < kMaxEndpoints ? eps_[fl.sender] : nullptr;

  // Nodes bus-off during this frame count its recessive tail towards recovery (applied after delivery).
  std::uint32_t recovering = 0;
  if (bus_off_count_ > 0) {
    for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
      if (eps_[i] != nullptr && eps_[i]->bus_off()) recovering |= 1u << i;
    }
  }

  if (fl.error) {
    stats_.error_attempts.inc();
    if (tx != nullptr) transmit_error(*tx, at);
    for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
      InprocEndpoint* rx = eps_[i];
      if (rx == nullptr || rx == tx || rx->bus_off() || (recovering & (1u << i)) != 0) continue;
      receive_error(*rx, at);
    }
    CanFrame ef = error_frame(kErrProt | kErrBusError, at, tx ? tx->tec_ : 0, tx ? tx->rec_ : 0);
    ef.data[2] = kErrProtBit;
    log_frame(ef);
  } else {
    CanFrame f = fl.frame;
    f.timestamp_ns = at;
    stats_.frames.inc();
    if (fl.babble) stats_.babble_frames.inc();
    log_frame(f);
    if (tx != nullptr) {
      transmit_success(*tx, at);
      if (!fl.babble) {
        tx->remove_tx(fl.queue_pos);
        tx->counters_.tx_frames.inc();
        if (tx->config_.loopback) deliver_direct(*tx, f);
      }
    }
    for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
      InprocEndpoint* rx = eps_[i];
      if (rx == nullptr || rx == tx || rx->bus_off()) continue;
      receive_success(*rx, at);
      deliver(*rx, f, at);
    }
  }

  if (recovering != 0) {
    for (std::size_t i = 0; i < kMaxEndpoints; ++i) {
      InprocEndpoint* ep = eps_[i];
      if ((recovering & (1u << i)) == 0 || ep == nullptr || !ep->bus_off()) continue;
      if (!ep->config_.auto_bus_off_recovery) continue;
      ep->recovery_progress_ = std::min(kRecoveryTarget, ep->recovery_progress_ + kRecoveryUnit);
      if (ep->recovery_progress_ >= kRecoveryTarget) leave_bus_off(*ep, at);
    }
  }
}

void InprocBus::deliver(InprocEndpoint& rx, const CanFrame& frame, TimeNs at) {
  if (!filters_accept(std::span<const CanFilter>(rx.filters_.data(), rx.filters_.size()), frame)) {
    rx.counters_.rx_filtered.inc();
    return;
  }
  if (rx_faults_.empty()) {
    rx.push_rx(frame);
    return;
  }
  CanFrame copy = frame;
  bool drop = false;
  bool duplicate = false;
  bool corrupted = false;
  bool late = false;
  DurationNs delay = 0;
  for (const std::uint8_t slot : rx_faults_) {
    FaultSlot& f = faults_[slot];
    if (!fault_active(f, at) || !targets(f, rx.index_)) continue;
    const FaultSpec& s = f.spec;
    switch (s.kind) {
      case FaultKind::kDrop:
        if (f.rng.bernoulli(s.probability)) drop = true;
        break;
      case FaultKind::kBurstLoss:
        drop = true;
        break;
      case FaultKind::kDelay:
        if (f.rng.bernoulli(s.probability)) {
          late = true;
          delay += s.delay_ns;
          if (s.jitter_ns > 0)
            delay += static_cast<DurationNs>(f.rng.below(static_cast<std::uint64_t>(s.jitter_ns) + 1));
        }
        break;
      case FaultKind::kDuplicate:
        if (f.rng.bernoulli(s.probability)) duplicate = true;
        break;
      case FaultKind::kCorrupt:
        if (f.rng.bernoulli(s.probability) && !copy.rtr && copy.len > 0) {
          corrupted = true;
          for (std::uint8_t k = 0; k < s.bit_flips; ++k) {
            const std::uint64_t bit = f.rng.below(static_cast<std::uint64_t>(copy.len) * 8u);
            copy.data[bit / 8] = static_cast<std::uint8_t>(copy.data[bit / 8] ^ (1u << (bit % 8)));
          }
        }
        break;
      default:
        break;
    }
  }
  if (drop) {
    stats_.dropped.inc();
    return;
  }
  if (corrupted) stats_.corrupted.inc();
  if (duplicate) stats_.duplicated.inc();
  if (late && delay > 0) {
    stats_.delayed.inc();
    if (delayed_.full()) {
      stats_.delay_overflow.inc();
      rx.counters_.rx_overflow.inc();
      return;
    }
    Delayed d;
    d.at = at + delay;
    d.target = rx.index_;
    d.duplicate = duplicate;
    d.frame = copy;
    d.frame.timestamp_ns = d.at;
    delayed_.push_back(d);
    next_delayed_ = std::min(next_delayed_, d.at);
    return;
  }
  rx.push_rx(copy);
  if (duplicate) rx.push_rx(copy);
}

void InprocBus::deliver_direct(InprocEndpoint& rx, const CanFrame& frame) {
  if (!filters_accept(std::span<const CanFilter>(rx.filters_.data(), rx.filters_.size()), frame)) {
    rx.counters_.rx_filtered.inc();
    return;
  }
  rx.push_rx(frame);
}

void InprocBus::fire_delayed(TimeNs at) {
  next_delayed_ = kForever;
  for (std::size_t k = 0; k < delayed_.size();) {
    const Delayed& d = delayed_[k];
    if (d.at <= at) {
      InprocEndpoint* ep = eps_[d.target];
      if (ep != nullptr && !ep->bus_off()) {
        ep->push_rx(d.frame);
        if (d.duplicate) ep->push_rx(d.frame);
      }
      delayed_.erase(k);
    } else {
      next_delayed_ = std::min(next_delayed_, d.at);
      ++k;
    }
  }
}

TimeNs InprocBus::next_fault_edge() const {
  TimeNs edge = kForever;
  for (const std::uint8_t slot : tx_faults_) {
    const FaultSlot& f = faults_[slot];
    if (f.fired || (f.spec.kind != FaultKind::kBusOff && f.spec.kind != FaultKind::kBabble)) continue;
    edge = std::min(edge, f.spec.start_ns);
  }
  return edge;
}

void InprocBus::fire_fault_edges(TimeNs at) {
  for (const std::uint8_t slot : tx_faults_) {
    FaultSlot& f = faults_[slot];
    if (f.fired || f.spec.start_ns > at) continue;
    if (f.spec.kind != FaultKind::kBusOff && f.spec.kind != FaultKind::kBabble) continue;
    f.fired = true;
    stalled_ = false;
    if (f.spec.kind != FaultKind::kBusOff || !fault_active(f, at)) continue;
    for (InprocEndpoint* ep : eps_) {
      if (ep == nullptr || ep->bus_off() || !targets(f, ep->index_)) continue;
      ep->tec_ = 256;
      enter_bus_off(*ep, at);
    }
  }
}

TimeNs InprocBus::next_recovery(TimeNs from) const {
  const std::int64_t bps = config_.rates.nominal_bps;
  TimeNs best = kForever;
  for (const InprocEndpoint* ep : eps_) {
    if (ep == nullptr || !ep->bus_off() || !ep->config_.auto_bus_off_recovery) continue;
    const std::int64_t missing = kRecoveryTarget - ep->recovery_progress_;
    const DurationNs need = missing <= 0 ? 0 : (missing + bps - 1) / bps;
    best = std::min(best, from + need);
  }
  return best;
}

void InprocBus::recover_due(TimeNs at) {
  for (InprocEndpoint* ep : eps_) {
    if (ep == nullptr || !ep->bus_off() || !ep->config_.auto_bus_off_recovery) continue;
    if (ep->recovery_progress_ >= kRecoveryTarget) leave_bus_off(*ep, at);
  }
}

void InprocBus::log_frame(const CanFrame& frame) {
  if (log_ == nullptr) return;
  char buf[proto::kMaxLogLine];
  const std::size_t n = proto::format_log_line(frame, name(), buf, sizeof buf);
  if (n == 0) {
    stats_.log_failures.inc();
    return;
  }
  log_->write_line(std::string_view(buf, n));
}

// ------------------------------------------------------------------------------ fault confinement

void InprocBus::transmit_error(InprocEndpoint& ep, TimeNs at) {
  const BusErrorState before = ep.state_;
  ep.tec_ += 8;
  ep.counters_.error_frames.inc();
  if (ep.config_.receive_error_frames) {
    CanFrame ef = error_frame(kErrProt | kErrBusError, at, ep.tec_, ep.rec_);
    ef.data[2] = kErrProtBit | kErrProtTx;
    ep.push_rx(ef);
  }
  if (ep.tec_ >= 256) {
    enter_bus_off(ep, at);
  } else {
    note_state(ep, before, at);
  }
}

void InprocBus::transmit_success(InprocEndpoint& ep, TimeNs at) {
  if (ep.bus_off()) return;
  const BusErrorState before = ep.state_;
  if (ep.tec_ > 0) --ep.tec_;
  note_state(ep, before, at);
}

void InprocBus::receive_error(InprocEndpoint& ep, TimeNs at) {
  const BusErrorState before = ep.state_;
  if (ep.rec_ < 255) ++ep.rec_;
  ep.counters_.error_frames.inc();
  if (ep.config_.receive_error_frames) {
    CanFrame ef = error_frame(kErrProt | kErrBusError, at, ep.tec_, ep.rec_);
    ef.data[2] = kErrProtBit;
    ep.push_rx(ef);
  }
  note_state(ep, before, at);
}

void InprocBus::receive_success(InprocEndpoint& ep, TimeNs at) {
  if (ep.rec_ == 0) return;
  const BusErrorState before = ep.state_;
  ep.rec_ = ep.rec_ > 127 ? 127 : ep.rec_ - 1;
  note_state(ep, before, at);
}

void InprocBus::note_state(InprocEndpoint& ep, BusErrorState before, TimeNs at) {
  ep.state_ = error_state_from_counters(ep.tec_, ep.rec_);
  if (ep.state_ == before || !ep.config_.receive_error_frames) return;
  CanFrame ef = error_frame(kErrCrtl, at, ep.tec_, ep.rec_);
  switch (ep.state_) {
    case BusErrorState::kErrorWarning:
      ef.data[1] = static_cast<std::uint8_t>((ep.tec_ >= 96 ? kErrCrtlTxWarning : 0) |
                                             (ep.rec_ >= 96 ? kErrCrtlRxWarning : 0));
      break;
    case BusErrorState::kErrorPassive:
      ef.data[1] = static_cast<std::uint8_t>((ep.tec_ >= 128 ? kErrCrtlTxPassive : 0) |
                                             (ep.rec_ >= 128 ? kErrCrtlRxPassive : 0));
      break;
    default:
      ef.data[1] = kErrCrtlActive;
      break;
  }
  ep.push_rx(ef);
}

void InprocBus::enter_bus_off(InprocEndpoint& ep, TimeNs at) {
  if (ep.bus_off()) return;
  ep.state_ = BusErrorState::kBusOff;
  ep.recovery_progress_ = 0;
  ep.counters_.bus_off_events.inc();
  ++bus_off_count_;
  if (ep.config_.receive_error_frames) ep.push_rx(error_frame(kErrBusOff, at, ep.tec_, ep.rec_));
}

void InprocBus::leave_bus_off(InprocEndpoint& ep, TimeNs at) {
  if (!ep.bus_off()) return;
  ep.tec_ = 0;
  ep.rec_ = 0;
  ep.state_ = BusErrorState::kErrorActive;
  ep.recovery_progress_ = 0;
  --bus_off_count_;
  stalled_ = false;
  if (ep.config_.receive_error_frames) ep.push_rx(error_frame(kErrRestarted, at, 0, 0));
}

// ---------------------------------------------------------------------------------------- faults

Expected<FaultId> InprocBus::add_fault(const FaultSpec& spec) {
  if (!(spec.probability >= 0.0 && spec.probability <= 1.0)) return Status::kInvalid;
  if (spec.target != kAllEndpoints && spec.target >= kMaxEndpoints) return Status::kInvalid;
  if (spec.stop_ns <= spec.start_ns || spec.delay_ns < 0 || spec.jitter_ns < 0) return Status::kInvalid;
  if (spec.jitter_ns == kForever) return Status::kInvalid;
  if (spec.kind == FaultKind::kCorrupt && (spec.bit_flips == 0 || spec.bit_flips > 64))
    return Status::kInvalid;
  if (spec.kind == FaultKind::kBabble) {
    const CanFrame f = babble_frame(spec);
    if (!is_well_formed(f) || spec.babble_len > kClassicMaxLen) return Status::kInvalid;
  }
  std::size_t slot = kMaxFaults;
  for (std::size_t i = 0; i < kMaxFaults; ++i) {
    if (!faults_[i].in_use) {
      slot = i;
      break;
    }
  }
  if (slot == kMaxFaults) return Status::kFull;
  FaultSlot& f = faults_[slot];
  f.spec = spec;
  f.spec.start_ns = std::max(spec.start_ns, now_);
  if (f.spec.stop_ns <= f.spec.start_ns) f.spec.stop_ns = f.spec.start_ns;  // already over
  // Stream: bus seed, order of addition, the fault's own seed.
  std::uint64_t mix = config_.seed ^ (0xD1B54A32D192ED03ull * (fault_serial_ + 1));
  const std::uint64_t a = splitmix64(mix);
  mix = a ^ spec.seed;
  f.rng.reseed(splitmix64(mix));
  ++fault_serial_;
  f.in_use = true;
  f.fired = false;
  fault_order_.push_back(static_cast<std::uint8_t>(slot));
  rebuild_fault_lists();
  stalled_ = false;
  return static_cast<FaultId>(slot);
}

Status InprocBus::stop_fault(FaultId id, TimeNs at) {
  if (id >= kMaxFaults || !faults_[id].in_use) return Status::kInvalid;
  faults_[id].spec.stop_ns = std::max(at, now_);
  stalled_ = false;
  return Status::kOk;
}

Status InprocBus::remove_fault(FaultId id) {
  if (id >= kMaxFaults || !faults_[id].in_use) return Status::kInvalid;
  faults_[id].in_use = false;
  for (std::size_t k = 0; k < fault_order_.size(); ++k) {
    if (fault_order_[k] == id) {
      fault_order_.erase(k);
      break;
    }
  }
  rebuild_fault_lists();
  stalled_ = false;
  return Status::kOk;
}

void InprocBus::clear_faults() {
  for (FaultSlot& f : faults_) f.in_use = false;
  fault_order_.clear();
  rebuild_fault_lists();
  stalled_ = false;
}

void InprocBus::rebuild_fault_lists() {
  rx_faults_.clear();
  tx_faults_.clear();
  for (const std::uint8_t slot : fault_order_) {
    if (is_receive_side(faults_[slot].spec.kind)) {
      rx_faults_.push_back(slot);
    } else {
      tx_faults_.push_back(slot);
    }
  }
}

// ------------------------------------------------------------------------------------- endpoint

InprocEndpoint::InprocEndpoint(InprocBus& bus, const InprocEndpointConfig& config) : config_(config) {
  std::size_t len = 0;
  copy_name(config.name, name_, len, false);
  config_.name = std::string_view(name_.data(), len);
  const Expected<std::uint8_t> index = bus.attach(this);
  if (index) {
    bus_ = &bus;
    index_ = index.value();
  }
}

InprocEndpoint::~InprocEndpoint() {
  if (bus_ != nullptr) bus_->detach(index_);
}

Status InprocEndpoint::send(const CanFrame& frame, TimeNs deadline_ns) {
  if (bus_ == nullptr) {
    counters_.tx_rejected.inc();
    return Status::kUnsupported;
  }
  if (!is_well_formed(frame) || frame.error) {
    counters_.tx_rejected.inc();
    return Status::kInvalid;
  }
  if (frame.fd && !bus_->config_.fd_capable) {
    counters_.tx_rejected.inc();
    return Status::kUnsupported;
  }
  if (bus_off()) {
    counters_.tx_rejected.inc();
    return Status::kBusOff;
  }
  if (deadline_ns < bus_->now_) {
    counters_.tx_deadline_miss.inc();
    return Status::kTimeout;
  }
  TxEntry e;
  e.frame = frame;
  e.deadline = deadline_ns;
  if (!tx_.push(e)) {
    counters_.tx_rejected.inc();
    return Status::kFull;
  }
  bus_->on_queued();
  return Status::kOk;
}

Status InprocEndpoint::receive(CanFrame& out) {
  if (!rx_.pop(out)) return Status::kWouldBlock;
  counters_.rx_frames.inc();
  return Status::kOk;
}

Status InprocEndpoint::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) return Status::kInvalid;
  filters_.clear();
  for (const CanFilter& f : filters) filters_.push_back(f);
  return Status::kOk;
}

Status InprocEndpoint::restart() {
  if (bus_ == nullptr) return Status::kUnsupported;
  if (!bus_off()) return Status::kInvalid;
  bus_->leave_bus_off(*this, bus_->now_);
  return Status::kOk;
}

void InprocEndpoint::push_rx(const CanFrame& f) {
  if (!rx_.push(f)) counters_.rx_overflow.inc();
}

void InprocEndpoint::remove_tx(std::size_t pos) {
  for (std::size_t k = pos; k > 0; --k) tx_[k] = tx_[k - 1];
  TxEntry gone;
  tx_.pop(gone);
}

}  // namespace gk::hal::inproc
