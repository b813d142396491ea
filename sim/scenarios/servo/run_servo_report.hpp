#pragma once
// Ground-truth figures of the visual-servo refinement in a lockstep run (gripkit run), from the
// plant (the firmware never sees them): the true TCP (plant, between the pads) against the scenario's grasp
// pose.
//
//   enable_servo_for(scenario, params);          // before the HilSession: servo on for camera scenarios
//   auto report = attach_servo_report(session);  // after the other host tasks (it calls them first)
//   ... session.run() ...
//   if (report) report->write(json);             // open_loop_error_m, servo_error_m, servo_error_rad,
//   converge_s
//
// open_loop_error_m: at the end of the approach (first tick the sequencer leaves it), the TCP's distance from
//   the pose the approach aimed at: the grasp pose, or with the servo on the refine standoff (the grasp pose
//   moved back along the approach by the sequencer's refine_standoff_m).
// servo_error_m / servo_error_rad: at the end of refine (the tick the sequencer leaves it), TCP vs grasp pose
//   (position distance, rotation angle). converge_s: refine start -> end when it ended converged (the next
//   phase is close); null otherwise. All null when no refine ran (servo off, or no grasp).
// Not real-time code. Lifetime: destroy the report before the session it is attached to.

#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "firmware/runtime/params.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"

namespace gk::sim {

// Scenarios with a camera block and a grasp get the firmware's visual servo (params.servo.enabled).
void enable_servo_for(const sim::Scenario& scenario, fw::Params& params);

// gripkit run --servo MODE: "auto" (the default) = enable_servo_for() unless the firmware parameters came
// from an explicit --config (then its servo.enabled stands); "on" / "off" force the servo either way (the
// open-loop baseline of a camera scenario: --servo off). Returns "" or a one-line error naming the mode.
std::string apply_servo_mode(const std::string& mode, bool explicit_config, const sim::Scenario& scenario,
                             fw::Params& params);

class ServoReport final : public sim::HostTask {
 public:
  explicit ServoReport(sim::HilSession& session);
  ~ServoReport() override;
  ServoReport(const ServoReport&) = delete;
  ServoReport& operator=(const ServoReport&) = delete;

  void tick(const Tick& tick, host::link::HostLinkClient& host) override;

  std::optional<double> open_loop_error_m() const { return open_loop_m_; }
  std::optional<double> servo_error_m() const { return servo_m_; }
  std::optional<double> servo_error_rad() const { return servo_rad_; }
  std::optional<double> converge_s() const { return converge_s_; }
  // Writes the four fields (null when absent) plus "servo": {enabled, refine_start_s, refine_end_s,
  // end_phase}.
  void write(nlohmann::json& j) const;

 private:
  double tcp_error_m(const Eigen::Vector3d& target) const;
  double tcp_error_rad() const;

  sim::HilSession& session_;
  sim::HostTask* previous_ = nullptr;
  fw::SequencerPhase last_ = fw::SequencerPhase::kIdle;
  std::optional<double> open_loop_m_, servo_m_, servo_rad_, converge_s_, refine_start_s_, refine_end_s_;
  std::string end_phase_;
};

// gripkit run's hook: a report for runs with a grasp (null otherwise), attached to the session's loop.
std::unique_ptr<ServoReport> attach_servo_report(sim::HilSession& session);

}  // namespace gk::sim
