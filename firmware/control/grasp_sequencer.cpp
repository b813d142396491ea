#include "firmware/control/grasp_sequencer.hpp"

#include <cmath>

namespace gk::fw {

const char* to_string(SequencerPhase p) {
  switch (p) {
    case SequencerPhase::kIdle:
      return "idle";
    case SequencerPhase::kPreGrasp:
      return "pre-grasp";
    case SequencerPhase::kApproach:
      return "approach";
    case SequencerPhase::kServo:
      return "servo";
    case SequencerPhase::kClose:
      return "close";
    case SequencerPhase::kLift:
      return "lift";
    case SequencerPhase::kVerify:
      return "verify";
    case SequencerPhase::kHome:
      return "home";
    case SequencerPhase::kReverify:
      return "reverify";
    case SequencerPhase::kDone:
      return "done";
  }
  return "unknown";
}

const char* to_string(GraspOutcome o) {
  switch (o) {
    case GraspOutcome::kNone:
      return "none";
    case GraspOutcome::kRunning:
      return "running";
    case GraspOutcome::kStable:
      return "stable";
    case GraspOutcome::kEmpty:
      return "empty";
    case GraspOutcome::kLost:
      return "lost";
    case GraspOutcome::kTimeout:
      return "timeout";
    case GraspOutcome::kCollision:
      return "collision";
    case GraspOutcome::kFault:
      return "fault";
    case GraspOutcome::kRejected:
      return "rejected";
    case GraspOutcome::kAborted:
      return "aborted";
  }
  return "unknown";
}

GraspSequencer::GraspSequencer() : ik_(config_.ik) {}

GraspSequencer::GraspSequencer(const SequencerConfig& config) : ik_(config_.ik) {
  (void)configure(config);
}

Status GraspSequencer::configure(const SequencerConfig& c) {
  if (running()) return Status::kWouldBlock;
  const bool positive =
      c.opening_max_m > 0.0 && c.force_limit_max_n > 0.0 && c.approach_alignment_max_rad > 0.0 &&
      c.min_approach_distance_m > 0.0 && c.power_overtravel_m >= 0.0 && c.power_backoff_m >= 0.0 &&
      c.lift_height_m >= 0.0 && c.approach_speed_scale > 0.0 && c.approach_speed_scale <= 1.0 &&
      c.move_speed_scale > 0.0 && c.move_speed_scale <= 1.0 && c.pre_grasp_timeout_s > 0.0 &&
      c.approach_timeout_s > 0.0 && c.refine_timeout_s > 0.0 && c.close_timeout_s > 0.0 &&
      c.lift_timeout_s > 0.0 && c.verify_timeout_s > 0.0 && c.home_timeout_s > 0.0 &&
      c.reverify_timeout_s > 0.0 && c.refine_standoff_m >= 0.0;
  if (!positive || !c.home_joints.allFinite()) return Status::kInvalid;
  const WorkspaceLimits& w = c.workspace;
  if (!(w.min_radius_m >= 0.0) || !(w.max_reach_m > w.min_radius_m) || !(w.max_z_m > w.min_z_m)) {
    return Status::kInvalid;
  }
  IkDls ik;
  const Status s = ik.configure(c.ik);
  if (s != Status::kOk) return s;
  if (!ik.within_limits(c.home_joints)) return Status::kInvalid;
  config_ = c;
  ik_ = ik;
  return Status::kOk;
}

bool GraspSequencer::running() const {
  return state_.phase != SequencerPhase::kIdle && state_.phase != SequencerPhase::kDone;
}

double GraspSequencer::timeout_s(SequencerPhase p) const {
  switch (p) {
    case SequencerPhase::kPreGrasp:
      return config_.pre_grasp_timeout_s;
    case SequencerPhase::kApproach:
      return config_.approach_timeout_s;
    case SequencerPhase::kServo:
      return config_.refine_timeout_s;
    case SequencerPhase::kClose:
      return config_.close_timeout_s;
    case SequencerPhase::kLift:
      return config_.lift_timeout_s;
    case SequencerPhase::kVerify:
      return config_.verify_timeout_s;
    case SequencerPhase::kHome:
      return config_.home_timeout_s;
    case SequencerPhase::kReverify:
      return config_.reverify_timeout_s;
    case SequencerPhase::kIdle:
    case SequencerPhase::kDone:
      break;
  }
  return 1e9;
}

double GraspSequencer::standoff_m() const {
  return config_.visual_servo_enabled && state_.command.type == GraspType::kPinch ? config_.refine_standoff_m
                                                                                  : 0.0;
}

bool GraspSequencer::in_workspace(const Vec3& p) const {
  const WorkspaceLimits& w = config_.workspace;
  const double radial = std::hypot(p.x(), p.y());
  const double reach = (p - ik_.kinematics().shoulder_position()).norm();
  return radial >= w.min_radius_m && reach <= w.max_reach_m && p.z() >= w.min_z_m && p.z() <= w.max_z_m;
}

GraspReason GraspSequencer::validate(const SequencerInput& in, JointVec* q_pre) const {
  const GraspCommand& c = in.command;
  auto unit_quat = [](const Quat& q) { return q.coeffs().allFinite() && std::abs(q.norm() - 1.0) < 1e-3; };
  if (!c.pre_grasp.position.allFinite() || !c.grasp.position.allFinite() ||
      !unit_quat(c.pre_grasp.orientation) || !unit_quat(c.grasp.orientation) || !c.approach_dir.allFinite() ||
      std::abs(c.approach_dir.norm() - 1.0) > 1e-2) {
    return GraspReason::kInvalidCommand;
  }
  if (!(c.opening_width_m > 0.0 && c.opening_width_m <= config_.opening_max_m) ||
      !(c.force_limit_n > 0.0 && c.force_limit_n <= config_.force_limit_max_n) ||
      (c.type != GraspType::kPinch && c.type != GraspType::kPower)) {
    return GraspReason::kInvalidCommand;
  }
  if (!in.trajectory.valid) return GraspReason::kArmNotReady;
  if (!in.safety_allow_motion) return GraspReason::kSafetyNotReady;
  const Vec3 dir = c.approach_dir.normalized();
  const Vec3 overtravel =
      c.grasp.position + (c.type == GraspType::kPower ? config_.power_overtravel_m : 0.0) * dir;
  if (!in_workspace(c.pre_grasp.position) || !in_workspace(c.grasp.position) || !in_workspace(overtravel)) {
    return GraspReason::kOutsideWorkspace;
  }
  const Vec3 line = c.grasp.position - c.pre_grasp.position;
  if (line.norm() < config_.min_approach_distance_m) return GraspReason::kApproachMismatch;
  if (config_.visual_servo_enabled && c.type == GraspType::kPinch &&
      line.norm() <= config_.refine_standoff_m) {
    return GraspReason::kApproachMismatch;  // the refine standoff would lie behind the pre-grasp pose
  }
  const double cos_angle = line.normalized().dot(dir);
  if (cos_angle < std::cos(config_.approach_alignment_max_rad)) return GraspReason::kApproachMismatch;

  Pose pre = c.pre_grasp;
  pre.orientation.normalize();
  const IkResult r_pre = ik_.solve(pre, in.trajectory.q_target);
  if (r_pre.status != Status::kOk) return GraspReason::kJointLimits;
  Pose grasp = c.grasp;
  grasp.orientation.normalize();
  const IkResult r_grasp = ik_.solve_bounded(grasp, r_pre.q, config_.ik.max_iterations);
  if (r_grasp.status != Status::kOk) return GraspReason::kJointLimits;
  if (c.type == GraspType::kPower) {
    Pose end = grasp;
    end.position = overtravel;
    if (ik_.solve_bounded(end, r_grasp.q, config_.ik.max_iterations).status != Status::kOk) {
      return GraspReason::kJointLimits;
    }
  }
  *q_pre = r_pre.q;
  return GraspReason::kNone;
}

void GraspSequencer::request_joint_move(const JointVec& goal, double scale) {
  ArmMotionRequest& r = state_.arm;
  r.id = ++state_.next_arm_id;
  r.kind = ArmMotionKind::kJointMove;
  r.joint_goal = goal;
  r.speed_scale = scale;
}

void GraspSequencer::request_cartesian_move(const Pose& goal, double scale) {
  ArmMotionRequest& r = state_.arm;
  r.id = ++state_.next_arm_id;
  r.kind = ArmMotionKind::kCartesianMove;
  r.pose_goal = goal;
  r.speed_scale = scale;
}

void GraspSequencer::request_stop() {
  ArmMotionRequest& r = state_.arm;
  r.id = ++state_.next_arm_id;
  r.kind = ArmMotionKind::kStop;
  r.speed_scale = 1.0;
}

void GraspSequencer::command_gripper(ForceStopCommandKind kind, double width, double force,
                                     RecheckStage stage) {
  state_.gripper = ForceStopCommand{++state_.next_gripper_id, kind, width, force, stage};
}

bool GraspSequencer::gripper_answered(const SequencerInput& in) const {
  return in.gripper.command_id == state_.gripper.id && in.gripper.outcome != GripOutcome::kPending &&
         in.gripper.outcome != GripOutcome::kNone;
}

GraspSequencer::Progress GraspSequencer::arm_progress(const SequencerInput& in) const {
  if (in.trajectory.request_id != state_.arm.id) return Progress::kWaiting;
  switch (in.trajectory.request_state) {
    case RequestState::kDone:
      return Progress::kDone;
    case RequestState::kRejected:
      return Progress::kRejected;
    case RequestState::kStopped:
    case RequestState::kFailed:
      return Progress::kFailed;
    case RequestState::kNone:
    case RequestState::kActive:
      break;
  }
  return Progress::kWaiting;
}

void GraspSequencer::fail(GraspOutcome outcome, GraspReason reason) {
  state_.failed_phase = state_.phase;
  state_.outcome = outcome;
  state_.reason = reason;
  state_.phase = SequencerPhase::kDone;
  request_stop();  // controlled stop, then hold
  command_gripper(ForceStopCommandKind::kHold, 0.0, 0.0, RecheckStage::kAfterLift);  // keep the grip
  state_.collision.armed = false;
  state_.refine.active = false;
  counters_.failed.inc();
}

void GraspSequencer::succeed() {
  state_.phase = SequencerPhase::kDone;
  state_.outcome = GraspOutcome::kStable;
  state_.reason = GraspReason::kNone;
  state_.collision.armed = false;
  counters_.succeeded.inc();
}

void GraspSequencer::start(const Tick& tick, const SequencerInput& in, const JointVec& q_pre) {
  state_.command = in.command;
  state_.command.approach_dir.normalize();
  state_.command.pre_grasp.orientation.normalize();
  state_.command.grasp.orientation.normalize();
  state_.q_pre_grasp = q_pre;
  state_.command_id = in.command.id;
  state_.outcome = GraspOutcome::kRunning;
  state_.reason = GraspReason::kNone;
  state_.failed_phase = SequencerPhase::kIdle;
  state_.collision = CollisionControl{false, state_.collision.tare_request_id, false};
  state_.refine.active = false;
  counters_.started.inc();
  enter(SequencerPhase::kPreGrasp, tick, in);
}

void GraspSequencer::enter(SequencerPhase p, const Tick& tick, const SequencerInput& in) {
  state_.phase = p;
  state_.phase_t0_ns = tick.now_ns;
  const GraspCommand& c = state_.command;
  switch (p) {
    case SequencerPhase::kPreGrasp:
      state_.gripper_opened = false;
      request_joint_move(state_.q_pre_grasp, config_.move_speed_scale);
      command_gripper(ForceStopCommandKind::kOpen, c.opening_width_m, 0.0, RecheckStage::kAfterLift);
      break;
    case SequencerPhase::kApproach:
      state_.approach = GraspSequencer::ApproachStep::kTare;
      state_.collision.armed = false;
      state_.collision.clear = true;
      state_.collision.tare_request_id = ++state_.next_tare_id;
      break;
    case SequencerPhase::kServo:
      state_.refine.active = true;
      state_.refine.target = c.grasp;
      state_.refine.stage = standoff_m() > 0.0 ? 1 : 2;
      state_.refine.target_offset_m = -standoff_m() * c.approach_dir;
      break;
    case SequencerPhase::kClose:
      state_.collision.armed = false;  // the closing jaws load the wrist
      state_.refine.active = false;
      command_gripper(ForceStopCommandKind::kGrasp, 0.0, c.force_limit_n, RecheckStage::kAfterLift);
      break;
    case SequencerPhase::kLift: {
      Pose up = in.trajectory.tcp_target;
      up.position.z() += config_.lift_height_m;
      request_cartesian_move(up, config_.move_speed_scale);
      break;
    }
    case SequencerPhase::kVerify:
      command_gripper(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterLift);
      break;
    case SequencerPhase::kHome:
      request_joint_move(config_.home_joints, config_.move_speed_scale);
      break;
    case SequencerPhase::kReverify:
      command_gripper(ForceStopCommandKind::kRecheck, 0.0, 0.0, RecheckStage::kAfterHome);
      break;
    case SequencerPhase::kIdle:
    case SequencerPhase::kDone:
      break;
  }
}

SequencerOutput GraspSequencer::step(const Tick& tick, const SequencerInput& in) {
  state_.collision.clear = false;
  // New command: validate and start, or refuse.
  if (in.command.id != 0 && in.command.id != state_.last_command_id) {
    state_.last_command_id = in.command.id;
    if (running()) {
      state_.rejected_id = in.command.id;
      state_.rejected_reason = GraspReason::kBusy;
      counters_.rejected.inc();
    } else {
      JointVec q_pre = JointVec::Zero();
      const GraspReason why = validate(in, &q_pre);
      if (why == GraspReason::kNone) {
        start(tick, in, q_pre);
      } else {
        state_.command_id = in.command.id;
        state_.outcome = GraspOutcome::kRejected;
        state_.reason = why;
        state_.failed_phase = SequencerPhase::kIdle;
        state_.rejected_id = in.command.id;
        state_.rejected_reason = why;
        counters_.rejected.inc();
      }
    }
  }
  if (running()) run_phase(tick, in);
  return output();
}

void GraspSequencer::run_phase(const Tick& tick, const SequencerInput& in) {
  if (in.abort) return fail(GraspOutcome::kAborted, GraspReason::kAbortRequested);
  if (!in.safety_allow_motion) return fail(GraspOutcome::kFault, GraspReason::kSafetyFault);
  if (to_seconds(tick.now_ns - state_.phase_t0_ns) > timeout_s(state_.phase)) {
    return fail(GraspOutcome::kTimeout, GraspReason::kStepTimeout);
  }
  const GraspCommand& c = state_.command;
  // Arm-motion failures are common to every moving step.
  const Progress arm = arm_progress(in);
  const bool arm_step = state_.phase == SequencerPhase::kPreGrasp || state_.phase == SequencerPhase::kLift ||
                        state_.phase == SequencerPhase::kHome ||
                        (state_.phase == SequencerPhase::kApproach && state_.approach != ApproachStep::kTare);
  if (arm_step && arm == Progress::kRejected)
    return fail(GraspOutcome::kFault, GraspReason::kTrajectoryRejected);
  // A power-grasp contact stop ends the move in kDone (the stop request) - not a failure.
  if (arm_step && arm == Progress::kFailed) return fail(GraspOutcome::kFault, GraspReason::kTrajectoryFailed);

  switch (state_.phase) {
    case SequencerPhase::kPreGrasp: {
      if (in.gripper.command_id == state_.gripper.id && gripper_answered(in)) {
        if (in.gripper.outcome != GripOutcome::kReached)
          return fail(GraspOutcome::kFault, GraspReason::kGripperFault);
        state_.gripper_opened = true;
      }
      if (arm == Progress::kDone && state_.gripper_opened) enter(SequencerPhase::kApproach, tick, in);
      return;
    }
    case SequencerPhase::kApproach:
      switch (state_.approach) {
        case ApproachStep::kTare:
          if (in.collision.tare_id == state_.collision.tare_request_id && in.collision.tared) {
            state_.collision.armed = true;
            Pose goal = c.grasp;
            if (c.type == GraspType::kPower) goal.position += config_.power_overtravel_m * c.approach_dir;
            goal.position -= standoff_m() * c.approach_dir;
            request_cartesian_move(goal, config_.approach_speed_scale);
            state_.approach = ApproachStep::kMove;
          }
          return;
        case ApproachStep::kMove:
          if (in.collision.collision) {
            if (in.arm_link_disturbed) return fail(GraspOutcome::kFault, GraspReason::kTrajectoryFailed);
            if (c.type == GraspType::kPinch)
              return fail(GraspOutcome::kCollision, GraspReason::kUnexpectedContact);
            state_.contact_pose = in.trajectory.tcp_target;
            request_stop();  // power grasp: contact is the signal to stop
            state_.approach = ApproachStep::kContactStop;
            return;
          }
          if (arm == Progress::kDone) {
            state_.collision.armed = false;
            enter(config_.visual_servo_enabled ? SequencerPhase::kServo : SequencerPhase::kClose, tick, in);
          }
          return;
        case ApproachStep::kContactStop:
          if (arm == Progress::kDone) {
            state_.collision.armed = false;
            state_.collision.clear = true;
            Pose back = in.trajectory.tcp_target;
            back.position = state_.contact_pose.position - config_.power_backoff_m * c.approach_dir;
            request_cartesian_move(back, config_.approach_speed_scale);
            state_.approach = ApproachStep::kBackoff;
          }
          return;
        case ApproachStep::kBackoff:
          if (arm == Progress::kDone) {
            enter(config_.visual_servo_enabled ? SequencerPhase::kServo : SequencerPhase::kClose, tick, in);
          }
          return;
      }
      return;
    case SequencerPhase::kServo:
      if (in.refine.state == RefineState::kConverged) {
        if (state_.refine.stage == 1) {  // aligned at the standoff: now down to the grasp pose
          state_.refine.stage = 2;
          state_.refine.target_offset_m.setZero();
          return;
        }
        return enter(SequencerPhase::kClose, tick, in);
      }
      if (in.refine.state == RefineState::kFailed) {
        return fail(GraspOutcome::kFault,
                    in.refine.vision_lost ? GraspReason::kVisionLost : GraspReason::kRefineFailed);
      }
      return;
    case SequencerPhase::kClose:
      if (!gripper_answered(in)) return;
      switch (in.gripper.outcome) {
        case GripOutcome::kBlocked:
          return enter(SequencerPhase::kLift, tick, in);
        case GripOutcome::kEmpty:
        case GripOutcome::kReached:
          return fail(GraspOutcome::kEmpty, GraspReason::kNoObject);
        case GripOutcome::kTimeout:
          return fail(GraspOutcome::kTimeout, GraspReason::kGripperTimeout);
        default:
          return fail(GraspOutcome::kFault, GraspReason::kGripperFault);
      }
    case SequencerPhase::kLift:
      if (arm == Progress::kDone) enter(SequencerPhase::kVerify, tick, in);
      return;
    case SequencerPhase::kVerify:
    case SequencerPhase::kReverify:
      if (!gripper_answered(in)) return;
      if (in.gripper.outcome == GripOutcome::kStable) {
        if (state_.phase == SequencerPhase::kVerify) return enter(SequencerPhase::kHome, tick, in);
        return succeed();
      }
      if (in.gripper.outcome == GripOutcome::kLost)
        return fail(GraspOutcome::kLost, GraspReason::kObjectLost);
      return fail(GraspOutcome::kFault, GraspReason::kGripperFault);
    case SequencerPhase::kHome:
      if (arm == Progress::kDone) enter(SequencerPhase::kReverify, tick, in);
      return;
    case SequencerPhase::kIdle:
    case SequencerPhase::kDone:
      return;
  }
}

SequencerOutput GraspSequencer::output() const {
  SequencerOutput o;
  o.arm = state_.arm;
  o.gripper = state_.gripper;
  o.collision = state_.collision;
  o.refine = state_.refine;
  o.phase = state_.phase;
  o.outcome = state_.outcome;
  o.reason = state_.reason;
  o.failed_phase = state_.failed_phase;
  o.command_id = state_.command_id;
  o.rejected_id = state_.rejected_id;
  o.rejected_reason = state_.rejected_reason;
  return o;
}

}  // namespace gk::fw
