#pragma once
// Module shell of the visual servo (firmware/control/visual_servo.hpp): while the grasp sequencer is in its
// refine phase (SequencerOutput::refine.active) and the servo is enabled, it runs the PBVS law on the host's
// VisionMeasurements (Topics::vision) and streams the commanded TCP twist to the arm as joint velocities
// (Topics::arm_stream), converted with the nominal Jacobian at the trajectory's joint target by damped least
// squares: qd = J^T (J J^T + d^2 I)^-1 [v; w].
//  - Refine starts, or its stage changes: VisualServo::start(now). The stage's target offset
//    (SequencerOutput::refine.target_offset_m, base frame) is added to every measured target position.
//    Refine ends (converged and closing, failed, aborted): stop().
//  - Stream: published only while refining (active unless the servo faulted; zero velocity while it holds
//    on stale vision), plus one inactive publish when refining ends; otherwise the topic is left to other
//    streaming planners (one owner at a time).
//  - Topics::servo: the servo's output every run (the sequencer reads it as its RefineFeedback).
// Rate: the arm rate group, after the sequencer and before the ArmModule. Real-time safe: O(1), fixed-size
// Eigen (one 6x6 Jacobian and LDLT solve per tick), no heap.

#include <cstdint>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/control/visual_servo.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/base/param_defaults.hpp"

namespace gk::fw {

struct ServoModuleConfig {
  bool enabled = param_defaults::servo::enabled;
  VisualServoConfig servo{};
  ArmKinematicsConfig kinematics = ArmKinematicsConfig::ur5();        // the firmware's nominal model
  double jacobian_damping = param_defaults::servo::jacobian_damping;  // d, > 0
};

// Damped least squares: qd = J^T (J J^T + d^2 I)^-1 twist (twist = [linear m/s; angular rad/s], base frame).
JointVec twist_to_joint_velocity(const Mat6& jacobian, const Vec6& twist, double damping);

// The sequencer's view of the servo: running/holding/converged, or failed (vision_lost for a vision timeout).
RefineFeedback refine_feedback(const VisualServoOutput& servo);

class ServoModule final : public Module {
 public:
  // kInvalid for a servo config VisualServo refuses, non-positive damping or bad kinematics.
  Status configure(const ServoModuleConfig& config, Topics& topics);
  const char* name() const override { return "servo"; }
  void run(const Tick& tick) override;

  const VisualServo& servo() const { return servo_; }
  std::uint32_t starts() const { return starts_; }

 private:
  ServoModuleConfig config_{};
  VisualServo servo_;
  ArmKinematics kinematics_;
  Topics* topics_ = nullptr;
  Subscription<hal::VisionMeasurement> vision_sub_;
  bool refining_ = false;
  std::uint8_t stage_ = 0;
  std::uint32_t starts_ = 0;
};

}  // namespace gk::fw
