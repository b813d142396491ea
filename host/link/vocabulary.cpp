#include "host/link/vocabulary.hpp"

namespace gk::host::link {

const char* to_string(hal::GraspType v) {
  switch (v) {
    case hal::GraspType::kParallelJaw:
      return "parallel-jaw";
    case hal::GraspType::kPower:
      return "power";
    case hal::GraspType::kPinch:
      return "pinch";
  }
  return "unknown";
}

const char* to_string(hal::GraspReason v) {
  switch (v) {
    case hal::GraspReason::kNone:
      return "none";
    case hal::GraspReason::kInvalidCommand:
      return "invalid-command";
    case hal::GraspReason::kOutsideWorkspace:
      return "outside-workspace";
    case hal::GraspReason::kJointLimits:
      return "joint-limits";
    case hal::GraspReason::kApproachMismatch:
      return "approach-mismatch";
    case hal::GraspReason::kBusy:
      return "busy";
    case hal::GraspReason::kArmNotReady:
      return "arm-not-ready";
    case hal::GraspReason::kSafetyNotReady:
      return "safety-not-ready";
    case hal::GraspReason::kSafetyFault:
      return "safety-fault";
    case hal::GraspReason::kTrajectoryRejected:
      return "trajectory-rejected";
    case hal::GraspReason::kTrajectoryFailed:
      return "trajectory-failed";
    case hal::GraspReason::kGripperFault:
      return "gripper-fault";
    case hal::GraspReason::kGripperTimeout:
      return "gripper-timeout";
    case hal::GraspReason::kStepTimeout:
      return "step-timeout";
    case hal::GraspReason::kRefineFailed:
      return "refine-failed";
    case hal::GraspReason::kUnexpectedContact:
      return "unexpected-contact";
    case hal::GraspReason::kNoObject:
      return "no-object";
    case hal::GraspReason::kObjectLost:
      return "object-lost";
    case hal::GraspReason::kAbortRequested:
      return "abort-requested";
    case hal::GraspReason::kVisionLost:
      return "vision-lost";
  }
  return "unknown";
}

const char* to_string(hal::FaultCode v) {
  switch (v) {
    case hal::FaultCode::kNone:
      return "none";
    case hal::FaultCode::kDeviceStale:
      return "device-stale";
    case hal::FaultCode::kJointPosition:
      return "joint-position";
    case hal::FaultCode::kJointVelocity:
      return "joint-velocity";
    case hal::FaultCode::kJointTorque:
      return "joint-torque";
    case hal::FaultCode::kFtCollision:
      return "ft-collision";
    case hal::FaultCode::kHostWatchdog:
      return "host-watchdog";
    case hal::FaultCode::kEStop:
      return "e-stop";
    case hal::FaultCode::kBusPassive:
      return "bus-passive";
    case hal::FaultCode::kBusOff:
      return "bus-off";
    case hal::FaultCode::kInvalidInput:
      return "invalid-input";
    case hal::FaultCode::kStopTimeout:
      return "stop-timeout";
    case hal::FaultCode::kExternal:
      return "external";
  }
  return "unknown";
}

const char* fault_name(std::uint16_t code) {
  const std::uint8_t byte = hal::fault_code_byte(code);
  return byte < hal::kFaultCodeCount ? to_string(static_cast<hal::FaultCode>(byte)) : "unknown";
}

const char* to_string(hal::ExplorePhase p) {
  switch (p) {
    case hal::ExplorePhase::kIdle:
      return "idle";
    case hal::ExplorePhase::kExploring:
      return "exploring";
    case hal::ExplorePhase::kSmallReconfiguration:
      return "small-reconfiguration";
    case hal::ExplorePhase::kLargeReconfiguration:
      return "large-reconfiguration";
    case hal::ExplorePhase::kExhausted:
      return "exhausted";
    case hal::ExplorePhase::kApproach:
      return "approach";
    case hal::ExplorePhase::kClose:
      return "close";
    case hal::ExplorePhase::kLift:
      return "lift";
    case hal::ExplorePhase::kHold:
      return "hold";
  }
  return "unknown";
}

const char* to_string(hal::ExploreOutcome o) {
  switch (o) {
    case hal::ExploreOutcome::kNone:
      return "none";
    case hal::ExploreOutcome::kHeld:
      return "held";
    case hal::ExploreOutcome::kLost:
      return "lost";
    case hal::ExploreOutcome::kFailed:
      return "failed";
    case hal::ExploreOutcome::kRejected:
      return "rejected";
    case hal::ExploreOutcome::kStopped:
      return "stopped";
  }
  return "unknown";
}

const char* to_string(hal::ExploreReason r) {
  switch (r) {
    case hal::ExploreReason::kNone:
      return "none";
    case hal::ExploreReason::kBoxNonFinite:
      return "box-non-finite";
    case hal::ExploreReason::kBoxBadOrientation:
      return "box-bad-orientation";
    case hal::ExploreReason::kBoxEmpty:
      return "box-empty";
    case hal::ExploreReason::kBoxInverted:
      return "box-inverted";
    case hal::ExploreReason::kBoxOutsideWorkspace:
      return "box-outside-workspace";
    case hal::ExploreReason::kHandNotReady:
      return "hand-not-ready";
    case hal::ExploreReason::kNoFieldStarted:
      return "no-field-started";
    case hal::ExploreReason::kNoFingerAssigned:
      return "no-finger-assigned";
    case hal::ExploreReason::kTargetOutsideWorkspace:
      return "target-outside-workspace";
    case hal::ExploreReason::kApproachTimeout:
      return "approach-timeout";
    case hal::ExploreReason::kCloseTimeout:
      return "close-timeout";
    case hal::ExploreReason::kLiftFailed:
      return "lift-failed";
    case hal::ExploreReason::kSafetyStop:
      return "safety-stop";
    case hal::ExploreReason::kInvalidInput:
      return "invalid-input";
    case hal::ExploreReason::kTargetUnreachable:
      return "target-unreachable";
  }
  return "unknown";
}

const char* to_string(hal::GraspOutcome o) {
  switch (o) {
    case hal::GraspOutcome::kNone:
      return "none";
    case hal::GraspOutcome::kStable:
      return "stable";
    case hal::GraspOutcome::kBlocked:
      return "blocked";
    case hal::GraspOutcome::kReached:
      return "reached";
    case hal::GraspOutcome::kEmpty:
      return "empty";
    case hal::GraspOutcome::kLost:
      return "lost";
    case hal::GraspOutcome::kTimeout:
      return "timeout";
    case hal::GraspOutcome::kAborted:
      return "aborted";
    case hal::GraspOutcome::kCollision:
      return "collision";
    case hal::GraspOutcome::kRejected:
      return "rejected";
    case hal::GraspOutcome::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(hal::SequencerPhase p) {
  switch (p) {
    case hal::SequencerPhase::kIdle:
      return "idle";
    case hal::SequencerPhase::kPreGrasp:
      return "pre-grasp";
    case hal::SequencerPhase::kApproach:
      return "approach";
    case hal::SequencerPhase::kServo:
      return "servo";
    case hal::SequencerPhase::kClose:
      return "close";
    case hal::SequencerPhase::kLift:
      return "lift";
    case hal::SequencerPhase::kVerify:
      return "verify";
    case hal::SequencerPhase::kHome:
      return "home";
    case hal::SequencerPhase::kReverify:
      return "reverify";
    case hal::SequencerPhase::kDone:
      return "done";
    case hal::SequencerPhase::kExplore:
      return "explore";
    case hal::SequencerPhase::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(hal::DeviceId d) {
  switch (d) {
    case hal::DeviceId::kFirmware:
      return "firmware";
    case hal::DeviceId::kArm:
      return "arm";
    case hal::DeviceId::kGripper:
      return "gripper";
    case hal::DeviceId::kHand:
      return "hand";
    case hal::DeviceId::kFtSensor:
      return "ft";
    case hal::DeviceId::kHostLink:
      return "host-link";
  }
  return "unknown";
}

bool is_final(hal::GraspOutcome o) {
  return o != hal::GraspOutcome::kNone && o != hal::GraspOutcome::kBlocked &&
         o != hal::GraspOutcome::kReached;
}

}  // namespace gk::host::link
