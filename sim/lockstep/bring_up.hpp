#pragma once
// The host's bring-up, reset and retry on the host link, shared by every lockstep host task (GraspScript,
// the exploration task, ...), using only what arrives over the link:
//   1. wait for the firmware's first StatusReport, then for Telemetry with arm positions (the drives
//      stream TPDOs: bring-up done), at most reset_fallback_s;
//   2. send a ResetCommand (the firmware moves nothing before a first reset), wait reset_wait_s: ready.
// reset() sends another ResetCommand and waits again (a retry after a "not ready" rejection).
// Called from a HostTask's tick (virtual time). Not real-time code; not thread-safe.

#include <cstdint>

#include "hal/base/time.hpp"
#include "host/link/host_link_client.hpp"

namespace gk::sim {

struct BringUpConfig {
  double reset_fallback_s = 3.0;  // reset even without arm telemetry after this long
  double reset_wait_s = 0.6;      // after a reset, before the first command
};

class BringUp {
 public:
  explicit BringUp(const BringUpConfig& config) : config_(config) {}

  // Advances one host tick at `now`; true when ready (the reset wait has passed), from the tick that
  // finds it passed on.
  bool tick(TimeNs now, host::link::HostLinkClient& host);
  // Sends ResetCommand{resets() + 1} now and waits reset_wait_s again.
  void reset(host::link::HostLinkClient& host, TimeNs now);

  bool ready() const { return stage_ == Stage::kReady; }
  std::uint32_t resets() const { return resets_; }

 private:
  enum class Stage : std::uint8_t { kWaitStatus, kWaitArm, kResetWait, kReady };

  BringUpConfig config_;
  Stage stage_ = Stage::kWaitStatus;
  TimeNs first_status_ns_ = 0, reset_ns_ = 0;
  std::uint32_t resets_ = 0;
};

}  // namespace gk::sim
