#include "firmware/runtime/servo_module.hpp"

#include <cmath>

#include "firmware/runtime/conversions.hpp"

namespace gk::fw {

JointVec twist_to_joint_velocity(const Mat6& j, const Vec6& twist, double damping) {
  const Mat6 a = j * j.transpose() + damping * damping * Mat6::Identity();
  const Vec6 y = a.ldlt().solve(twist);
  JointVec qd = j.transpose() * y;
  if (!qd.allFinite()) qd.setZero();
  return qd;
}

RefineFeedback refine_feedback(const VisualServoOutput& s) {
  RefineFeedback f;
  switch (s.state) {
    case ServoState::kIdle:
      f.state = RefineState::kIdle;
      break;
    case ServoState::kRunning:
      f.state = RefineState::kRunning;
      break;
    case ServoState::kHolding:
      f.state = RefineState::kHolding;
      break;
    case ServoState::kConverged:
      f.state = RefineState::kConverged;
      break;
    case ServoState::kFault:
      f.state = RefineState::kFailed;
      break;
  }
  f.vision_lost = s.state == ServoState::kFault && s.fault == ServoFault::kVisionTimeout;
  return f;
}

Status ServoModule::configure(const ServoModuleConfig& config, Topics& topics) {
  if (!(config.jacobian_damping > 0.0) || !std::isfinite(config.jacobian_damping)) return Status::kInvalid;
  VisualServo servo;
  if (servo.configure(config.servo) != Status::kOk) return Status::kInvalid;
  config_ = config;
  servo_ = servo;
  kinematics_ = ArmKinematics(config.kinematics);
  topics_ = &topics;
  vision_sub_.bind(topics.vision);
  refining_ = false;
  starts_ = 0;
  return Status::kOk;
}

void ServoModule::run(const Tick& tick) {
  const SequencerOutput& seq = topics_->sequencer.latest();
  const TrajectoryOutput& traj = topics_->trajectory.latest();
  const bool refine = config_.enabled && seq.refine.active && traj.valid;

  bool restarted = false;
  if (refine && (!refining_ || seq.refine.stage != stage_)) {
    servo_.start(tick.now_ns);
    restarted = true;  // a new refinement, or its next stage (another target)
    stage_ = seq.refine.stage;
    ++starts_;
  } else if (!refine && refining_) {
    servo_.stop();
    ArmStream off;
    off.stamp_ns = tick.now_ns;
    topics_->arm_stream.publish(off, tick.now_ns);
  }
  refining_ = refine;

  VisualServoInput in;
  hal::VisionMeasurement v;
  // On a (re)start the latest measurement is offered again: the servo takes it when still recent enough.
  if (vision_sub_.update(v) || (restarted && vision_sub_.copy(v))) {
    in.has_measurement = true;
    in.measurement.capture_time_ns = v.capture_time_ns;
    in.measurement.hand = to_pose(v.hand);
    in.measurement.target = to_pose(v.target);
    in.measurement.target.position += seq.refine.target_offset_m;
    in.measurement.quality = v.quality;
  }
  in.tcp_nominal = traj.tcp_target;
  const VisualServoOutput& out = servo_.step(tick, in);
  topics_->servo.publish(out, tick.now_ns);
  if (!refining_) return;

  ArmStream stream;
  stream.stamp_ns = tick.now_ns;
  stream.active = out.state != ServoState::kFault && out.state != ServoState::kIdle;
  if (stream.active) {
    Vec6 twist;
    twist << out.linear_m_s, out.angular_rad_s;
    stream.qd_rad_s =
        twist_to_joint_velocity(kinematics_.jacobian(traj.q_target), twist, config_.jacobian_damping);
  }
  topics_->arm_stream.publish(stream, tick.now_ns);
}

}  // namespace gk::fw
