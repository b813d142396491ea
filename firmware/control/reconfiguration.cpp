#include "firmware/control/reconfiguration.hpp"

#include <cmath>

namespace gk::fw {

const char* to_string(ReconfigurationMode m) {
  switch (m) {
    case ReconfigurationMode::kNone:
      return "none";
    case ReconfigurationMode::kSmall:
      return "small";
    case ReconfigurationMode::kLarge:
      return "large";
  }
  return "unknown";
}

namespace {
bool nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}
}  // namespace

Status ReconfigurationObserver::configure(const ReconfigurationConfig& c) {
  if (!nonneg(c.stall_tcp_speed_m_s) || !nonneg(c.stall_rcp_speed_m_s) || !nonneg(c.stall_time_s) ||
      !nonneg(c.speed_filter_tau_s) || !nonneg(c.small_duration_s) || !nonneg(c.settle_time_s) ||
      !nonneg(c.large_timeout_s) || c.max_small_failures < 0) {
    return Status::kInvalid;
  }
  config_ = c;
  reset();
  return Status::kOk;
}

void ReconfigurationObserver::reset() {
  mode_ = ReconfigurationMode::kNone;
  tcp_speed_ = 1.0;
  rcp_speed_ = 1.0;
  stall_s_ = 0.0;
  phase_s_ = 0.0;
  failures_ = 0;
  small_pending_ = false;
}

ReconfigurationEvent ReconfigurationObserver::step(double dt_s, const ReconfigurationInputs& in) {
  const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
  const double alpha = config_.speed_filter_tau_s > 0.0 ? dt / (config_.speed_filter_tau_s + dt) : 1.0;
  const double tcp = std::isfinite(in.tcp_speed_m_s) ? in.tcp_speed_m_s : 0.0;
  const double rcp = std::isfinite(in.mean_rcp_speed_m_s) ? in.mean_rcp_speed_m_s : 0.0;
  tcp_speed_ += alpha * (tcp - tcp_speed_);
  rcp_speed_ += alpha * (rcp - rcp_speed_);
  if (in.progress) {
    small_pending_ = false;
    failures_ = 0;
  }

  switch (mode_) {
    case ReconfigurationMode::kSmall:
      phase_s_ += dt;
      if (phase_s_ >= config_.small_duration_s) {
        mode_ = ReconfigurationMode::kNone;
        phase_s_ = 0.0;
        stall_s_ = -config_.settle_time_s;
        small_pending_ = !in.progress;
        return ReconfigurationEvent::kSmallEnded;
      }
      return ReconfigurationEvent::kNone;
    case ReconfigurationMode::kLarge:
      phase_s_ += dt;
      if (in.large_done || phase_s_ >= config_.large_timeout_s) {
        mode_ = ReconfigurationMode::kNone;
        phase_s_ = 0.0;
        stall_s_ = -config_.settle_time_s;
        failures_ = 0;
        small_pending_ = false;
        return ReconfigurationEvent::kLargeEnded;
      }
      return ReconfigurationEvent::kNone;
    case ReconfigurationMode::kNone:
      break;
  }

  const bool still = tcp_speed_ < config_.stall_tcp_speed_m_s && rcp_speed_ < config_.stall_rcp_speed_m_s;
  if (!in.enabled || (!still && stall_s_ >= 0.0)) {
    stall_s_ = 0.0;
    return ReconfigurationEvent::kNone;
  }
  stall_s_ += dt;  // runs through the settle time (negative) whatever the speed, then only while still
  if (stall_s_ < config_.stall_time_s || !still) return ReconfigurationEvent::kNone;

  stall_s_ = 0.0;
  phase_s_ = 0.0;
  if (small_pending_) ++failures_;
  small_pending_ = false;
  if (failures_ >= config_.max_small_failures && failures_ > 0) {
    mode_ = ReconfigurationMode::kLarge;
    ++large_count_;
    return ReconfigurationEvent::kLargeStarted;
  }
  if (config_.max_small_failures == 0) {  // small reconfigurations disabled: go large directly
    mode_ = ReconfigurationMode::kLarge;
    ++large_count_;
    return ReconfigurationEvent::kLargeStarted;
  }
  mode_ = ReconfigurationMode::kSmall;
  ++small_count_;
  return ReconfigurationEvent::kSmallStarted;
}

}  // namespace gk::fw
