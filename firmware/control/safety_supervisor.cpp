#include "firmware/control/safety_supervisor.hpp"

#include <cmath>

namespace gk::fw {
namespace {

constexpr std::uint32_t bit(FaultCode c) {
  return 1u << static_cast<unsigned>(c);
}

// Counts consecutive samples over a limit; returns `over`.
bool debounce(bool over, std::uint8_t* run) {
  if (!over) {
    *run = 0;
    return false;
  }
  if (*run < 255) ++*run;
  return true;
}

}  // namespace

const char* to_string(SafetyState s) {
  switch (s) {
    case SafetyState::kNotReady:
      return "not-ready";
    case SafetyState::kNormal:
      return "normal";
    case SafetyState::kStopping:
      return "stopping";
    case SafetyState::kHolding:
      return "holding";
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor() {
  (void)configure(SafetyConfig{});
}

SafetySupervisor::SafetySupervisor(const SafetyConfig& config) {
  if (configure(config) != Status::kOk) (void)configure(SafetyConfig{});
}

Status SafetySupervisor::configure(const SafetyConfig& c) {
  for (const DeviceWatchConfig& d : c.devices) {
    if (d.enabled && !(d.timeout_s > 0.0)) return Status::kInvalid;
  }
  if (!c.q_min.allFinite() || !c.q_max.allFinite() || (c.q_min.array() > c.q_max.array()).any()) {
    return Status::kInvalid;
  }
  if (!c.qd_max.allFinite() || !c.torque_max.allFinite() || (c.qd_max.array() <= 0.0).any() ||
      (c.torque_max.array() <= 0.0).any()) {
    return Status::kInvalid;
  }
  if (c.limit_debounce_samples < 1 || c.limit_debounce_samples > 255 || c.ft_debounce_samples < 1 ||
      c.ft_debounce_samples > 255) {
    return Status::kInvalid;
  }
  if (!(c.ft_force_limit_n > 0.0) || !(c.ft_torque_limit_n_m > 0.0) || !(c.host_timeout_s > 0.0) ||
      !(c.max_stop_time_s > 0.0)) {
    return Status::kInvalid;
  }
  config_ = c;
  for (std::size_t i = 0; i < c.devices.size(); ++i)
    device_timeout_ns_[i] = from_seconds(c.devices[i].timeout_s);
  host_timeout_ns_ = from_seconds(c.host_timeout_s);
  max_stop_ns_ = from_seconds(c.max_stop_time_s);
  if (!state_.started)
    state_.state = c.require_reset_at_start ? SafetyState::kNotReady : SafetyState::kNormal;
  return Status::kOk;
}

void SafetySupervisor::raise(FaultCode code, int index, TimeNs now, double value) {
  const auto c = static_cast<std::size_t>(code);
  const auto mask = static_cast<std::uint16_t>(1u << (static_cast<unsigned>(index) & 15u));
  if ((state_.latched_mask[c] & mask) != 0) return;
  state_.latched_mask[c] = static_cast<std::uint16_t>(state_.latched_mask[c] | mask);
  state_.latched_codes |= bit(code);
  const FaultRecord r{code, static_cast<std::uint8_t>(index), now, value};
  if (!state_.latched.push_back(r)) counters_.latched_overflow.inc();
  log_.push_overwrite(r);
  counters_.faults.inc();
  ++state_.fault_total;
}

// Evaluates every watch; raises faults; returns the conditions present now.
std::uint32_t SafetySupervisor::watch(const Tick& tick, const SafetyInput& in, std::uint8_t* bus_warnings) {
  const TimeNs now = tick.now_ns;
  std::uint32_t present = 0;

  for (std::size_t i = 0; i < config_.devices.size(); ++i) {
    if (!config_.devices[i].enabled) continue;
    const DeviceHeartbeat& h = in.devices[i];
    const TimeNs since = h.heard ? h.last_rx_ns : state_.start_ns;
    const DurationNs age = now - since;
    if (!h.heard)
      present |= bit(FaultCode::kDeviceStale);  // never heard: not ready (a fault after the timeout)
    if (age > device_timeout_ns_[i]) {
      present |= bit(FaultCode::kDeviceStale);
      raise(FaultCode::kDeviceStale, static_cast<int>(i), now, to_seconds(age));
    }
  }

  if (in.joints_valid) {
    if (!in.q.allFinite() || !in.qd.allFinite() || !in.torque.allFinite()) {
      present |= bit(FaultCode::kInvalidInput);
      raise(FaultCode::kInvalidInput, 0, now, 0.0);
    } else {
      const auto n = static_cast<std::uint8_t>(config_.limit_debounce_samples);
      for (int j = 0; j < kNumJoints; ++j) {
        const auto k = static_cast<std::size_t>(j);
        const double q = in.q(j);
        if (debounce(q < config_.q_min(j) || q > config_.q_max(j), &state_.pos_run[k])) {
          present |= bit(FaultCode::kJointPosition);
          if (state_.pos_run[k] >= n) raise(FaultCode::kJointPosition, j, now, q);
        }
        if (debounce(std::abs(in.qd(j)) > config_.qd_max(j), &state_.vel_run[k])) {
          present |= bit(FaultCode::kJointVelocity);
          if (state_.vel_run[k] >= n) raise(FaultCode::kJointVelocity, j, now, in.qd(j));
        }
        if (debounce(std::abs(in.torque(j)) > config_.torque_max(j), &state_.torque_run[k])) {
          present |= bit(FaultCode::kJointTorque);
          if (state_.torque_run[k] >= n) raise(FaultCode::kJointTorque, j, now, in.torque(j));
        }
      }
    }
  }

  if (config_.ft_enabled && in.ft_valid) {
    if (!in.ft_force_n.allFinite() || !in.ft_torque_n_m.allFinite()) {
      present |= bit(FaultCode::kInvalidInput);
      raise(FaultCode::kInvalidInput, 1, now, 0.0);
    } else {
      const auto n = static_cast<std::uint8_t>(config_.ft_debounce_samples);
      const double f = in.ft_force_n.norm(), t = in.ft_torque_n_m.norm();
      if (debounce(f > config_.ft_force_limit_n, &state_.ft_force_run)) {
        present |= bit(FaultCode::kFtCollision);
        if (state_.ft_force_run >= n) raise(FaultCode::kFtCollision, 0, now, f);
      }
      if (debounce(t > config_.ft_torque_limit_n_m, &state_.ft_torque_run)) {
        present |= bit(FaultCode::kFtCollision);
        if (state_.ft_torque_run >= n) raise(FaultCode::kFtCollision, 1, now, t);
      }
    }
  }

  if (config_.host_watchdog_enabled) {
    const TimeNs since = in.host.heard ? in.host.last_rx_ns : state_.start_ns;
    if (!in.host.heard) present |= bit(FaultCode::kHostWatchdog);
    if (now - since > host_timeout_ns_) {
      present |= bit(FaultCode::kHostWatchdog);
      raise(FaultCode::kHostWatchdog, 0, now, to_seconds(now - since));
    }
  }

  if (in.estop) {
    present |= bit(FaultCode::kEStop);
    raise(FaultCode::kEStop, 0, now, 1.0);
  }

  *bus_warnings = 0;
  for (int b = 0; b < kMaxBuses; ++b) {
    const auto k = static_cast<std::size_t>(b);
    if (!config_.bus_enabled[k]) continue;
    const BusState s = in.buses[k];
    const auto wbit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(b));
    if (s == BusState::kWarning || (s == BusState::kPassive && !config_.bus_passive_is_fault)) {
      *bus_warnings = static_cast<std::uint8_t>(*bus_warnings | wbit);
    } else if (s == BusState::kPassive) {
      present |= bit(FaultCode::kBusPassive);
      raise(FaultCode::kBusPassive, b, now, 2.0);
    } else if (s == BusState::kBusOff) {
      present |= bit(FaultCode::kBusOff);
      raise(FaultCode::kBusOff, b, now, 3.0);
    }
  }

  if (in.external_fault) {
    present |= bit(FaultCode::kExternal);
    raise(FaultCode::kExternal, in.external_index, now, 0.0);
  }
  return present;
}

SafetyOutput SafetySupervisor::step(const Tick& tick, const SafetyInput& in) {
  if (!state_.started) {
    state_.started = true;
    state_.start_ns = tick.now_ns;
  }
  std::uint8_t bus_warnings = 0;
  const std::uint32_t present = watch(tick, in, &bus_warnings);

  // Stop category: controlled stop, then hold.
  if (state_.state == SafetyState::kNormal && state_.latched_codes != 0) {
    state_.state = SafetyState::kStopping;
    state_.stop_t0_ns = tick.now_ns;
  }
  if (state_.state == SafetyState::kStopping) {
    if (in.arm_at_rest) {
      state_.state = SafetyState::kHolding;
    } else if (tick.now_ns - state_.stop_t0_ns > max_stop_ns_) {
      raise(FaultCode::kStopTimeout, 0, tick.now_ns, to_seconds(tick.now_ns - state_.stop_t0_ns));
      state_.state = SafetyState::kHolding;
    }
  }

  // Reset: only at rest and only when the cause is gone.
  if (in.reset_request_id != 0 && in.reset_request_id != state_.last_reset_id) {
    state_.last_reset_id = in.reset_request_id;
    state_.reset_id = in.reset_request_id;
    if (state_.state == SafetyState::kStopping) {
      state_.reset_status = Status::kWouldBlock;
      counters_.resets_refused.inc();
    } else if (present != 0 || !in.arm_at_rest) {
      state_.reset_status = Status::kFault;
      counters_.resets_refused.inc();
    } else {
      state_.reset_status = Status::kOk;
      state_.latched.clear();
      state_.latched_mask.fill(0);
      state_.latched_codes = 0;
      state_.state = SafetyState::kNormal;
      counters_.resets_accepted.inc();
    }
  }

  SafetyOutput o;
  o.state = state_.state;
  o.allow_motion = state_.state == SafetyState::kNormal;
  o.stop_request = !o.allow_motion;
  o.hold_request = state_.state == SafetyState::kHolding || state_.state == SafetyState::kNotReady;
  o.gripper_keep_grip = !o.allow_motion;
  o.active_conditions = present;
  o.latched_codes = state_.latched_codes;
  o.bus_warnings = bus_warnings;
  o.latched = state_.latched;
  o.fault_total = state_.fault_total;
  o.reset_id = state_.reset_id;
  o.reset_status = state_.reset_status;
  return o;
}

}  // namespace gk::fw
