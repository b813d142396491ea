#pragma once
// Conversions between hal/api value types (std::array, plain structs) and firmware/control's fixed-size
// Eigen types, plus the sequencer/host enum mappings. Header-only, allocation-free, real-time safe.

#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/control/math_types.hpp"
#include "hal/api/devices/arm.hpp"
#include "hal/api/devices/host_messages.hpp"

namespace gk::fw {

inline JointVec to_joint_vec(const hal::ArmJoints& q) {
  JointVec v;
  for (int j = 0; j < kNumJoints; ++j) v(j) = q[static_cast<std::size_t>(j)];
  return v;
}
inline hal::ArmJoints to_arm_joints(const JointVec& v) {
  hal::ArmJoints q{};
  for (int j = 0; j < kNumJoints; ++j) q[static_cast<std::size_t>(j)] = v(j);
  return q;
}
inline Vec3 to_vec3(const hal::Vec3& v) {
  return Vec3(v[0], v[1], v[2]);
}
inline Pose to_pose(const hal::Pose& p) {
  Pose out;
  out.position = to_vec3(p.position_m);
  out.orientation =
      Quat(p.orientation_wxyz[0], p.orientation_wxyz[1], p.orientation_wxyz[2], p.orientation_wxyz[3]);
  return out;
}

inline GraspType to_grasp_type(hal::GraspType t) {
  return t == hal::GraspType::kPower ? GraspType::kPower : GraspType::kPinch;  // parallel jaw: a pinch
}

inline hal::SequencerPhase to_wire(SequencerPhase p) {
  switch (p) {
    case SequencerPhase::kIdle:
      return hal::SequencerPhase::kIdle;
    case SequencerPhase::kPreGrasp:
      return hal::SequencerPhase::kPreGrasp;
    case SequencerPhase::kApproach:
      return hal::SequencerPhase::kApproach;
    case SequencerPhase::kRefine:
      return hal::SequencerPhase::kServo;
    case SequencerPhase::kClose:
      return hal::SequencerPhase::kClose;
    case SequencerPhase::kLift:
      return hal::SequencerPhase::kLift;
    case SequencerPhase::kVerify:
      return hal::SequencerPhase::kVerify;
    case SequencerPhase::kHome:
      return hal::SequencerPhase::kHome;
    case SequencerPhase::kReverify:
      return hal::SequencerPhase::kReverify;
    case SequencerPhase::kDone:
      return hal::SequencerPhase::kDone;
  }
  return hal::SequencerPhase::kIdle;
}

inline hal::GraspOutcome to_wire(GraspOutcome o) {
  switch (o) {
    case GraspOutcome::kNone:
    case GraspOutcome::kRunning:
      return hal::GraspOutcome::kNone;
    case GraspOutcome::kSuccess:
      return hal::GraspOutcome::kStable;
    case GraspOutcome::kEmpty:
      return hal::GraspOutcome::kEmpty;
    case GraspOutcome::kLost:
      return hal::GraspOutcome::kLost;
    case GraspOutcome::kTimeout:
      return hal::GraspOutcome::kTimeout;
    case GraspOutcome::kCollision:
      return hal::GraspOutcome::kCollision;
    case GraspOutcome::kFault:
      return hal::GraspOutcome::kFault;
    case GraspOutcome::kRejected:
      return hal::GraspOutcome::kRejected;
    case GraspOutcome::kAborted:
      return hal::GraspOutcome::kAborted;
  }
  return hal::GraspOutcome::kNone;
}

}  // namespace gk::fw
