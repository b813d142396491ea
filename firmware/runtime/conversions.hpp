#pragma once
// Conversions between hal/api value types (std::array, plain structs) and firmware/control's fixed-size
// Eigen types, plus the explicit mappings from the sequencer's enums to the wire vocabulary of
// hal/api/devices/host_messages.hpp (each switch names every enumerator: -Wswitch fails the build when one
// is added without a mapping; tests/unit/firmware/runtime pins the wire values). Header-only,
// allocation-free, real-time safe.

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
  switch (t) {
    case hal::GraspType::kParallelJaw:  // a parallel gripper closes like a pinch
    case hal::GraspType::kPinch:
      return GraspType::kPinch;
    case hal::GraspType::kPower:
      return GraspType::kPower;
  }
  return GraspType::kPinch;
}

inline hal::SequencerPhase to_wire(SequencerPhase p) {
  switch (p) {
    case SequencerPhase::kIdle:
      return hal::SequencerPhase::kIdle;
    case SequencerPhase::kPreGrasp:
      return hal::SequencerPhase::kPreGrasp;
    case SequencerPhase::kApproach:
      return hal::SequencerPhase::kApproach;
    case SequencerPhase::kServo:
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
    case GraspOutcome::kStable:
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

static_assert(kGraspReasonCount == hal::kGraspReasonCount);
inline hal::GraspReason to_wire(GraspReason r) {
  switch (r) {
    case GraspReason::kNone:
      return hal::GraspReason::kNone;
    case GraspReason::kInvalidCommand:
      return hal::GraspReason::kInvalidCommand;
    case GraspReason::kOutsideWorkspace:
      return hal::GraspReason::kOutsideWorkspace;
    case GraspReason::kJointLimits:
      return hal::GraspReason::kJointLimits;
    case GraspReason::kApproachMismatch:
      return hal::GraspReason::kApproachMismatch;
    case GraspReason::kBusy:
      return hal::GraspReason::kBusy;
    case GraspReason::kArmNotReady:
      return hal::GraspReason::kArmNotReady;
    case GraspReason::kSafetyNotReady:
      return hal::GraspReason::kSafetyNotReady;
    case GraspReason::kSafetyFault:
      return hal::GraspReason::kSafetyFault;
    case GraspReason::kTrajectoryRejected:
      return hal::GraspReason::kTrajectoryRejected;
    case GraspReason::kTrajectoryFailed:
      return hal::GraspReason::kTrajectoryFailed;
    case GraspReason::kGripperFault:
      return hal::GraspReason::kGripperFault;
    case GraspReason::kGripperTimeout:
      return hal::GraspReason::kGripperTimeout;
    case GraspReason::kStepTimeout:
      return hal::GraspReason::kStepTimeout;
    case GraspReason::kRefineFailed:
      return hal::GraspReason::kRefineFailed;
    case GraspReason::kUnexpectedContact:
      return hal::GraspReason::kUnexpectedContact;
    case GraspReason::kNoObject:
      return hal::GraspReason::kNoObject;
    case GraspReason::kObjectLost:
      return hal::GraspReason::kObjectLost;
    case GraspReason::kAbortRequested:
      return hal::GraspReason::kAbortRequested;
    case GraspReason::kVisionLost:
      return hal::GraspReason::kVisionLost;
  }
  return hal::GraspReason::kNone;
}

}  // namespace gk::fw
