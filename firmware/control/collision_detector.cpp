#include "firmware/control/collision_detector.hpp"

namespace gk::fw {

CollisionDetector::CollisionDetector() = default;

CollisionDetector::CollisionDetector(const CollisionDetectorConfig& config) {
  (void)configure(config);
}

Status CollisionDetector::configure(const CollisionDetectorConfig& c) {
  if (!(c.force_threshold_n > 0.0) || !(c.torque_threshold_n_m > 0.0)) return Status::kInvalid;
  if (c.debounce_samples < 1 || c.debounce_samples > kMaxDebounceSamples) return Status::kInvalid;
  if (c.tare_samples < 1 || c.tare_samples > kMaxTareSamples || c.max_invalid_run < 1)
    return Status::kInvalid;
  config_ = c;
  return Status::kOk;
}

CollisionOutput CollisionDetector::step(const Tick& tick, const CollisionInput& in) {
  State& s = state_;
  if (in.tare_request_id != 0 && in.tare_request_id != s.last_tare_request) {
    s.last_tare_request = in.tare_request_id;
    s.taring = true;
    s.tare_count = 0;
    s.force_sum.setZero();
    s.torque_sum.setZero();
    s.collision = false;
    s.above_run = 0;
  }
  if (in.clear) {
    s.collision = false;
    s.above_run = 0;
  }

  const bool valid = in.valid && in.force_n.allFinite() && in.torque_n_m.allFinite();
  if (!valid) {
    counters_.invalid_samples.inc();
    if (s.invalid_run < config_.max_invalid_run + 1) ++s.invalid_run;
    s.above_run = 0;
  } else {
    s.invalid_run = 0;
    if (s.taring) {
      s.force_sum += in.force_n;
      s.torque_sum += in.torque_n_m;
      if (++s.tare_count >= config_.tare_samples) {
        const double n = static_cast<double>(s.tare_count);
        s.force_bias = s.force_sum / n;
        s.torque_bias = s.torque_sum / n;
        s.taring = false;
        s.tared = true;
        s.tare_id = s.last_tare_request;
        counters_.tares.inc();
      }
    }
    s.force = in.force_n - s.force_bias;
    s.torque = in.torque_n_m - s.torque_bias;
    if (in.armed && s.tared && !s.taring && !s.collision) {
      const bool above =
          s.force.norm() > config_.force_threshold_n || s.torque.norm() > config_.torque_threshold_n_m;
      s.above_run = above ? s.above_run + 1 : 0;
      if (s.above_run >= config_.debounce_samples) {
        s.collision = true;
        s.detected_at_ns = tick.now_ns;
        s.detected_force_n = s.force.norm();
        counters_.detections.inc();
      }
    } else if (!in.armed) {
      s.above_run = 0;
    }
  }

  CollisionOutput o;
  o.collision = s.collision;
  o.armed = in.armed;
  o.tared = s.tared && !s.taring;
  o.taring = s.taring;
  o.sensor_fault = s.invalid_run > config_.max_invalid_run;
  o.tare_id = s.tare_id;
  o.force_n = s.force;
  o.torque_n_m = s.torque;
  o.force_magnitude_n = s.force.norm();
  o.torque_magnitude_n_m = s.torque.norm();
  o.detected_at_ns = s.detected_at_ns;
  o.detected_force_n = s.detected_force_n;
  return o;
}

}  // namespace gk::fw
