#pragma once
// Module shell of the F/T collision detector (firmware/control/collision_detector.hpp): one detector
// step per new F/T sample (saturated samples are invalid), armed and tared by the sequencer's
// CollisionControl; a stale sensor feeds invalid samples so the detector's own sensor_fault trips.
// Rate: the F/T rate group, right after the F/T driver's step. Real-time safe, O(1).

#include "firmware/control/collision_detector.hpp"
#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/devices/ft_sensor.hpp"

namespace gk::fw {

class CollisionModule final : public Module {
 public:
  Status configure(const CollisionDetectorConfig& config, hal::FtSensor& ft, Topics& topics) {
    const Status s = detector_.configure(config);
    if (s != Status::kOk) return s;
    ft_ = &ft;
    topics_ = &topics;
    return Status::kOk;
  }
  const char* name() const override { return "collision"; }
  void run(const Tick& tick) override {
    const hal::FtFeedback& fb = ft_->feedback();
    const bool fresh = fb.last_update_ns != last_sample_ns_;
    if (!fresh && !fb.stale) return;  // no new sample: nothing to detect on
    last_sample_ns_ = fb.last_update_ns;
    const CollisionControl& ctl = topics_->sequencer.latest().collision;
    CollisionInput in;
    in.force_n = to_vec3(fb.wrench.force_n);
    in.torque_n_m = to_vec3(fb.wrench.torque_n_m);
    in.valid = fresh && !fb.stale && !fb.saturated;
    in.armed = ctl.armed;
    in.tare_request_id = ctl.tare_request_id;
    in.clear = ctl.clear;
    topics_->collision.publish(detector_.step(tick, in), tick.now_ns);
  }
  const CollisionDetector& detector() const { return detector_; }

 private:
  CollisionDetector detector_;
  hal::FtSensor* ft_ = nullptr;
  Topics* topics_ = nullptr;
  TimeNs last_sample_ns_ = 0;
};

}  // namespace gk::fw
