#include "sim/trials/grasp_trial.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/control/ik_dls.hpp"
#include "firmware/runtime/params_configs.hpp"
#include "host/link/wire_pose.hpp"
#include "sim/lockstep/ground_truth.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/plant/plant.hpp"
#include "sim/trials/contact_labels.hpp"
#include "sim/trials/shake_test.hpp"
#include "sim/trials/trial_steps.hpp"

namespace gk::sim::trials {

namespace detail {

host::dataset::Pose to_record_pose(const Eigen::Isometry3d& t) {
  host::dataset::Pose p;
  p.xyz = {t.translation().x(), t.translation().y(), t.translation().z()};
  Eigen::Quaterniond q(t.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  p.wxyz = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

host::dataset::TrialRecord start_record(const TrialObject& object, const TrialGrasp& grasp,
                                        std::uint64_t seed, host::dataset::Effector effector) {
  host::dataset::TrialRecord rec;
  rec.object_id = object.id;
  rec.seed = seed;
  rec.effector = effector;
  rec.source = grasp.source;
  rec.parent_index = grasp.parent_index;
  rec.passed_filters = grasp.passed_filters;
  rec.rejected_by = grasp.rejected_by;
  rec.object_pose = to_record_pose(object.config.pose);
  rec.object_mass_kg = object.config.mass_kg;
  rec.object_friction = object.config.material.mu_static;
  rec.object_size_m = object.size_m;
  rec.grasp_pose = to_record_pose(grasp.grasp);
  rec.approach_distance_m = grasp.approach_distance_m;
  rec.force_limit_n = grasp.force_n;
  rec.face = grasp.face;
  return rec;
}

namespace {

// Runs the shake test on the session while the firmware holds (the plant's gravity along the TCP axes at
// the start), then restores the gravity. Returns a bit per stage whose end found held() true.
template <class Held>
std::uint8_t run_shake_test(HilSession& session, const ShakeConfig& config, const Held& held,
                            const CostBudget& budget) {
  Plant& plant = session.sim().plant();
  const Eigen::Vector3d g0 = plant.gravity();
  const Eigen::Matrix3d axes = plant.tcp_pose().linear();
  const TimeNs start = session.sim().now();
  TimeNs next_update = start;
  std::uint8_t bits = 0;
  for (int stage = 0; stage < kShakeStages && !budget.over();) {
    const TimeNs now = session.sim().now();
    if (now >= next_update) {
      plant.set_gravity(shake_gravity(config, axes, g0, to_seconds(now - start)));
      next_update += from_seconds(config.update_s);
    }
    session.step();
    if (to_seconds(session.sim().now() - start) >= shake_stage_end_s(config, stage)) {
      if (held()) bits = static_cast<std::uint8_t>(bits | (1u << stage));
      ++stage;
    }
  }
  plant.set_gravity(g0);
  return bits;
}

}  // namespace

PlantLabels::PlantLabels(HilSession& session, int object, const TrialObject& spec,
                         const TrialOptions& options)
    : session_(session),
      object_(object),
      mu_(spec.config.material.mu_static),
      options_(options),
      lift_m_(options.params.sequencer.lift_height_m),
      rise_(session.sim().plant(), object),
      slip_(object),
      budget_(session.sim().plant(), options.max_realizations) {
  session_.add_probe(slip_);
}

void PlantLabels::closed(host::dataset::TrialRecord& rec) {
  const Plant& plant = session_.sim().plant();
  closed_ = true;
  slip_.mark(plant);
  const ContactLabels labels = contact_labels(plant.robot_contacts(object_), plant.object_pose(object_),
                                              plant.object_surface(object_), mu_);
  rec.contacts = labels.contacts;
  rec.eps_l1 = labels.eps_l1;
  rec.vol_l1 = labels.vol_l1;
  rec.force_closure = labels.force_closure;
}

bool PlantLabels::held() const {
  return closed_ && rise_.rise_m(session_.sim().plant()) >= options_.lift_fraction * lift_m_ &&
         slip_.slip_m().value_or(0.0) < options_.held_slip_m;
}

void PlantLabels::finish(host::dataset::TrialRecord& rec, bool cut, bool firmware_held,
                         double highest_rise_m) {
  rec.force_stop = closed_;
  rec.lift_height_m = highest_rise_m;
  rec.lifted = closed_ && highest_rise_m >= options_.lift_fraction * lift_m_;
  rec.home_held = !cut && firmware_held && held();
  if (rec.home_held) {
    rec.shake_axes_held = run_shake_test(
        session_, options_.shake, [this] { return held(); }, budget_);
    rec.shake_held = !budget_.over() && rec.shake_axes_held == (1u << kShakeStages) - 1 && held();
  }
  rec.slip_m = slip_.slip_m().value_or(0.0);
  rec.virtual_s = to_seconds(session_.sim().now());
  rec.force_evaluations = budget_.used();
}

Scenario trial_scenario(const TrialObject& object, ToolKind tool, std::uint64_t seed,
                        const TrialOptions& options) {
  Scenario scn;
  scn.name = "trial";
  scn.source = "<trial>";
  scn.seed = seed;
  scn.duration_s = options.max_virtual_s;
  scn.plant.tool = tool;
  scn.plant.objects = {object.config};
  scn.plant.objects.front().name = object.id;
  return scn;
}

HilOptions trial_session_options(const TrialOptions& options, const std::array<double, 6>& home_q,
                                 std::uint64_t seed) {
  HilOptions ho;
  ho.params = options.params;
  ho.params.sequencer.home_joints_rad = home_q;
  ho.sim.seed = seed;
  ho.reset_wait_s = options.reset_wait_s;
  ho.hooks = options.hooks;
  return ho;
}

}  // namespace detail

namespace {

using host::dataset::TrialRecord;

// grasp_command_for() opens the jaws to width + this margin.
constexpr double kOpeningMargin = 0.012;
using detail::kReachabilityBit;

Eigen::Isometry3d pre_grasp_of(const TrialGrasp& g) {
  Eigen::Isometry3d pre = g.grasp;
  pre.translation() -= g.approach_distance_m * g.grasp.linear().col(2);
  return pre;
}

}  // namespace

Eigen::Isometry3d cell_flange_to_tcp(host::dataset::Effector effector) {
  PlantConfig robot;  // the cell's default effector, no objects
  robot.tool = effector == host::dataset::Effector::kHand ? ToolKind::kHand : ToolKind::kGripper;
  const Plant plant(robot);
  return plant.end_effector_pose().inverse() * plant.tcp_pose();
}

TrialRunner::TrialRunner(const TrialOptions& options)
    : options_(options), flange_to_tcp_(cell_flange_to_tcp(options.effector)) {
  base_in_world_ = PlantConfig().arm.base_pose;
}

std::optional<std::array<double, 6>> TrialRunner::arm_joints_for(
    const Eigen::Isometry3d& tcp_in_world) const {
  host::link::CommandFrames frames;
  frames.base_in_world = base_in_world_;
  frames.flange_to_tcp = flange_to_tcp_;
  const hal::Pose wire = host::link::to_wire_pose(tcp_in_world, frames);
  fw::Pose target;
  target.position = fw::Vec3(wire.position_m[0], wire.position_m[1], wire.position_m[2]);
  target.orientation = fw::Quat(wire.orientation_wxyz[0], wire.orientation_wxyz[1], wire.orientation_wxyz[2],
                                wire.orientation_wxyz[3]);
  fw::IkDls ik;
  if (ik.configure(fw::sequencer_config(options_.params).ik) != Status::kOk) return std::nullopt;
  const fw::JointVec seed = Eigen::Map<const fw::JointVec>(options_.params.sequencer.home_joints_rad.data());
  const fw::IkResult r = ik.solve(target, seed);
  if (r.status != Status::kOk) return std::nullopt;
  std::array<double, 6> q{};
  for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(i)] = r.q[i];
  return q;
}

TrialRecord TrialRunner::run(const TrialObject& object, const TrialGrasp& grasp, std::uint64_t seed) {
  return options_.effector == host::dataset::Effector::kHand ? run_hand(object, grasp, seed)
                                                             : run_gripper(object, grasp, seed);
}

TrialRecord TrialRunner::run_gripper(const TrialObject& object, const TrialGrasp& grasp, std::uint64_t seed) {
  TrialRecord rec = detail::start_record(object, grasp, seed, host::dataset::Effector::kGripper);
  const Eigen::Isometry3d pre = pre_grasp_of(grasp);
  rec.pregrasp_pose = detail::to_record_pose(pre);
  rec.grasp_type = static_cast<std::uint8_t>(hal::GraspType::kParallelJaw);

  Scenario scn = detail::trial_scenario(object, ToolKind::kGripper, seed, options_);
  const double stroke = scn.plant.gripper.max_opening_m;
  const double opening = grasp.opening_m > 0.0 ? std::min(grasp.opening_m, stroke) : stroke;
  rec.opening_m = opening;
  // The jaws start fully open, where the firmware's bring-up reference run leaves them; the pre-grasp step
  // then opens them to the grasp's opening. Starting them at the opening would race the reference run,
  // which drives to full open first and refuses motion until it is done.
  scn.plant.gripper.initial_opening_m = stroke;

  // The arm starts at the pre-grasp; home is the pre-grasp raised by the lift height.
  const double lift = options_.params.sequencer.lift_height_m;
  Eigen::Isometry3d home_tcp = pre;
  home_tcp.translation().z() += lift;
  const auto q_pre = arm_joints_for(pre);
  const auto q_grasp = arm_joints_for(grasp.grasp);
  const auto q_home = arm_joints_for(home_tcp);
  if (!q_pre || !q_grasp || !q_home) {
    rec.passed_filters = false;
    rec.rejected_by = static_cast<std::uint8_t>(rec.rejected_by | kReachabilityBit);
    rec.outcome = static_cast<std::uint8_t>(hal::GraspOutcome::kRejected);
    rec.reason = static_cast<std::uint8_t>(hal::GraspReason::kJointLimits);
    return rec;
  }
  scn.plant.arm.initial_q = *q_pre;
  scn.grasp.present = true;
  scn.grasp.object = object.id;
  scn.grasp.pre_grasp = pre;
  scn.grasp.grasp = grasp.grasp;
  scn.grasp.width_m = std::max(1e-4, opening - kOpeningMargin);
  scn.grasp.force_n = grasp.force_n;

  HilOptions ho = detail::trial_session_options(options_, *q_home, seed);
  ho.params.sequencer.approach_speed_scale = options_.approach_speed_scale;
  ho.settle_s = 0.0;
  HilSession session(scn, ho);
  Plant& plant = session.sim().plant();
  const int obj = plant.find_object(object.id);
  detail::PlantLabels labels(session, obj, object, options_);
  if (!plant.robot_contacts(obj).empty() || !plant.robot_table_contacts().empty()) {
    // The arm placed at the pre-grasp already touches the object or the table: no fair trial.
    rec.passed_filters = false;
    rec.outcome = static_cast<std::uint8_t>(hal::GraspOutcome::kCollision);
    rec.reason = static_cast<std::uint8_t>(hal::GraspReason::kUnexpectedContact);
    return rec;
  }

  while (!session.done() && !labels.over_budget()) {
    const fw::SequencerPhase before = session.firmware().topics().sequencer.latest().phase;
    session.step();
    const fw::SequencerPhase phase = session.firmware().topics().sequencer.latest().phase;
    if (before == fw::SequencerPhase::kClose && phase != fw::SequencerPhase::kClose) {
      rec.stop_opening_m = plant.gripper_opening_m();
      if (phase == fw::SequencerPhase::kLift) labels.closed(rec);
    }
  }
  const HilResult result = session.result();
  const bool cut = labels.over_budget() || !result.finished;
  rec.outcome = static_cast<std::uint8_t>(cut ? hal::GraspOutcome::kNone : result.outcome);
  rec.reason = static_cast<std::uint8_t>(result.reason);
  labels.finish(rec, cut, result.outcome == hal::GraspOutcome::kStable, session.lift_probe()->lift_m());
  return rec;
}

}  // namespace gk::sim::trials
