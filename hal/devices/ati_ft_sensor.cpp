#include "hal/devices/ati_ft_sensor.hpp"

#include <cmath>

namespace gk::hal {
namespace {
namespace ft = proto::ati_ft;
}  // namespace

const char* to_string(FtFault f) {
  switch (f) {
    case FtFault::kNone:
      return "none";
    case FtFault::kNoCalibration:
      return "no calibration reply";
    case FtFault::kBadCalibration:
      return "unusable calibration";
    case FtFault::kSensorStatus:
      return "sensor status error";
  }
  return "unknown";
}

Status AtiFtSensor::configure(const AtiFtConfig& config, CanBus& bus) {
  if (config.base > ft::kMaxBase || config.stale_timeout_ns <= 0 || config.tare_samples == 0 ||
      config.calibration_timeout_ns <= 0)
    return Status::kInvalid;
  if (!config.read_calibration) {
    if (config.calibration.counts_per_unit.force == 0 || config.calibration.counts_per_unit.torque == 0 ||
        !ft::force_unit_to_newton(config.calibration.units.force) ||
        !ft::torque_unit_to_newton_metre(config.calibration.units.torque))
      return Status::kInvalid;
  }
  *this = AtiFtSensor{};
  config_ = config;
  bus_ = &bus;
  assembler_ = ft::GaugeAssembler(config.base);
  if (!config.read_calibration) {
    cal_ = config.calibration;
    phase_ = FtPhase::kRunning;
  }
  health_.state = DeviceState::kStarting;
  return Status::kOk;
}

void AtiFtSensor::fail(FtFault f) {
  phase_ = FtPhase::kFailed;
  fault_ = f;
  ++health_.fault_events;
}

void AtiFtSensor::request(TimeNs now) {
  CanFrame f;
  switch (phase_) {
    case FtPhase::kCountsPerUnit:
      f = ft::encode_read_counts_per_unit(config_.base);
      break;
    case FtPhase::kUnitCodes:
      f = ft::encode_read_unit_codes(config_.base);
      break;
    case FtPhase::kMatrix:
      f = ft::encode_read_matrix(row_, config_.base).value();
      break;
    default:
      return;
  }
  send_counted(*bus_, f, now, config_.calibration_timeout_ns, health_);
  waiting_ = true;
  deadline_ns_ = now + config_.calibration_timeout_ns;
  ++tries_;
}

void AtiFtSensor::step(TimeNs now) {
  if (!bus_) return;
  if (!started_) {
    started_ = true;
    fresh_.arm(now, config_.stale_timeout_ns);
  }
  switch (phase_) {
    case FtPhase::kCountsPerUnit:
    case FtPhase::kUnitCodes:
    case FtPhase::kMatrix:
      if (!waiting_) {
        request(now);
      } else if (now >= deadline_ns_) {
        ++health_.timeouts;
        if (tries_ > config_.calibration_retries) {
          fail(FtFault::kNoCalibration);
        } else {
          parts_ = 0;
          request(now);
        }
      }
      break;
    case FtPhase::kRunning:
      if (send_counted(*bus_, ft::encode_read_gauges(config_.base), now, config_.stale_timeout_ns, health_) ==
          Status::kOk)
        ++requests_;
      break;
    case FtPhase::kFailed:
      break;
  }
  refresh(now);
}

void AtiFtSensor::on_frame(const CanFrame& frame, TimeNs now) {
  const ft::Kind kind = ft::classify(frame, config_.base);
  switch (kind) {
    case ft::Kind::kGauges1:
    case ft::Kind::kGauges2:
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      if (phase_ == FtPhase::kRunning && assembler_.feed(frame)) on_sample(assembler_.sample(), now);
      return;
    case ft::Kind::kCountsPerUnit: {
      const Expected<ft::CountsPerUnit> c = ft::decode_counts_per_unit(frame, config_.base);
      if (!c || phase_ != FtPhase::kCountsPerUnit) break;
      if (c->force == 0 || c->torque == 0) {
        fail(FtFault::kBadCalibration);
        return;
      }
      cal_.counts_per_unit = c.value();
      phase_ = FtPhase::kUnitCodes;
      waiting_ = false;
      tries_ = 0;
      ++health_.rx_frames;
      return;
    }
    case ft::Kind::kUnitCodes: {
      const Expected<ft::UnitCodes> u = ft::decode_unit_codes(frame, config_.base);
      if (!u || phase_ != FtPhase::kUnitCodes) break;
      if (!ft::force_unit_to_newton(u->force) || !ft::torque_unit_to_newton_metre(u->torque)) {
        fail(FtFault::kBadCalibration);
        return;
      }
      cal_.units = u.value();
      phase_ = FtPhase::kMatrix;
      row_ = 0;
      parts_ = 0;
      waiting_ = false;
      tries_ = 0;
      ++health_.rx_frames;
      return;
    }
    case ft::Kind::kMatrixPart: {
      const Expected<ft::MatrixPart> p = ft::decode_matrix_part(frame, config_.base);
      if (!p || phase_ != FtPhase::kMatrix) break;
      ++health_.rx_frames;
      for (std::size_t k = 0; k < 2; ++k) {
        const float v = p->values[k];
        if (!std::isfinite(v)) {
          fail(FtFault::kBadCalibration);
          return;
        }
        cal_.matrix[row_][p->part * 2 + k] = v;
      }
      parts_ = static_cast<std::uint8_t>(parts_ | (1u << p->part));
      if (parts_ == 0x7) {
        parts_ = 0;
        waiting_ = false;
        tries_ = 0;
        if (++row_ == 6) phase_ = FtPhase::kRunning;
      }
      return;
    }
    case ft::Kind::kUnknown:
      break;
    default:
      return;  // requests (ours, not echoed normally), serial, firmware version
  }
  ++health_.rx_rejected;
}

void AtiFtSensor::on_sample(const ft::GaugeSample& s, TimeNs now) {
  sample_ = s;
  ++samples_;
  fresh_.touch(now);
  feedback_.status = s.status;
  const bool bad = (s.status & ft::status_bit::kCriticalMask) != 0;
  if (bad && !status_bad_) {
    ++health_.fault_events;
    health_.error_code = s.status;
  }
  status_bad_ = bad;
  feedback_.saturated = s.saturated();
  if (feedback_.saturated || bad) return;
  if (feedback_.tare_in_progress) {
    for (std::size_t i = 0; i < 6; ++i) tare_sum_[i] += s.gauges[i];
    if (++tare_count_ >= config_.tare_samples) {
      for (std::size_t i = 0; i < 6; ++i) {
        const double mean = static_cast<double>(tare_sum_[i]) / tare_count_;
        bias_[i] = static_cast<std::int16_t>(std::lround(mean));
      }
      feedback_.tare_in_progress = false;
      feedback_.tared = true;
    }
  }
  const Expected<ft::Wrench> w = ft::compute_ft(cal_, s, bias_);
  if (!w) return;
  feedback_.wrench.force_n = w->force;
  feedback_.wrench.torque_n_m = w->torque;
  feedback_.last_update_ns = now;
}

Status AtiFtSensor::tare() {
  if (phase_ != FtPhase::kRunning || !fresh_.seen() || fresh_.stale()) return Status::kFault;
  tare_sum_ = {};
  tare_count_ = 0;
  feedback_.tare_in_progress = true;
  return Status::kOk;
}

void AtiFtSensor::refresh(TimeNs now) {
  const bool running = phase_ == FtPhase::kRunning;
  if (running && fresh_.update(now)) ++health_.stale_events;
  feedback_.stale = running && fresh_.stale();
  health_.rx_age_ns = fresh_.age_ns(now);
  health_.bus_state = bus_->error_state().state;
  const FtFault shown =
      fault_ != FtFault::kNone ? fault_ : (status_bad_ ? FtFault::kSensorStatus : FtFault::kNone);
  health_.fault_reason = static_cast<std::uint8_t>(shown);
  if (shown != FtFault::kNone) {
    health_.state = DeviceState::kFault;
  } else if (!running || !fresh_.seen()) {
    health_.state = running && fresh_.stale() ? DeviceState::kStale : DeviceState::kStarting;
  } else if (fresh_.stale()) {
    health_.state = DeviceState::kStale;
  } else {
    health_.state = DeviceState::kOperational;
  }
}

}  // namespace gk::hal
