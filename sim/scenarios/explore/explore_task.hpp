#pragma once
// The host side of tactile exploration in the lockstep loop: a sim::HostTask that runs
// host::ExploreFlow over the host link, as a planner PC would.
//
//   1. bring-up and reset (sim/lockstep/bring_up.hpp): first StatusReport, arm Telemetry, ResetCommand,
//      wait reset_wait_s;
//   2. control step 0 = now: ExploreCommand kStart with the rough box; then every new ContactStream
//      contact (HostLinkClient::contacts(), base frame) goes into the flow, and the flow's actions go out as
//      ExploreCommands (kAttractors every interval, kStop at the budget, kExecute of the best affordance
//      after the settle steps). A control step is control_period_ns of virtual time from the Start (the
//      session sets the scenario's explore.step_s, 40 ms by default; the firmware ticks at 333 Hz in
//      it).
//   3. ExploreStatus reports are recorded (phase changes, outcome, reason, reconfiguration counts).
// Only what arrives over the link is used; the session (explore_session.hpp) adds the plant's ground truth.
// Not real-time code; not thread-safe.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hal/api/devices/host_messages.hpp"
#include "hal/base/time.hpp"
#include "host/link/host_link_client.hpp"
#include "host/tactile/explore_flow.hpp"
#include "sim/lockstep/bring_up.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"

namespace gk::explore {

struct ExploreTaskConfig {
  DurationNs control_period_ns = ms(40);  // one control step
  double reset_fallback_s = 3.0;          // reset even without arm telemetry after this long
  double reset_wait_s = 0.6;              // after the reset, before the Start
};

struct SentCommand {
  host::ExploreAction::Kind kind = host::ExploreAction::Kind::kStart;
  std::uint32_t id = 0;
  std::uint64_t control_step = 0;
  double time_s = 0.0;  // virtual time
  std::size_t attractors = 0;
};

struct ExploreStatusChange {
  double time_s = 0.0;  // virtual time when the host saw it
  hal::ExplorePhase phase = hal::ExplorePhase::kIdle;
  hal::ExploreOutcome outcome = hal::ExploreOutcome::kNone;
  hal::ExploreReason reason = hal::ExploreReason::kNone;
  std::uint32_t command_id = 0;
};

// The wire form of a flow action (base frame; finger order 0 index, 1 middle, 2 ring, 3 thumb).
hal::ExploreCommand to_explore_command(const host::ExploreAction& a);

class ExploreHostTask final : public sim::HostTask {
 public:
  // `flow` is owned by the caller and outlives the task.
  ExploreHostTask(const ExploreTaskConfig& config, host::ExploreFlow& flow);

  void tick(const Tick& tick, host::link::HostLinkClient& host) override;

  const host::ExploreFlow& flow() const { return flow_; }
  bool started() const { return started_; }
  TimeNs start_ns() const { return start_ns_; }
  std::uint64_t control_step() const { return step_; }
  // When the flow entered its settle phase (Stop sent), virtual time; nullopt before.
  std::optional<TimeNs> stopped_ns() const { return stopped_ns_; }
  std::optional<TimeNs> executed_ns() const { return executed_ns_; }
  std::uint32_t executed_id() const { return executed_id_; }  // 0 before Execute
  const std::vector<SentCommand>& sent() const { return sent_; }
  const std::vector<ExploreStatusChange>& status_changes() const { return changes_; }
  const std::optional<hal::ExploreStatus>& last_status() const { return last_status_; }
  std::uint64_t contacts_received() const { return contacts_seen_; }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  ExploreTaskConfig config_;
  host::ExploreFlow& flow_;
  sim::BringUp bring_up_;
  TimeNs start_ns_ = 0;
  bool started_ = false;
  std::uint64_t step_ = 0;
  std::optional<std::uint64_t> last_step_;
  std::size_t contact_cursor_ = 0;
  std::uint64_t contacts_seen_ = 0;
  std::optional<TimeNs> stopped_ns_, executed_ns_;
  std::uint32_t executed_id_ = 0;
  std::vector<SentCommand> sent_;
  std::vector<ExploreStatusChange> changes_;
  std::optional<hal::ExploreStatus> last_status_;
  std::vector<std::string> errors_;
};

}  // namespace gk::explore
