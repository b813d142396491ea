#pragma once
// Detects gaps in a device's feedback: the time between two consecutive updates of its
// `last_update_ns` (the receive time of a complete feedback set) above a threshold. Used to attribute a
// failed execution to a disturbed link (lost, burst-lost or delayed frames) when no fault latched.
// Call update() once per tick of the module that reads the feedback. Real-time safe, O(1).

#include "hal/base/time.hpp"

namespace gk::fw {

class FeedbackGap {
 public:
  // `threshold_ns` > 0: a gap longer than this is a disturbance.
  void configure(DurationNs threshold_ns) {
    threshold_ns_ = threshold_ns;
    last_ns_ = 0;
  }
  // `last_update_ns`: the device's latest update time (0: never heard). True when it changed and the
  // interval since the previous update exceeds the threshold.
  bool update(TimeNs last_update_ns) {
    if (last_update_ns == last_ns_) return false;
    const bool gap = last_ns_ != 0 && last_update_ns - last_ns_ > threshold_ns_;
    last_ns_ = last_update_ns;
    return gap;
  }

 private:
  DurationNs threshold_ns_ = 0;
  TimeNs last_ns_ = 0;
};

}  // namespace gk::fw
