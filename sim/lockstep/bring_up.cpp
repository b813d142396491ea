#include "sim/lockstep/bring_up.hpp"

namespace gk::sim {

bool BringUp::tick(TimeNs now, host::link::HostLinkClient& host) {
  switch (stage_) {
    case Stage::kWaitStatus:
      if (host.last_status()) {
        first_status_ns_ = now;
        stage_ = Stage::kWaitArm;
      }
      return false;
    case Stage::kWaitArm: {
      bool arm = false;
      if (const auto& t = host.last_telemetry()) {
        for (double q : t->arm_position_rad) arm = arm || q != 0.0;
      }
      if (arm || now - first_status_ns_ >= from_seconds(config_.reset_fallback_s)) reset(host, now);
      return false;
    }
    case Stage::kResetWait:
      if (now - reset_ns_ < from_seconds(config_.reset_wait_s)) return false;
      stage_ = Stage::kReady;
      return true;
    case Stage::kReady:
      return true;
  }
  return false;
}

void BringUp::reset(host::link::HostLinkClient& host, TimeNs now) {
  host.send(hal::ResetCommand{++resets_});
  reset_ns_ = now;
  stage_ = Stage::kResetWait;
}

}  // namespace gk::sim
