// TrialRunner::run_hand: the hand trial of grasp_trial.hpp (the gripper trial is in grasp_trial.cpp).

#include "sim/lockstep/ground_truth.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/plant/plant.hpp"
#include "sim/trials/grasp_trial.hpp"
#include "sim/trials/hand_grasp.hpp"
#include "sim/trials/object_points.hpp"
#include "sim/trials/trial_steps.hpp"

namespace gk::sim::trials {

namespace {

using host::dataset::TrialRecord;

constexpr std::uint32_t kExecuteId = 1;
constexpr int kThumb = 3, kMiddle = 1;
using detail::kGraspabilityBit;
using detail::kReachabilityBit;

hal::Vec3 to_wire(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

std::uint8_t byte(hal::ExploreOutcome o) {
  return static_cast<std::uint8_t>(o);
}
std::uint8_t byte(hal::ExploreReason r) {
  return static_cast<std::uint8_t>(r);
}

}  // namespace

TrialRecord TrialRunner::run_hand(const TrialObject& object, const TrialGrasp& grasp, std::uint64_t seed) {
  TrialRecord rec = detail::start_record(object, grasp, seed, host::dataset::Effector::kHand);
  rec.grasp_type = static_cast<std::uint8_t>(hal::GraspType::kPinch);

  SurfaceMesh surface = object_surface(object);
  for (Eigen::Vector3d& v : surface.vertices) v = object.config.pose * v;
  const std::optional<HandGrasp> hand = hand_grasp_for(grasp.grasp, surface, options_.hand);
  if (!hand) {  // the closing line misses the object: no contact point for the fingers
    rec.passed_filters = false;
    rec.rejected_by = static_cast<std::uint8_t>(rec.rejected_by | kGraspabilityBit);
    rec.outcome = byte(hal::ExploreOutcome::kRejected);
    rec.reason = byte(hal::ExploreReason::kNoFingerAssigned);
    return rec;
  }
  if (!hand->fits) {
    rec.passed_filters = false;
    rec.rejected_by = static_cast<std::uint8_t>(rec.rejected_by | kGraspabilityBit);
  }
  rec.opening_m = hand->span_m;
  rec.pregrasp_pose = detail::to_record_pose(hand->start);
  const auto q_start = arm_joints_for(hand->start);
  if (!q_start) {
    rec.passed_filters = false;
    rec.rejected_by = static_cast<std::uint8_t>(rec.rejected_by | kReachabilityBit);
    rec.outcome = byte(hal::ExploreOutcome::kRejected);
    rec.reason = byte(hal::ExploreReason::kTargetUnreachable);
    return rec;
  }

  Scenario scn = detail::trial_scenario(object, ToolKind::kHand, seed, options_);
  scn.plant.arm.initial_q = *q_start;
  HilOptions ho = detail::trial_session_options(options_, *q_start, seed);
  ho.grasp = false;
  HilSession session(scn, ho);
  Plant& plant = session.sim().plant();
  const int obj = plant.find_object(object.id);
  detail::PlantLabels labels(session, obj, object, options_);
  LiftProbe lift_probe(plant, obj);
  session.add_probe(lift_probe);
  if (!plant.robot_contacts(obj).empty() || !plant.robot_table_contacts().empty()) {
    // The hand placed at the start already touches the object or the table: no fair trial.
    rec.passed_filters = false;
    rec.outcome = byte(hal::ExploreOutcome::kRejected);
    rec.reason = byte(hal::ExploreReason::kTargetUnreachable);
    return rec;
  }

  // Bring-up and reset (the session's host script), then the execution, targets in the arm base frame.
  std::optional<TimeNs> ready_ns;
  while (!session.done() && !labels.over_budget()) {
    session.step();
    if (!ready_ns && session.firmware().topics().safety.latest().allow_motion) ready_ns = session.sim().now();
    if (ready_ns && to_seconds(session.sim().now() - *ready_ns) >= options_.reset_wait_s) break;
  }
  const Eigen::Isometry3d world_to_base = scn.plant.arm.base_pose.inverse();
  hal::ExploreCommand cmd;
  cmd.id = kExecuteId;
  cmd.mode = hal::ExploreMode::kExecute;
  cmd.affordance.fingers[kThumb] = {to_wire(world_to_base * hand->thumb_m), true};
  cmd.affordance.fingers[kMiddle] = {to_wire(world_to_base * hand->finger_m), true};
  cmd.affordance.approach = to_wire(world_to_base.linear() * hand->approach);
  cmd.affordance.lift_height_m = options_.params.sequencer.lift_height_m;
  const bool sent = ready_ns && session.host().send(cmd);

  hal::ExplorePhase phase = hal::ExplorePhase::kIdle;
  std::optional<hal::ExploreStatus> final_status;
  while (sent && !session.done() && !labels.over_budget() && !final_status) {
    session.step();
    const std::optional<hal::ExploreStatus>& st = session.host().last_explore_status();
    if (!st || st->command_id != kExecuteId) continue;
    if (phase == hal::ExplorePhase::kClose && st->phase != hal::ExplorePhase::kClose) {
      rec.stop_opening_m =
          (plant.fingertip_pose(kThumb).translation() - plant.fingertip_pose(kMiddle).translation()).norm();
      if (st->phase == hal::ExplorePhase::kLift) labels.closed(rec);
    }
    phase = st->phase;
    if (st->outcome != hal::ExploreOutcome::kNone) final_status = st;
  }
  const bool cut = labels.over_budget() || !final_status;
  rec.outcome = cut ? byte(hal::ExploreOutcome::kNone) : byte(final_status->outcome);
  rec.reason = final_status ? byte(final_status->reason) : byte(hal::ExploreReason::kNone);
  labels.finish(rec, cut, final_status && final_status->outcome == hal::ExploreOutcome::kHeld,
                lift_probe.lift_m());
  return rec;
}

}  // namespace gk::sim::trials
