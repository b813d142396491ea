#include "sim/scenarios/explore/explore_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "firmware/control/safety_supervisor.hpp"
#include "host/link/vocabulary.hpp"
#include "host/tactile/kinematic_explorer.hpp"
#include "sim/lockstep/ground_truth.hpp"
#include "sim/lockstep/simulator.hpp"
#include "sim/plant/plant.hpp"
#include "sim/scenarios/explore/object_surface.hpp"
#include "sim/session/run_report.hpp"

namespace gk::explore {
namespace {

constexpr double kSettleS = 0.3;  // firmware mode: from Stop (and the release 50 ms after it) to Execute

int explored_index(const sim::Scenario& s) {
  for (std::size_t i = 0; i < s.plant.objects.size(); ++i) {
    if (s.explore.object.empty() || s.plant.objects[i].name == s.explore.object) return static_cast<int>(i);
  }
  return -1;
}

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

host::ExploreFlowConfig flow_config(const sim::Scenario& s, const ExploreRunOptions& o,
                                    const Eigen::Isometry3d& base_inv) {
  host::ExploreFlowConfig fc;
  const Eigen::Isometry3d box = base_inv * s.explore.box;
  fc.box.centre_m = box.translation();
  fc.box.orientation = Eigen::Quaterniond(box.linear()).normalized();
  fc.box.size_m = s.explore.box_size_m;
  fc.steps = o.steps.value_or(s.explore.steps);
  fc.interval_steps = s.explore.interval_steps;
  fc.affordance = o.affordance;
  fc.lift_height_m = o.lift_height_m;
  return fc;
}

void ground_truth(ExploreRunResult& r, const ObjectSurface& surface) {
  ContactGroundTruth g;
  double sum = 0.0;
  std::size_t within = 0;
  for (const auto& c : r.flow->contacts().points()) {
    Eigen::Vector3d cp, n;
    const double d = std::fabs(surface.distance(c.position, &cp, &n));
    sum += d;
    g.max_abs_m = std::max(g.max_abs_m, d);
    if (d <= 0.005) ++within;
    ++g.checked;
  }
  if (g.checked > 0) {
    g.mean_abs_m = sum / static_cast<double>(g.checked);
    g.within_5mm = static_cast<double>(within) / static_cast<double>(g.checked);
  }
  r.ground_truth = g;
}

ExploreRunResult run_kinematic(const sim::Scenario& s, const ExploreRunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ExploreRunResult r;
  const int obj = explored_index(s);
  const Eigen::Isometry3d base_inv = s.plant.arm.base_pose.inverse();
  const sim::Plant plant(s.plant);
  const sim::ObjectConfig& oc = s.plant.objects[static_cast<std::size_t>(obj)];
  const ObjectSurface surface(oc, oc.pose, base_inv);
  r.object_pose_base = base_inv * oc.pose;

  host::ExploreFlowConfig fc = flow_config(s, o, base_inv);
  r.flow = std::make_shared<host::ExploreFlow>(fc);
  host::ExploreFlow& flow = *r.flow;
  host::KinematicExplorerConfig kc;
  kc.surface = [&surface](const Eigen::Vector3d& p, Eigen::Vector3d* c, Eigen::Vector3d* n) {
    return surface.distance(p, c, n);
  };
  kc.on_contact = [&flow, &r](const host::TactileContact& c) {
    flow.add_contact(c);
    ++r.contacts_streamed;
  };
  kc.box = fc.box;
  kc.supervisor = false;
  kc.dt_s = o.kinematic_dt_s;
  kc.seed = o.seed.value_or(s.seed);
  kc.table = true;
  kc.table_z = (base_inv * Eigen::Vector3d(0.0, 0.0, s.plant.table.top_z)).z();
  for (int f = 0; f < 4; ++f)
    kc.start[static_cast<std::size_t>(f)] = base_inv * plant.fingertip_pose(f).translation();
  kc.start[4] = base_inv * plant.tcp_pose().translation();
  host::KinematicExplorer ex(kc);

  const std::uint64_t end = std::uint64_t{fc.steps} + fc.settle_steps + 1;
  for (std::uint64_t k = 0; k <= end && flow.phase() != host::ExploreFlowPhase::kDone; ++k) {
    for (const host::ExploreAction& a : flow.step(k)) {
      r.sent.push_back({a.kind, a.id, k, static_cast<double>(k) * o.kinematic_dt_s, a.attractors.size()});
      if (a.kind == host::ExploreAction::Kind::kStart) {
        const fw::FieldInitResult init = ex.start();
        if (init.status != Status::kOk) {
          r.outcome.result = "rejected";
          r.outcome.detail = "the field refused the exploration box (reason " +
                             std::to_string(static_cast<int>(init.reason)) + ")";
        }
      }
      if (a.kind == host::ExploreAction::Kind::kAttractors) (void)ex.set_host_attractors(a.attractors);
    }
    if (flow.phase() == host::ExploreFlowPhase::kExploring) {
      ex.step();
      r.steps_run = k + 1;
    }
    if (flow.phase() == host::ExploreFlowPhase::kExecuting) break;
    if (o.progress && o.progress_s > 0.0 && k > 0 &&
        k % static_cast<std::uint64_t>(std::max(1.0, o.progress_s / o.kinematic_dt_s)) == 0) {
      o.progress(fmt("step %.0f, %.0f contacts stored, phase ", static_cast<double>(k),
                     static_cast<double>(flow.contacts().size())) +
                 host::to_string(flow.phase()));
    }
  }
  r.small_reconfigurations = static_cast<std::uint32_t>(ex.stats().small_reconfigurations);
  r.large_reconfigurations = static_cast<std::uint32_t>(ex.stats().large_reconfigurations);
  ground_truth(r, surface);
  if (r.outcome.result.empty()) {
    r.outcome.result = flow.executed() ? "not-executed" : "no-affordance";
    r.outcome.detail = flow.executed()
                           ? "kinematic explorer: no plant physics, the chosen affordance is not executed"
                           : "no executable face pair in the contact set";
  }
  r.outcome.hold_required_s = s.explore.hold_s;
  r.step_s = o.kinematic_dt_s;
  r.sim_s = static_cast<double>(r.steps_run) * o.kinematic_dt_s;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.real_time_factor = r.wall_s > 0.0 ? r.sim_s / r.wall_s : 0.0;
  return r;
}

ExploreRunResult run_firmware(const sim::Scenario& s, const ExploreRunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<host::TactileContact> prior;
  if (o.kinematic_prior) {
    ExploreRunOptions ko = o;
    ko.mode = ExploreMode::kKinematic;
    ko.progress = {};
    ko.steps = o.prior_steps;
    const ExploreRunResult k = run_kinematic(s, ko);
    prior = k.flow->contacts().points();
  }
  ExploreRunResult r;
  r.prior_contacts = prior.size();
  const int obj = explored_index(s);
  const sim::ObjectConfig& oc = s.plant.objects[static_cast<std::size_t>(obj)];
  const Eigen::Isometry3d base_inv = s.plant.arm.base_pose.inverse();
  r.object_pose_base = base_inv * oc.pose;
  host::ExploreFlowConfig fc = flow_config(s, o, base_inv);
  fc.prior_contacts = std::move(prior);
  const double step_s = o.step_s.value_or(s.explore.step_s);
  fc.settle_steps = static_cast<std::uint32_t>(std::max(1.0, std::ceil(kSettleS / step_s)));
  r.flow = std::make_shared<host::ExploreFlow>(fc);

  sim::SimulatorOptions so;
  so.seed = o.seed;
  so.log_dir = o.log_dir;
  sim::Simulator simulator(s, so);
  sim::FirmwareInLoop loop(simulator, sim::firmware_params_for(s, o.params));
  loop.set_hooks(o.hooks);
  ExploreTaskConfig tc;
  tc.control_period_ns = from_seconds(step_s);
  ExploreHostTask task(tc, *r.flow);
  loop.set_host_task(&task);
  sim::Plant& plant = simulator.plant();

  const double budget_s = static_cast<double>(fc.steps + fc.settle_steps) * step_s;
  const TimeNs end_ns =
      from_seconds(o.duration_s.value_or(5.0 + budget_s + o.execute_timeout_s + s.explore.hold_s));
  // Ground truth after Execute: the rise above the height at release, and the hold.
  sim::LiftProbe lift(plant, obj);
  sim::HoldProbe hold(plant, obj, sim::HoldCriteria{o.lift_threshold_m, o.hold_drift_m, s.explore.hold_s});
  std::optional<TimeNs> final_seen;
  TimeNs next_progress = from_seconds(o.progress_s);
  ExploreOutcomeInfo& out = r.outcome;
  out.hold_required_s = s.explore.hold_s;

  while (simulator.now() < end_ns) {
    if (simulator.step() != Status::kOk && simulator.plant_faulted()) {
      out.result = "plant-fault";
      out.detail = simulator.plant_fault();
      break;
    }
    const TimeNs now = simulator.now();
    // Release the explored object once exploration stopped.
    if (task.stopped_ns() && !out.released && s.explore.release_after_explore &&
        now - *task.stopped_ns() >= ms(50)) {
      (void)plant.set_object_fixed(oc.name, false);
      out.released = true;
      lift.restart(plant);
      hold.restart(plant);
    }
    // Ground truth after Execute.
    if (task.executed_ns()) {
      lift.sample(plant, now);
      hold.sample(plant, now);
      out.lift_m = lift.lift_m();
      out.held_s = hold.held_s();
      if (hold.held()) {
        out.success = true;
        out.result = "held";
        break;
      }
      const auto& es = task.last_status();
      const bool final =
          es && es->command_id == task.executed_id() && es->outcome != hal::ExploreOutcome::kNone;
      if (final && !final_seen) final_seen = now;
      if (final_seen && now - *final_seen >= from_seconds(0.5) && !hold.holding()) break;
      if (now - *task.executed_ns() >= from_seconds(o.execute_timeout_s)) {
        out.result = "timeout";
        break;
      }
    }
    if (r.flow->phase() == host::ExploreFlowPhase::kDone) {
      out.result = "no-affordance";
      out.detail = "no executable face pair in the contact set";
      break;
    }
    if (task.started()) {
      const auto& es = task.last_status();
      if (!es && now - task.start_ns() >= from_seconds(o.no_status_timeout_s)) {
        out.result = "no-firmware-explorer";
        out.detail = "no ExploreStatus from the firmware within " + fmt("%.1f s", o.no_status_timeout_s) +
                     " of the Start";
        break;
      }
      if (es && es->outcome == hal::ExploreOutcome::kRejected && !task.executed_ns()) {
        out.result = "rejected";
        out.detail = std::string("the firmware rejected command ") + std::to_string(es->command_id) + ": " +
                     host::link::to_string(es->reason);
        break;
      }
    }
    if (o.progress && now >= next_progress) {
      next_progress += from_seconds(o.progress_s);
      const auto& es = task.last_status();
      o.progress(fmt("t=%.2f s, step %.0f, %.0f contacts stored, flow ", to_seconds(now),
                     static_cast<double>(task.control_step()),
                     static_cast<double>(r.flow->contacts().size())) +
                 host::to_string(r.flow->phase()) +
                 (es ? std::string(", firmware ") + host::link::to_string(es->phase) : ""));
    }
  }
  loop.set_host_task(nullptr);
  r.steps_run = task.stopped_ns() ? fc.steps : task.control_step();
  r.sent = task.sent();
  r.status_changes = task.status_changes();
  r.contacts_streamed = task.contacts_received();
  if (const auto& es = task.last_status()) {
    r.small_reconfigurations = es->small_reconfigurations;
    r.large_reconfigurations = es->large_reconfigurations;
    r.contacts_dropped_fw = es->contacts_dropped;
    out.firmware_phase = host::link::to_string(es->phase);
    out.firmware_outcome = host::link::to_string(es->outcome);
    out.firmware_reason = host::link::to_string(es->reason);
    out.firmware_lift_m = es->lift_height_m;
  }
  for (const std::string& e : task.errors()) r.warnings.push_back(e);
  for (const hal::FaultReport& f : loop.host().faults())
    r.faults.push_back(sim::fault_line(sim::to_hil_fault(f)));
  if (out.result.empty()) {
    if (!task.executed_ns()) {
      out.result = "timeout";
      out.detail = "the run ended before an affordance was executed";
    } else if (out.lift_m < o.lift_threshold_m) {
      out.result = "not-lifted";
    } else {
      out.result = hold.holding() ? "timeout" : (out.held_s > 0.0 ? "dropped" : "lost");
    }
    if (out.detail.empty()) {
      out.detail = fmt("object rose %.3f m, held %.2f s of %.2f s", out.lift_m, out.held_s, s.explore.hold_s);
    }
  }
  if (!r.faults.empty() && !out.success) out.detail += "; first fault: " + r.faults.front();
  const ObjectSurface surface(oc, oc.pose, base_inv);
  ground_truth(r, surface);
  r.firmware_ticks = loop.firmware_ticks();
  r.step_s = step_s;
  r.sim_s = to_seconds(simulator.now());
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.real_time_factor = r.wall_s > 0.0 ? r.sim_s / r.wall_s : 0.0;
  for (const std::string& w : simulator.warnings()) r.warnings.push_back(w);
  return r;
}

}  // namespace

const char* to_string(ExploreMode m) {
  return m == ExploreMode::kFirmware ? "firmware-in-loop" : "kinematic";
}

void place_explored_object(sim::Scenario& scenario, const Eigen::Isometry3d& pose_world) {
  const int i = explored_index(scenario);
  if (i < 0) return;
  sim::ObjectConfig& o = scenario.plant.objects[static_cast<std::size_t>(i)];
  const Eigen::Isometry3d motion = pose_world * o.pose.inverse();
  o.pose = pose_world;
  scenario.explore.box = motion * scenario.explore.box;
}

ExploreRunResult run_exploration(const sim::Scenario& scenario, const ExploreRunOptions& options) {
  if (!scenario.explore.present)
    throw sim::ScenarioError(scenario.source + ": explore: the scenario has no explore section");
  if (explored_index(scenario) < 0)
    throw sim::ScenarioError(scenario.source + ": explore: no object to explore");
  ExploreRunResult r = options.mode == ExploreMode::kKinematic ? run_kinematic(scenario, options)
                                                               : run_firmware(scenario, options);
  r.scenario = scenario.name;
  r.object = scenario.plant.objects[static_cast<std::size_t>(explored_index(scenario))].name;
  r.mode = options.mode;
  r.steps = options.steps.value_or(scenario.explore.steps);
  return r;
}

}  // namespace gk::explore
