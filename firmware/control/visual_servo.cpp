#include "firmware/control/visual_servo.hpp"

#include <cmath>

namespace gk::fw {
namespace {

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

// Scales v to norm <= limit, keeping its direction.
Vec3 saturate(const Vec3& v, double limit) {
  const double n = v.norm();
  return n > limit ? Vec3(v * (limit / n)) : v;
}

Quat exp_rotvec(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Quat::Identity();
  return Quat(Eigen::AngleAxis<double>(angle, w / angle));
}

}  // namespace

const char* to_string(ServoState s) {
  switch (s) {
    case ServoState::kIdle:
      return "idle";
    case ServoState::kRunning:
      return "running";
    case ServoState::kHolding:
      return "holding";
    case ServoState::kConverged:
      return "converged";
    case ServoState::kFault:
      return "fault";
  }
  return "?";
}

const char* to_string(ServoFault f) {
  switch (f) {
    case ServoFault::kNone:
      return "none";
    case ServoFault::kVisionTimeout:
      return "vision_timeout";
    case ServoFault::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

double adaptive_gain(const VisualServoConfig& c, double error_norm) {
  const double span = c.gain_at_goal - c.gain_far;
  const double mag = std::abs(span);
  if (mag < 1e-12) return c.gain_far;
  return span * std::exp(-c.gain_slope * error_norm / mag) + c.gain_far;
}

Status VisualServo::configure(const VisualServoConfig& c) {
  const bool ok = finite_positive(c.gain_at_goal) && finite_positive(c.gain_far) &&
                  std::isfinite(c.gain_slope) && c.gain_slope >= 0.0 &&
                  finite_positive(c.rotation_length_m) && finite_positive(c.max_linear_m_s) &&
                  finite_positive(c.max_angular_rad_s) && std::isfinite(c.min_quality) &&
                  c.min_quality >= 0.0 && c.min_quality <= 1.0 && finite_positive(c.max_measurement_age_s) &&
                  std::isfinite(c.future_tolerance_s) && c.future_tolerance_s >= 0.0 &&
                  finite_positive(c.hold_age_s) && finite_positive(c.vision_timeout_s) &&
                  c.hold_age_s < c.vision_timeout_s && finite_positive(c.converge_position_m) &&
                  finite_positive(c.converge_angle_rad) && c.converge_ticks >= 1;
  if (!ok) return Status::kInvalid;
  config_ = c;
  return Status::kOk;
}

void VisualServo::start(TimeNs now_ns) {
  out_ = VisualServoOutput{};
  out_.state = ServoState::kRunning;
  start_ns_ = now_ns;
  have_ = false;
  converged_ = false;
  capture_ns_ = 0;
  odo_ = OdoSample{};
  odo_.t_ns = now_ns;
  ring_head_ = 0;
  ring_count_ = 0;
}

void VisualServo::stop() {
  const std::uint32_t accepted = out_.accepted;
  const std::uint32_t rejected = out_.rejected;
  out_ = VisualServoOutput{};
  out_.accepted = accepted;
  out_.rejected = rejected;
  have_ = false;
}

void VisualServo::push_odometry(TimeNs t_ns) {
  odo_.t_ns = t_ns;
  ring_[static_cast<std::size_t>(ring_head_)] = odo_;
  ring_head_ = (ring_head_ + 1) % kServoHistory;
  if (ring_count_ < kServoHistory) ++ring_count_;
}

bool VisualServo::odometry_at(TimeNs t_ns, OdoSample* s) const {
  int idx = ring_head_;
  for (int n = 0; n < ring_count_; ++n) {
    idx = (idx + kServoHistory - 1) % kServoHistory;
    const OdoSample& e = ring_[static_cast<std::size_t>(idx)];
    if (e.t_ns <= t_ns) {
      *s = e;
      return true;
    }
  }
  // Older than every sample: fine while the ring still holds the start (no motion was commanded before it).
  if (ring_count_ > 0 && ring_count_ < kServoHistory) {
    *s = ring_[static_cast<std::size_t>(idx)];
    return true;
  }
  return false;
}

bool VisualServo::accept(const Tick& tick, const ServoMeasurement& m) {
  if (!is_valid_pose(m.hand, 1e-6) || !is_valid_pose(m.target, 1e-6) || !std::isfinite(m.quality) ||
      m.quality < config_.min_quality) {
    return false;
  }
  TimeNs capture = m.capture_time_ns;
  if (capture > tick.now_ns) {
    if (to_seconds(capture - tick.now_ns) > config_.future_tolerance_s) return false;
    capture = tick.now_ns;
  }
  if (to_seconds(tick.now_ns - capture) > config_.max_measurement_age_s) return false;
  if (have_ && capture <= capture_ns_) return false;
  OdoSample at{};
  if (!odometry_at(capture, &at)) return false;
  have_ = true;
  capture_ns_ = capture;
  odo_cap_ = at;
  t_cap_ = m.target.position - m.hand.position;
  r_err_cap_ = (m.target.orientation * m.hand.orientation.conjugate()).normalized();
  return true;
}

void VisualServo::zero_twist(const VisualServoInput& in) {
  out_.linear_m_s.setZero();
  out_.angular_rad_s.setZero();
  out_.tcp_target = in.tcp_nominal;
  out_.gain = 0.0;
}

const VisualServoOutput& VisualServo::step(const Tick& tick, const VisualServoInput& in) {
  if (out_.state == ServoState::kIdle) {
    zero_twist(in);
    return out_;
  }
  push_odometry(tick.now_ns);
  if (in.has_measurement && out_.state != ServoState::kFault) {
    if (accept(tick, in.measurement)) {
      ++out_.accepted;
    } else {
      ++out_.rejected;
    }
  }
  if (out_.state == ServoState::kFault) {
    zero_twist(in);
    return out_;
  }
  if (!is_valid_pose(in.tcp_nominal, 1e-6)) {
    out_.state = ServoState::kFault;
    out_.fault = ServoFault::kInvalidInput;
    zero_twist(in);
    return out_;
  }

  out_.have_measurement = have_;
  out_.measurement_age_s = to_seconds(tick.now_ns - (have_ ? capture_ns_ : start_ns_));
  if (out_.measurement_age_s > config_.vision_timeout_s) {
    out_.state = ServoState::kFault;
    out_.fault = ServoFault::kVisionTimeout;
    zero_twist(in);
    return out_;
  }

  if (have_) {
    // Error now = the captured error moved by the commanded motion since the capture.
    const Quat d_rot = odo_.orientation * odo_cap_.orientation.conjugate();
    out_.error_position_m = t_cap_ - (odo_.position - odo_cap_.position);
    out_.error_rotation_rad = rotation_vector(r_err_cap_ * d_rot.conjugate());
    out_.error_m = out_.error_position_m.norm();
    out_.error_rad = out_.error_rotation_rad.norm();
  }

  if (!have_ || out_.measurement_age_s > config_.hold_age_s) {
    out_.state = converged_ ? ServoState::kConverged : ServoState::kHolding;
    out_.converged_ticks = 0;
    zero_twist(in);
    return out_;
  }

  if (out_.error_m <= config_.converge_position_m && out_.error_rad <= config_.converge_angle_rad) {
    ++out_.converged_ticks;
    if (out_.converged_ticks >= static_cast<std::uint32_t>(config_.converge_ticks)) converged_ = true;
  } else {
    out_.converged_ticks = 0;
  }
  out_.state = converged_ ? ServoState::kConverged : ServoState::kRunning;

  const double l = config_.rotation_length_m * out_.error_rad;
  const double norm = std::sqrt(out_.error_m * out_.error_m + l * l);
  out_.gain = adaptive_gain(config_, norm);
  out_.linear_m_s = saturate(out_.gain * out_.error_position_m, config_.max_linear_m_s);
  out_.angular_rad_s = saturate(out_.gain * out_.error_rotation_rad, config_.max_angular_rad_s);

  const double dt = tick.dt_s();
  out_.tcp_target.position = in.tcp_nominal.position + out_.linear_m_s * dt;
  out_.tcp_target.orientation =
      (exp_rotvec(out_.angular_rad_s * dt) * in.tcp_nominal.orientation).normalized();
  // Commanded odometry over the coming period.
  odo_.position += out_.linear_m_s * dt;
  odo_.orientation = (exp_rotvec(out_.angular_rad_s * dt) * odo_.orientation).normalized();
  return out_;
}

}  // namespace gk::fw
