#include "firmware/runtime/gripper_module.hpp"

namespace gk::fw {

Status GripperModule::configure(const ForceStopConfig& config, hal::Gripper& gripper, Topics& topics,
                                bool auto_reference) {
  const Status s = force_stop_.configure(config);
  if (s != Status::kOk) return s;
  gripper_ = &gripper;
  topics_ = &topics;
  auto_reference_ = auto_reference;
  return Status::kOk;
}

Status GripperModule::apply(const GripperIntent& intent) {
  const ForceStopConfig& c = force_stop_.config();
  switch (intent.kind) {
    case GripperIntentKind::kMoveGrip:
      return gripper_->move_grip(intent.force_limit_n);
    case GripperIntentKind::kOpen: {
      const double width =
          intent.width_m < 0.0 ? 0.0 : (intent.width_m > c.stroke_m ? c.stroke_m : intent.width_m);
      const double speed = intent.speed_m_s > 0.0 && intent.speed_m_s <= c.speed_max_m_s
                               ? intent.speed_m_s
                               : c.opening_speed_m_s;
      return gripper_->move_pos(width, speed);
    }
    case GripperIntentKind::kStop:
      return gripper_->stop();
    case GripperIntentKind::kHold:
    case GripperIntentKind::kNone:
      return Status::kOk;
  }
  return Status::kOk;
}

void GripperModule::run(const Tick& tick) {
  const hal::GripperFeedback& fb = gripper_->feedback();
  const bool operational = gripper_->health().state == hal::DeviceState::kOperational;
  if (fb.referenced) {
    reference_requested_ = false;
    was_referenced_ = true;
  }
  // The first reference at bring-up; a module that lost its reference (rebooted) again only once the
  // supervisor allows motion, i.e. after the reset that cleared the reboot fault.
  const bool may_reference = !was_referenced_ || topics_->safety.latest().allow_motion;
  if (auto_reference_ && !reference_requested_ && operational && !fb.referenced && may_reference) {
    if (gripper_->reference() == Status::kOk) {
      reference_requested_ = true;
      ++references_sent_;
    }
  }

  ForceStopInput in;
  in.command = topics_->sequencer.latest().gripper;
  in.opening_m = fb.opening_m;
  in.velocity_m_s = fb.velocity_m_s;
  in.force_n = fb.force_n;
  in.blocked_impulse = fb.blocked_events != blocked_events_;
  in.reached_impulse = fb.reached_events != reached_events_;
  blocked_events_ = fb.blocked_events;
  reached_events_ = fb.reached_events;
  in.valid = operational && fb.referenced && !fb.stale && fb.last_update_ns != 0;
  const ForceStopOutput out = force_stop_.step(tick, in);

  if (out.intent.seq != applied_seq_) {
    if (apply(out.intent) == Status::kOk) {
      applied_seq_ = out.intent.seq;
      ++commands_sent_;
    } else {
      ++commands_refused_;  // retried next run
    }
  }
  topics_->gripper.publish(out, tick.now_ns);
}

}  // namespace gk::fw
