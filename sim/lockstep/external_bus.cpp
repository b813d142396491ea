#include "sim/lockstep/external_bus.hpp"

namespace gk::sim {

Status BusTap::send(const hal::CanFrame& frame, TimeNs deadline_ns) {
  (void)deadline_ns;  // nothing is queued here
  const Status s = hub_.forward(frame);
  if (s == Status::kOk)
    counters_.tx_frames.inc();
  else
    counters_.tx_rejected.inc();
  return s;
}

Status BusTap::receive(hal::CanFrame& out) {
  if (rx_.empty()) return Status::kWouldBlock;
  out = rx_.front();
  rx_.pop_front();
  counters_.rx_frames.inc();
  return Status::kOk;
}

Status BusTap::set_filters(std::span<const hal::CanFilter> filters) {
  if (filters.size() > hal::kMaxFilters) return Status::kInvalid;
  filters_.assign(filters.begin(), filters.end());
  return Status::kOk;
}

hal::BusErrorCounters BusTap::error_state() const {
  return hub_.bus().error_state();
}

void BusTap::push(const hal::CanFrame& frame) {
  if (!hal::filters_accept(filters_, frame)) {
    counters_.rx_filtered.inc();
    return;
  }
  if (rx_.size() >= kRxCapacity) {
    counters_.rx_overflow.inc();
    return;
  }
  rx_.push_back(frame);
}

ExternalBus::ExternalBus(std::unique_ptr<hal::CanBus> bus, std::string name)
    : bus_(std::move(bus)), name_(std::move(name)) {}

BusTap& ExternalBus::add_tap(std::string name) {
  taps_.push_back(std::make_unique<BusTap>(*this, std::move(name)));
  return *taps_.back();
}

void ExternalBus::poll(TimeNs now, std::size_t max_frames) {
  now_ = now;
  hal::CanFrame f;
  for (std::size_t i = 0; i < max_frames && bus_->receive(f) == Status::kOk; ++i) {
    f.timestamp_ns = now;
    ++in_;
    if (log_ != nullptr) log_->write_frame(f, name_);
    for (auto& tap : taps_) tap->push(f);
  }
}

Status ExternalBus::forward(const hal::CanFrame& frame) {
  const Status s = bus_->send(frame, hal::kNoDeadline);
  if (s == Status::kOk) {
    ++out_;
    if (log_ != nullptr) {
      hal::CanFrame stamped = frame;
      stamped.timestamp_ns = now_;
      log_->write_frame(stamped, name_);
    }
  }
  return s;
}

}  // namespace gk::sim
