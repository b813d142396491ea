#pragma once
// One tactile exploration run of a scenario with an `explore` section, in one of two modes:
//
//  - kFirmware: lockstep HIL. The real firmware (its hand module runs the potential-field explorer and the
//    affordance execution), the emulated devices and the Simbody plant in virtual time; the host side is
//    ExploreHostTask (explore_task.hpp) on the host link. When the flow sends Stop, the object is released
//    if the scenario says release_after_explore; after Execute the plant's ground truth judges the grasp:
//    success = the object rose at least lift_threshold_m above its height at release and stayed with the
//    hand (object-in-TCP position change below hold_drift_m) for hold_s without a break (the LiftProbe and
//    HoldProbe of sim/lockstep/ground_truth.hpp).
//  - kKinematic: no plant physics. host/tactile's KinematicExplorer moves the five RCPs by the firmware's
//    potential field (x += v dt) against the object's surface (ObjectSurface of the scenario's object),
//    starting where the plant puts the fingertips and the TCP at the scenario's initial configuration; the
//    same ExploreFlow runs the host side. The chosen affordance is not executed (outcome "not-executed").
//
// Frames: everything the host sees and reports is in the firmware's arm base frame.
// Errors: throws sim::SimError / sim::ScenarioError (one line) for a scenario that cannot run.
// Not real-time code.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware/runtime/params.hpp"
#include "host/tactile/explore_flow.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/scenarios/explore/explore_task.hpp"

namespace gk::explore {

enum class ExploreMode : std::uint8_t { kFirmware, kKinematic };
const char* to_string(ExploreMode m);

struct ExploreRunOptions {
  ExploreMode mode = ExploreMode::kFirmware;
  fw::Params params;  // firmware parameters (kFirmware) before firmware_params_for()
  std::optional<std::uint64_t> seed;
  std::optional<std::uint32_t> steps;  // exploration budget override (control steps)
  std::optional<double> duration_s;    // virtual-time limit (default: bring-up + budget + execution)
  std::optional<double> step_s;  // kFirmware: one control step, virtual s (default: the scenario's step_s)
  double kinematic_dt_s = 0.01;  // kKinematic: one control step (the kinematic studies' 10 ms)
  double lift_threshold_m = 0.02;
  double hold_drift_m = 0.01;
  double lift_height_m = 0.10;
  double execute_timeout_s = 30.0;   // after Execute
  double no_status_timeout_s = 2.0;  // kFirmware: no ExploreStatus this long after Start ends the run
  host::AffordanceConfig affordance{};
  // kFirmware: first run the kinematic explorer on the same object and start the host's contact set with
  // its contacts (ExploreFlowConfig::prior_contacts); the firmware still explores and executes.
  bool kinematic_prior = false;
  std::uint32_t prior_steps = 2000;  // the kinematic prior's budget
  sim::FirmwareTickHooks* hooks = nullptr;
  std::string log_dir;  // kFirmware: every bus as a candump -L log DIR/<bus>.log (empty: none)
  std::function<void(const std::string&)> progress;  // one line each
  double progress_s = 1.0;                           // virtual seconds between progress lines
};

struct ExploreOutcomeInfo {
  std::string result;    // held, lost, dropped, not-lifted, no-affordance, not-executed, rejected,
                         // no-firmware-explorer, timeout, plant-fault
  bool success = false;  // ground truth: lifted and held for hold_s
  double lift_m = 0.0;   // ground truth: highest rise of the object above its height at release
  double held_s = 0.0;   // ground truth: longest continuous time lifted and with the hand
  double hold_required_s = 2.0;
  bool released = false;                                          // the object was unfixed after exploration
  std::string firmware_phase, firmware_outcome, firmware_reason;  // last ExploreStatus (kFirmware)
  double firmware_lift_m = 0.0;
  std::string detail;  // one line
};

struct ContactGroundTruth {
  std::size_t checked = 0;
  double mean_abs_m = 0.0;  // |signed distance| of the stored contacts to the object's surface
  double max_abs_m = 0.0;
  double within_5mm = 0.0;  // fraction
};

struct ExploreRunResult {
  std::string scenario;
  std::string object;
  ExploreMode mode = ExploreMode::kFirmware;
  std::uint32_t steps = 0;      // budget
  std::uint64_t steps_run = 0;  // control steps until Stop (or the end)
  double step_s = 0.0;          // virtual seconds per control step
  std::shared_ptr<host::ExploreFlow> flow;
  std::vector<SentCommand> sent;
  std::vector<ExploreStatusChange> status_changes;
  std::size_t prior_contacts = 0;         // kinematic_prior: contacts the set started with
  std::uint64_t contacts_streamed = 0;    // contact samples the host received (stream or kinematic samples)
  std::uint64_t contacts_dropped_fw = 0;  // firmware stream overflow (ExploreStatus)
  std::uint32_t small_reconfigurations = 0, large_reconfigurations = 0;
  ContactGroundTruth ground_truth;
  ExploreOutcomeInfo outcome;
  Eigen::Isometry3d object_pose_base = Eigen::Isometry3d::Identity();  // at the start
  std::vector<std::string> faults;  // firmware FaultReports: "name (device) at T s" (sim::fault_line)
  std::vector<std::string> warnings;
  double sim_s = 0.0, wall_s = 0.0, real_time_factor = 0.0;
  std::uint64_t firmware_ticks = 0;
};

// Moves the scenario's explored object (explore.object, else the first object) to `pose_world` and its
// exploration box with it (the same rigid motion).
void place_explored_object(sim::Scenario& scenario, const Eigen::Isometry3d& pose_world);

// Runs the scenario (it must have an explore section).
ExploreRunResult run_exploration(const sim::Scenario& scenario, const ExploreRunOptions& options);

}  // namespace gk::explore
