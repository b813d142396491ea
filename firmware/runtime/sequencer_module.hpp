#pragma once
// Module shell of the grasp sequencer (firmware/control/grasp_sequencer.hpp): feeds it the latest host
// GraspCommand, the safety verdict, the trajectory / force-stop / collision outputs and the visual servo's
// state (Topics::servo, as RefineFeedback), and publishes its
// requests for those modules. A host Reset aborts a running sequence (abort for one run).
// Arm link: a gap of more than arm_gap in the arm's complete feedback sets (lost TPDOs) marks the link
// disturbed for arm_disturbed_window after it ends (SequencerInput::arm_link_disturbed).
// Rate: the arm rate group, before the ArmModule. Real-time safe (the tick a command arrives runs the
// sequencer's bounded validation IK).

#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/servo_module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/devices/arm.hpp"

namespace gk::fw {

class SequencerModule final : public Module {
 public:
  Status configure(const SequencerConfig& config, Topics& topics, const hal::Arm& arm, DurationNs arm_gap_ns,
                   DurationNs arm_disturbed_window_ns = ms(300)) {
    const Status s = sequencer_.configure(config);
    if (s != Status::kOk) return s;
    if (arm_gap_ns <= 0 || arm_disturbed_window_ns < 0) return Status::kInvalid;
    topics_ = &topics;
    arm_ = &arm;
    arm_gap_ns_ = arm_gap_ns;
    arm_disturbed_window_ns_ = arm_disturbed_window_ns;
    reset_sub_.bind(topics.reset);
    return Status::kOk;
  }
  const char* name() const override { return "sequencer"; }
  void run(const Tick& tick) override {
    SequencerInput in;
    in.command = topics_->grasp_command.latest().command;
    ResetRequest r;
    in.abort = reset_sub_.update(r);
    in.safety_allow_motion = topics_->safety.latest().allow_motion;
    in.trajectory = topics_->trajectory.latest();
    in.gripper = topics_->gripper.latest();
    in.collision = topics_->collision.latest();
    in.refine = refine_feedback(topics_->servo.latest());
    const TimeNs last = arm_->feedback().last_update_ns;
    if (last != 0 && tick.now_ns - last > arm_gap_ns_)
      disturbed_until_ns_ = tick.now_ns + arm_disturbed_window_ns_;
    in.arm_link_disturbed = tick.now_ns < disturbed_until_ns_;
    topics_->sequencer.publish(sequencer_.step(tick, in), tick.now_ns);
  }
  const GraspSequencer& sequencer() const { return sequencer_; }

 private:
  GraspSequencer sequencer_;
  Topics* topics_ = nullptr;
  const hal::Arm* arm_ = nullptr;
  DurationNs arm_gap_ns_ = ms(10);
  DurationNs arm_disturbed_window_ns_ = ms(300);
  TimeNs disturbed_until_ns_ = 0;
  Subscription<ResetRequest> reset_sub_;
};

}  // namespace gk::fw
