#pragma once
// The host side of a lockstep grasp: what a planner PC does on the host link, using only what arrives over
// it.
//   1.-2. bring-up and the first reset (bring_up.hpp): first StatusReport, arm Telemetry (at most
//      reset_fallback_s), ResetCommand, wait reset_wait_s;
//   3. send the current GraspCommand (id = first_id + commands sent so far); without commands, stop (idle);
//   4. wait for that command's final StatusReport, produced at least 40 ms after the command was sent (older
//      reports may still carry the previous outcome).
// A rejection because the arm or the safety supervisor was not ready yet is retried from step 2 (at most
// max_attempts GraspCommands in all). A rejection for which `next_on(reason)` is true sends the next command
// of the list instead, when there is one (the demo's ranked hypotheses).
// Used by HilSession, gripkit demo and bench loop's recorder. Not real-time code.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "hal/api/devices/host_messages.hpp"
#include "sim/lockstep/bring_up.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"

namespace gk::sim {

struct HilPhase {
  double time_s = 0.0;  // firmware time of the StatusReport that showed the phase first
  hal::SequencerPhase phase = hal::SequencerPhase::kIdle;
};

struct GraspScriptOptions {
  double reset_fallback_s = 3.0;  // reset even without arm telemetry after this long
  double reset_wait_s = 0.6;      // after a reset, before the grasp
  int max_attempts = 6;           // GraspCommands sent at most
  std::uint32_t first_id = 100;   // id of the first GraspCommand
};

struct SentGrasp {
  std::uint32_t id = 0;
  std::size_t index = 0;  // into the command list
  TimeNs sent_ns = 0;     // simulation time it was queued
  bool answered = false;  // a final StatusReport of this command arrived
  hal::GraspOutcome outcome = hal::GraspOutcome::kNone;
  hal::GraspReason reason = hal::GraspReason::kNone;
};

class GraspScript final : public HostTask {
 public:
  GraspScript(const GraspScriptOptions& options, std::vector<hal::GraspCommand> commands,
              std::function<bool(hal::GraspReason)> next_on = {});

  void tick(const Tick& tick, host::link::HostLinkClient& host) override;

  bool done() const { return step_ == Step::kDone; }  // a final outcome arrived
  bool idle() const { return step_ == Step::kIdle; }  // reset done, nothing to send
  const std::optional<hal::StatusReport>& final_status() const { return final_; }
  TimeNs outcome_at_ns() const { return outcome_at_; }
  const std::vector<SentGrasp>& sent() const { return sent_; }
  const std::vector<HilPhase>& phases() const { return phases_; }
  hal::SequencerPhase phase() const {
    return phases_.empty() ? hal::SequencerPhase::kIdle : phases_.back().phase;
  }
  std::uint32_t attempts() const { return static_cast<std::uint32_t>(sent_.size()); }
  std::uint32_t resets() const { return bring_up_.resets(); }
  double reported_lift_m() const { return reported_lift_; }  // highest StatusReport::lift_height_m

 private:
  enum class Step : std::uint8_t { kBringUp, kWaitOutcome, kIdle, kDone };
  void send(host::link::HostLinkClient& host, TimeNs now, const std::optional<hal::StatusReport>& st);

  GraspScriptOptions options_;
  std::vector<hal::GraspCommand> commands_;
  std::function<bool(hal::GraspReason)> next_on_;
  std::size_t next_ = 0;
  BringUp bring_up_;
  Step step_ = Step::kBringUp;
  TimeNs outcome_at_ = 0, status_time_at_send_ = 0;
  std::vector<SentGrasp> sent_;
  std::optional<hal::StatusReport> final_;
  std::vector<HilPhase> phases_;
  double reported_lift_ = 0.0;
};

}  // namespace gk::sim
