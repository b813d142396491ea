#pragma once
// The main demo, one object at a time, in lockstep HIL (docs/demo.md):
//   1. a depth camera on the robot's head sees the object on the table (one view, Gaussian range noise,
//      the plant's own object surface at its pose, robot base frame); table removal + clustering give
//      the object's cloud (host/pipeline/sensor_view.hpp);
//   2. box decomposition, 3. grasp planning (task pick, PG70 69 mm stroke, UR5 reachability at the
//      scenario's base) (host/pipeline/pick_planner.hpp);
//   4. the ranked hypotheses whose motions clear the scene (host/pipeline/path_check.hpp replays the
//      firmware's pre-grasp joint move and approach) are the candidates; a host script sends the first as a
//      GraspCommand over the host link (ISO-TP on the host bus), converted by
//      host/pipeline/grasp_command.hpp, the next one if the firmware rejects it as unreachable, and
//   5. the real firmware executes it against the emulated devices and the Simbody plant in virtual time;
//      the host reads the outcome (StatusReport) and the plant gives the ground truth (lift height).
// The object counts as picked only when the firmware reports `stable` AND the plant shows it held in the
// gripper (ground truth: lifted, still up at the end, little slip in the jaws; a LiftProbe and a SlipProbe,
// sim/lockstep/ground_truth.hpp): a firmware verdict alone is not trusted.
// This is tools/ code: it uses the simulator (sim/lockstep) and the host pipeline. Not real-time.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "firmware/runtime/params.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"

namespace gk::demo {

struct DemoObject {
  std::string key;       // --objects name: zwieback, salt, sprayer
  std::string scenario;  // config/scenarios/<scenario>.json: the cell with this object in the pick area
};
const std::vector<DemoObject>& demo_objects();
const DemoObject* find_demo_object(std::string_view key);

struct DemoOptions {
  fw::Params params;                  // firmware parameters (the cell's: config/firmware/sim-cell.json)
  std::optional<std::uint64_t> seed;  // simulator and sensor-noise seed (default: the scenario's)
  std::string out_dir;                // <key>.png, <key>-boxes.json, <key>-cloud.xyz; empty: none
  // Head camera and its gaze point (the pick area), in the arm base frame (m).
  Eigen::Vector3d camera_in_base = Eigen::Vector3d(-0.10, -0.30, 0.80);
  Eigen::Vector3d gaze_in_base = Eigen::Vector3d(0.49, 0.11, 0.05);
  double noise_sigma_m = 0.0015;                     // range noise of the depth camera
  bool footprint_completion = true;                  // host/pipeline/sensor_view.hpp
  double force_n = 40.0;                             // grip force limit sent with the GraspCommand
  std::size_t max_commands = 3;                      // ranked hypotheses tried when the firmware rejects one
  std::optional<double> duration_s;                  // virtual-time limit (default: the scenario's)
  double settle_s = 0.5;                             // run on after the final outcome
  double progress_s = 2.0;                           // progress every this many virtual seconds (0: none)
  std::function<void(const std::string&)> progress;  // one line each (without the object prefix)
  sim::FirmwareTickHooks* hooks = nullptr;
};

struct DemoCommand {
  std::uint32_t id = 0;
  int hypothesis = -1;
  double sent_s = 0.0;
  std::string outcome;  // final outcome of this command ("incomplete" when none arrived)
  std::string reason;
};

struct DemoResult {
  std::string object;
  bool picked = false;        // firmware `stable` and held in the gripper (ground truth)
  std::string outcome;        // firmware outcome of the last command, "incomplete", "no-plan" or "error"
  std::string reason;         // firmware reason, or why it did not run
  std::string failure;        // one line when !picked
  double lift_m = 0.0;        // ground truth: highest rise of the object during lift and verify
  double final_rise_m = 0.0;  // ground truth: rise at the end (after home and re-verify)
  double slip_m = 0.0;        // ground truth: the object's move in the gripper, start of lift -> end
  double slip_deg = 0.0;
  std::size_t points = 0, boxes = 0, leaves = 0, hypotheses = 0, valid = 0;
  std::size_t path_rejected = 0;  // valid hypotheses not sent: their motion would hit a box or the table
  double sense_s = 0.0, decompose_s = 0.0, plan_s = 0.0;
  double sim_s = 0.0, run_wall_s = 0.0;
  std::vector<DemoCommand> commands;
  std::string png;
  nlohmann::json report;  // everything above and more (docs/demo.md)
};

// Runs the whole path for `object`. Never throws for a failed pick (the result says why); throws
// sim::ScenarioError / sim::SimError for a scenario or simulator that cannot be built.
DemoResult run_demo_object(const DemoObject& object, const DemoOptions& options);

// "zwieback: stable, lifted 0.10 m, 3 boxes, 48 hypotheses, plan 0.12 s, run 8.1 s sim in 3.2 s"
std::string summary_line(const DemoResult& r);

// Thresholds of the ground-truth check: the object rose at least this much during lift/verify, is still
// this much above its start at the end, and moved at most this much in the gripper from the start of the
// lift to the end.
inline constexpr double kMinLiftM = 0.05;
inline constexpr double kMinFinalRiseM = 0.05;
inline constexpr double kMaxSlipM = 0.01;
inline constexpr double kMaxSlipDeg = 10.0;

}  // namespace gk::demo
