// The main demo's per-object run: plant mesh -> sensor view -> decomposition -> plan -> GraspCommand over
// the host link -> firmware + plant in lockstep -> outcome and ground truth. See demo_session.hpp.
#include "sim/scenarios/demo/demo_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "hal/api/devices/host_messages.hpp"
#include "host/decomposition/box_tree_io.hpp"
#include "host/link/vocabulary.hpp"
#include "host/link/wire_pose.hpp"
#include "host/pipeline/grasp_command.hpp"
#include "host/pipeline/path_check.hpp"
#include "host/pipeline/pick_planner.hpp"
#include "host/pipeline/pick_report.hpp"
#include "host/pipeline/sensor_view.hpp"
#include "sim/lockstep/grasp_script.hpp"
#include "sim/lockstep/ground_truth.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"
#include "sim/session/run_report.hpp"

namespace gk::demo {
namespace {

using json = nlohmann::json;
namespace pipeline = gk::host::pipeline;
namespace link = gk::host::link;

double wall_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// The plant's object surface, posed in the world, as the host's mesh type.
host::TriangleMesh world_mesh(const sim::Plant& plant, int index) {
  const sim::SurfaceMesh& s = plant.object_surface(index);
  const Eigen::Isometry3d pose = plant.object_pose(index);
  host::TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(s.vertices.size()));
  for (std::size_t i = 0; i < s.vertices.size(); ++i)
    m.vertices.col(static_cast<Eigen::Index>(i)) = pose * s.vertices[i];
  m.triangles.resize(3, static_cast<Eigen::Index>(s.faces.size()));
  for (std::size_t i = 0; i < s.faces.size(); ++i) {
    m.triangles.col(static_cast<Eigen::Index>(i)) =
        Eigen::Vector3i(s.faces[i][0], s.faces[i][1], s.faces[i][2]);
  }
  return m;
}

// The gripper as the host knows it (its datasheet: here the cell's configuration, not the plant's state).
pipeline::GripperGeometry gripper_geometry(const sim::PlantConfig& c) {
  pipeline::GripperGeometry g;
  g.stroke_m = c.gripper.max_opening_m;
  g.finger_length_m = c.gripper.finger_length_m;
  g.pad_height_m = c.gripper.pad_height_m;
  g.pad_width_m = c.gripper.pad_width_m;
  g.tcp_offset_m = c.ft_sensor.thickness_m + c.gripper.housing_size.z() + c.gripper.finger_length_m -
                   c.gripper.pad_height_m / 2;
  g.friction = std::min(c.gripper.pad.mu_static, c.contact.objects.mu_static);
  return g;
}

// Reasons for which the next ranked hypothesis is worth sending: the firmware judged this one's geometry.
bool geometric_rejection(hal::GraspReason r) {
  return r == hal::GraspReason::kJointLimits || r == hal::GraspReason::kOutsideWorkspace ||
         r == hal::GraspReason::kApproachMismatch || r == hal::GraspReason::kInvalidCommand;
}

bool lifting(hal::SequencerPhase p) {
  return p == hal::SequencerPhase::kLift || p == hal::SequencerPhase::kVerify;
}

}  // namespace

const std::vector<DemoObject>& demo_objects() {
  static const std::vector<DemoObject> objects = {
      {"zwieback", "demo-zwieback"}, {"salt", "demo-salt"}, {"sprayer", "demo-sprayer"}};
  return objects;
}

const DemoObject* find_demo_object(std::string_view key) {
  for (const DemoObject& o : demo_objects())
    if (o.key == key) return &o;
  return nullptr;
}

std::string summary_line(const DemoResult& r) {
  std::string s = r.object + ": " + (r.picked ? "stable" : "FAILED " + r.outcome);
  if (!r.picked && !r.failure.empty()) s += " (" + r.failure + ")";
  s += ", lifted " + fmt("%.2f m", r.lift_m) + " (slip " + fmt("%.0f mm", 1e3 * r.slip_m) + ")";
  s += ", " + std::to_string(r.boxes) + (r.boxes == 1 ? " box (" : " boxes (") + std::to_string(r.leaves) +
       (r.leaves == 1 ? " leaf)" : " leaves)");
  s += ", " + std::to_string(r.hypotheses) + " hypotheses (" + std::to_string(r.valid) + " valid)";
  s += ", plan " + fmt("%.2f s", r.decompose_s + r.plan_s);
  s += ", run " + fmt("%.1f s sim", r.sim_s) + " in " + fmt("%.1f s", r.run_wall_s);
  return s;
}

DemoResult run_demo_object(const DemoObject& object, const DemoOptions& options) {
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  DemoResult r;
  r.object = object.key;
  const sim::Scenario scenario = sim::load_scenario(object.scenario);
  if (scenario.plant.objects.size() != 1) {
    throw sim::ScenarioError(scenario.source + ": objects: the demo needs exactly one object");
  }
  sim::SimulatorOptions so;
  so.seed = options.seed;
  sim::Simulator simulator(scenario, so);
  sim::FirmwareInLoop loop(simulator, sim::firmware_params_for(scenario, options.params));
  loop.set_hooks(options.hooks);
  sim::Plant& plant = simulator.plant();
  const Eigen::Isometry3d base = scenario.plant.arm.base_pose;
  const std::uint64_t seed = simulator.seed();

  json report;
  report["object"] = object.key;
  sim::RunReport common;  // the run report's scenario, scenario_file and seed; the rest is the demo's
  common.scenario = scenario.name;
  common.scenario_file = scenario.source;
  common.seed = seed;
  sim::write_run_report(common, report);

  // 1. One sensor view of the object on the table (world frame = the plant's; the arm base is `base`).
  auto t0 = std::chrono::steady_clock::now();
  pipeline::SensorViewConfig view;
  view.camera = pipeline::make_camera(base * options.camera_in_base, base * options.gaze_in_base,
                                      options.noise_sigma_m, seed);
  view.table_z = scenario.plant.table.top_z;
  view.footprint_completion = options.footprint_completion;
  pipeline::SensorView sensed;
  try {
    sensed = pipeline::sense_object(world_mesh(plant, 0), view);
  } catch (const std::exception& e) {
    r.outcome = "no-plan";
    r.failure = e.what();
    r.report = report;
    return r;
  }
  r.sense_s = wall_since(t0);
  r.points = sensed.seen_points;
  report["sensor"] = {{"camera", vec(view.camera.position)},
                      {"gaze", vec(view.camera.target)},
                      {"resolution", json::array({view.camera.width, view.camera.height})},
                      {"fov_y_rad", view.camera.fov_y},
                      {"noise_sigma_m", view.camera.noise_sigma},
                      {"scene_points", sensed.scene.cols()},
                      {"table_points", sensed.table_points},
                      {"table_z", -sensed.table.offset},
                      {"clusters", sensed.clusters},
                      {"object_points", sensed.seen_points},
                      {"footprint_completion", view.footprint_completion},
                      {"footprint_points", sensed.footprint_points},
                      {"seconds", r.sense_s}};
  say("sensed " + std::to_string(r.points) + " object points + " + std::to_string(sensed.footprint_points) +
      " footprint points (" + std::to_string(sensed.scene.cols()) + " in the view, table at z " +
      fmt("%.3f m", -sensed.table.offset) + ", noise " + fmt("%.1f mm", 1e3 * options.noise_sigma_m) + ")");

  // 2.-3. Decomposition and plan.
  const pipeline::GripperGeometry gripper = gripper_geometry(scenario.plant);
  {
    // The host's gripper model must put the TCP where the plant has it (between the pad centres).
    const Eigen::Isometry3d flange_tcp = plant.end_effector_pose().inverse() * plant.tcp_pose();
    const Eigen::Isometry3d model = link::flange_to_tcp_offset(gripper.tcp_offset_m);
    if (!flange_tcp.isApprox(model, 1e-6)) {
      throw sim::SimError("demo: the plant's flange -> TCP transform differs from the gripper model's " +
                          fmt("%.4f m offset", gripper.tcp_offset_m));
    }
  }
  const pipeline::PickPlannerConfig pc =
      pipeline::pick_config(gripper, base, view.camera.position, -sensed.table.offset);
  const pipeline::PickPlan plan = pipeline::plan_pick(sensed.object, pc);
  r.boxes = plan.tree.boxes.size();
  r.leaves = plan.tree.leaves().size();
  r.hypotheses = plan.plan.hypotheses.size();
  r.valid = plan.valid;
  r.decompose_s = plan.decompose_s;
  r.plan_s = plan.plan_s;
  report["plan"] = pipeline::plan_json(plan);
  report["plan"]["rejection_summary"] = plan.plan.rejection_summary();
  say("decomposed into " + std::to_string(r.boxes) + (r.boxes == 1 ? " box (" : " boxes (") +
      std::to_string(r.leaves) + (r.leaves == 1 ? " leaf) in " : " leaves) in ") +
      fmt("%.2f s", r.decompose_s) + "; " + std::to_string(r.hypotheses) + " hypotheses, " +
      std::to_string(r.valid) + " valid in " + fmt("%.2f s", r.plan_s));

  // 4. The GraspCommands the host will send, best first: the ranked valid hypotheses whose motions (the
  // firmware's pre-grasp joint move and approach, replayed with its kinematics) clear the boxes and the
  // table.
  link::CommandFrames frames;
  frames.base_in_world = base;
  frames.flange_to_tcp = link::flange_to_tcp_offset(gripper.tcp_offset_m);
  pipeline::CommandOptions co;
  co.force_limit_n = options.force_n;
  co.stroke_m = gripper.stroke_m;
  pipeline::PathCheckConfig path;
  path.ik = loop.firmware().sequencer_module().sequencer().config().ik;  // the cell's firmware parameters
  for (int j = 0; j < fw::kNumJoints; ++j)
    path.start(j) = scenario.plant.arm.initial_q[static_cast<std::size_t>(j)];
  path.frames = frames;
  path.gripper.finger_length_m = gripper.finger_length_m;
  path.gripper.pad_height_m = gripper.pad_height_m;
  path.gripper.pad_width_m = gripper.pad_width_m;
  path.gripper.opening_m = gripper.stroke_m;
  path.gripper.housing_size = scenario.plant.gripper.housing_size;
  path.table_z = -sensed.table.offset;
  const std::vector<host::BoxId> leaves = plan.tree.leaves();
  std::vector<const host::grasp::GraspHypothesis*> candidates;
  std::vector<hal::GraspCommand> commands;
  std::vector<int> ids;
  json checks = json::array();
  double first_clear = 0.0;  // table clearance of the first candidate's motion
  for (const auto* h : plan.candidates(plan.plan.ranking.size())) {
    if (candidates.size() >= options.max_commands) break;
    const hal::GraspCommand c = pipeline::to_grasp_command(*h, frames, co);
    const pipeline::PathCheck pcheck = pipeline::check_grasp_motion(*h, c, plan.tree, leaves, path);
    checks.push_back({{"hypothesis", h->id},
                      {"clear", pcheck.clear},
                      {"reason", pcheck.reason},
                      {"joint_travel_rad", pcheck.joint_travel_rad},
                      {"min_table_clearance_m", pcheck.min_table_clearance_m}});
    if (!pcheck.clear) {
      say("rank " + std::to_string(checks.size()) + " (hypothesis " + std::to_string(h->id) +
          ") dropped, its motion is not clear: " + pcheck.reason);
      continue;
    }
    if (candidates.empty()) first_clear = pcheck.min_table_clearance_m;
    candidates.push_back(h);
    commands.push_back(c);
    ids.push_back(h->id);
  }
  report["path_checks"] = checks;
  r.path_rejected = checks.size() - candidates.size();

  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    const std::string stem = options.out_dir + "/" + object.key;
    r.png = stem + ".png";
    pipeline::render_pick_png(plan, candidates.empty() ? plan.best() : candidates.front(), pc.planner.gripper,
                              view.camera.target - view.camera.position, r.png);
    host::BoxTreeWriteOptions wo;
    wo.projection_grid = false;
    wo.inner_faces = false;
    host::write_box_tree_json(plan.tree, stem + "-boxes.json", wo);
    std::ofstream xyz(stem + "-cloud.xyz");
    for (Eigen::Index i = 0; i < sensed.object.cols(); ++i) {
      xyz << sensed.object(0, i) << ' ' << sensed.object(1, i) << ' ' << sensed.object(2, i) << '\n';
    }
    report["files"] = {{"png", r.png}, {"boxes", stem + "-boxes.json"}, {"cloud", stem + "-cloud.xyz"}};
  }
  if (candidates.empty()) {
    r.outcome = "no-plan";
    r.failure = plan.valid == 0 ? "no valid hypothesis (" + plan.plan.rejection_summary() + ")"
                                : "no valid hypothesis with a clear path (" +
                                      checks.front()["reason"].get<std::string>() + ")";
    report["picked"] = false;
    report["failure"] = r.failure;
    report["summary"] = summary_line(r);
    r.report = report;
    return r;
  }
  const auto& best = *candidates.front();
  say("sending hypothesis " + std::to_string(best.id) + " (rank " +
      std::to_string(std::find(plan.plan.ranking.begin(), plan.plan.ranking.end(), best.id) -
                     plan.plan.ranking.begin() + 1) +
      "): box " + std::to_string(best.box) + " face " + std::to_string(best.face) + ", approach (" +
      fmt("%.2f", best.approach.x()) + ", " + fmt("%.2f", best.approach.y()) + ", " +
      fmt("%.2f", best.approach.z()) + "), width " + fmt("%.3f m", best.object_width) + ", score " +
      fmt("%.3f", best.score.total) + ", path clear by " + fmt("%.0f mm", 1e3 * first_clear) +
      " over the table");

  // 5. Lockstep HIL: the host script on the host link, the firmware, the devices and the plant.
  // The host script (sim/lockstep/grasp_script.hpp): bring-up, reset, the best hypothesis; a geometric
  // rejection sends the next ranked one, a not-ready rejection resets and resends.
  sim::GraspScript script(sim::GraspScriptOptions{}, commands, geometric_rejection);
  auto current_hypothesis = [&]() { return script.sent().empty() ? -1 : ids[script.sent().back().index]; };
  loop.set_host_task(&script);
  const int obj = 0;
  const TimeNs end = from_seconds(options.duration_s.value_or(scenario.duration_s));
  // Ground truth: the rise during lift and verify and at the end; the object's move in the gripper from the
  // start of the lift to the end (after lift, verify, home and re-verify; home turns the wrist, so the rise
  // alone says little).
  sim::LiftProbe lift(plant, obj);
  sim::SlipProbe slip(obj);
  bool close_seen = false;
  double tcp_error = std::nan(""), jaw_axis_error_deg = std::nan("");
  const DurationNs every = options.progress_s > 0.0 ? from_seconds(options.progress_s) : 0;
  TimeNs next_progress = every;
  t0 = std::chrono::steady_clock::now();
  while (simulator.now() < end) {
    if (script.done() && simulator.now() - script.outcome_at_ns() >= from_seconds(options.settle_s)) break;
    simulator.step();
    const hal::SequencerPhase phase = script.phase();
    lift.set_window(lifting(phase));
    lift.sample(plant, simulator.now());
    if (phase == hal::SequencerPhase::kLift) slip.mark(plant);
    slip.sample(plant, simulator.now());
    if (phase == hal::SequencerPhase::kClose && !close_seen && current_hypothesis() >= 0) {
      // Where the jaws are when the firmware closes them, against the planned grasp (ground truth).
      close_seen = true;
      const auto& h = plan.plan.hypotheses[static_cast<std::size_t>(current_hypothesis())];
      const Eigen::Isometry3d tcp = plant.tcp_pose();
      tcp_error = (tcp.translation() - h.grasp.translation()).norm();
      const double c = std::min(1.0, std::abs(tcp.linear().col(1).dot(h.closing.normalized())));
      jaw_axis_error_deg = std::acos(c) * 180.0 / 3.14159265358979323846;
    }
    if (every > 0 && simulator.now() >= next_progress) {
      next_progress += every;
      say("t=" + fmt("%5.1f s", to_seconds(simulator.now())) + " phase " + link::to_string(phase) +
          ", object z " + fmt("%+.3f m", lift.final_rise_m()) + ", TCP z " +
          fmt("%.3f m", plant.tcp_pose().translation().z()) + ", rtf " +
          fmt("%.2f", simulator.stats().real_time_factor()));
    }
  }
  r.run_wall_s = wall_since(t0);
  r.sim_s = to_seconds(simulator.now());
  loop.set_host_task(nullptr);
  r.lift_m = lift.lift_m();
  r.final_rise_m = lift.final_rise_m();
  for (const sim::SentGrasp& g : script.sent()) {
    r.commands.push_back({g.id, ids[g.index], to_seconds(g.sent_ns),
                          g.answered ? link::to_string(g.outcome) : "incomplete",
                          g.answered ? link::to_string(g.reason) : "none"});
  }
  if (const auto& final_status = script.final_status()) {
    r.outcome = link::to_string(final_status->outcome);
    r.reason = link::to_string(final_status->reason);
  } else {
    r.outcome = "incomplete";
    r.reason = "no final outcome within " + fmt("%.1f s", to_seconds(end));
  }
  r.slip_m = slip.slip_m().value_or(0.0);
  r.slip_deg = slip.slip_deg().value_or(0.0);
  const bool stable = script.final_status() && script.final_status()->outcome == hal::GraspOutcome::kStable;
  const bool held = r.lift_m >= kMinLiftM && r.final_rise_m >= kMinFinalRiseM && slip.marked() &&
                    r.slip_m <= kMaxSlipM && r.slip_deg <= kMaxSlipDeg;
  r.picked = stable && held;
  if (!r.picked) {
    if (!stable) {
      r.failure = "firmware outcome " + r.outcome + ", reason " + r.reason;
    } else {
      r.failure = "firmware says stable but the plant disagrees: lift " + fmt("%.3f m", r.lift_m) +
                  ", final rise " + fmt("%.3f m", r.final_rise_m) + ", slip in the gripper " +
                  fmt("%.3f m", r.slip_m) + " / " + fmt("%.1f deg", r.slip_deg);
    }
  }
  if (simulator.plant_faulted())
    r.failure += (r.failure.empty() ? "" : "; ") + std::string("plant fault: ") + simulator.plant_fault();

  json cmds = json::array();
  for (std::size_t i = 0; i < r.commands.size(); ++i) {
    const DemoCommand& c = r.commands[i];
    json j = {{"id", c.id},
              {"hypothesis", c.hypothesis},
              {"sent_s", c.sent_s},
              {"outcome", c.outcome},
              {"reason", c.reason}};
    const auto it = std::find(ids.begin(), ids.end(), c.hypothesis);
    if (it != ids.end()) {
      hal::GraspCommand wire = commands[static_cast<std::size_t>(it - ids.begin())];
      wire.id = c.id;
      j["command"] = pipeline::grasp_command_json(wire);
      j["hypothesis_detail"] =
          pipeline::hypothesis_json(plan.plan.hypotheses[static_cast<std::size_t>(c.hypothesis)]);
    }
    cmds.push_back(j);
  }
  std::vector<sim::HilFault> hil_faults;
  for (const hal::FaultReport& f : loop.host().faults()) hil_faults.push_back(sim::to_hil_fault(f));
  const json faults = sim::faults_json(hil_faults, sim::DeviceErrorForm::kNumber);
  if (!faults.empty() && !r.picked) {
    r.failure += "; first fault " + faults.front()["name"].get<std::string>() + " (" +
                 faults.front()["device"].get<std::string>() + ") at " +
                 fmt("%.2f s", faults.front()["time_s"].get<double>());
  }
  report["commands"] = cmds;
  report["hil"] = {{"outcome", r.outcome},
                   {"reason", r.reason},
                   {"outcome_time_s", script.final_status() ? to_seconds(script.outcome_at_ns()) : -1.0},
                   {"phases", sim::phases_json(script.phases())},
                   {"faults", faults},
                   {"lift_m", r.lift_m},
                   {"final_rise_m", r.final_rise_m},
                   {"slip_in_gripper_m", r.slip_m},
                   {"slip_in_gripper_deg", r.slip_deg},
                   {"tcp_error_at_close_m", std::isfinite(tcp_error) ? json(tcp_error) : json(nullptr)},
                   {"jaw_axis_error_at_close_deg",
                    std::isfinite(jaw_axis_error_deg) ? json(jaw_axis_error_deg) : json(nullptr)},
                   {"plant_fault", simulator.plant_faulted() ? simulator.plant_fault() : ""}};
  report["hil"].update(sim::timing_section_json(sim::RunTiming{
      r.sim_s, r.run_wall_s, simulator.stats().real_time_factor(), 0.0, 0, loop.firmware_ticks()}));
  report["picked"] = r.picked;
  report["failure"] = r.failure;
  report["summary"] = summary_line(r);
  r.report = report;
  return r;
}

}  // namespace gk::demo
