#pragma once
// gripkit run's grasp run of a scenario (docs/hil.md): a HilSession with the run's faults (fault_plan.hpp),
// the allocation guard around every firmware tick (tick_alloc_counter.hpp), a wall-clock cost clock for the
// firmware's tick costs, the vision host task for camera scenarios (sim/scenarios/vision) and the
// visual-servo ground truth for runs with a grasp (sim/scenarios/servo).
//
//   GraspRun run(scenario, faults, options);   // scenario: with the plan's bus and device faults added
//   const HilResult r = run.run(progress, 1.0);
//   nlohmann::json j = run.report(r);          // the run report (run_report.hpp) + the grasp section
//
// The grasp section of the report: host_link {session, host_counter, firmware_rejected {bad_mac,
// stale_counter, wrong_session}, heartbeats_sent, commands_sent, host_rejected {...}}, lift_height_m,
// final_rise_m, reported_lift_height_m, tick_cost_us {p50, p99, max, mean}, grasp {sent_s, attempts, resets,
// outcome_time_s, command {pre_grasp, grasp, approach, opening_m, force_limit_n}} (scenarios with a grasp),
// vision (camera scenarios), servo_enabled and the servo figures (run_servo_report.hpp).
// Errors: the constructor throws SimError (one line; "... parameters refused ..." for firmware parameters
// the firmware refuses, "fault '...'" for a fault it cannot place) and std::invalid_argument (vision faults
// a scenario cannot take); run() throws SimError for a fault naming an unknown endpoint (first step).
// Not real-time code. Lifetime: one run per object; not thread-safe.

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "firmware/runtime/params.hpp"
#include "firmware/runtime/time_source.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/scenarios/servo/run_servo_report.hpp"
#include "sim/scenarios/vision/vision_producer.hpp"
#include "sim/session/fault_plan.hpp"
#include "sim/session/tick_alloc_counter.hpp"

namespace gk::sim {

struct GraspRunOptions {
  fw::Params params;  // with the servo mode applied (apply_servo_mode), before firmware_params_for()
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;          // default: the scenario's
  std::string log_dir;                       // every bus as a candump -L log DIR/<bus>.log (empty: none)
  bool grasp = true;                         // send the scenario's grasp
  std::vector<std::string> injected_faults;  // the fault specs as given (for the report)
};

// The wall clock the firmware's executive measures its tick costs with (CLOCK_MONOTONIC via steady_clock).
class SteadyCostClock final : public fw::TimeSource {
 public:
  TimeNs now_ns() override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

class GraspRun {
 public:
  GraspRun(const Scenario& scenario, const FaultPlan& faults, const GraspRunOptions& options);
  ~GraspRun();
  GraspRun(const GraspRun&) = delete;
  GraspRun& operator=(const GraspRun&) = delete;

  // Steps the session until done(); `progress` (optional) every progress_s of virtual time.
  HilResult run(const std::function<void(const HilSession&)>& progress = {}, double progress_s = 1.0);
  // The JSON of the run after run() returned `result`.
  nlohmann::json report(const HilResult& result) const;

  HilSession& session() { return *session_; }
  const HilSession& session() const { return *session_; }
  const FaultPlan& faults() const { return faults_; }
  std::uint64_t heap_allocations() const { return allocations_.allocations(); }  // in firmware ticks

 private:
  FaultPlan faults_;
  GraspRunOptions options_;
  TickAllocationCounter allocations_;
  SteadyCostClock clock_;
  std::unique_ptr<HilSession> session_;
  std::unique_ptr<VisionProducer> vision_;  // camera scenarios
  std::unique_ptr<ServoReport> servo_;      // runs with a grasp
};

}  // namespace gk::sim
