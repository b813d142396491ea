#pragma once
// The latest-value topics modules exchange inside the firmware. One instance lives in the Firmware;
// modules get references at configure. Devices are not topics: modules read and command them through
// their hal/api interfaces.

#include <cstdint>

#include "firmware/control/collision_detector.hpp"
#include "firmware/control/force_stop.hpp"
#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/control/safety_supervisor.hpp"
#include "firmware/control/trajectory.hpp"
#include "firmware/control/visual_servo.hpp"
#include "firmware/runtime/topic.hpp"
#include "hal/api/devices/host_messages.hpp"

namespace gk::fw {

// A grasp command from the host, with the firmware's own id for the sequencer.
struct HostGrasp {
  GraspCommand command{};     // command.id: firmware id (1, 2, ...)
  std::uint32_t host_id = 0;  // the id the host chose, echoed in StatusReport
};

// A reset request from the host (or a test); `id` increments per request.
struct ResetRequest {
  std::uint32_t id = 0;
  std::uint32_t token = 0;
};

// The end of an affordance execution (HandModule), for the safety module's failure attribution.
struct ExecutionEnd {
  std::uint32_t command_id = 0;  // the ExploreCommand executed
  hal::ExploreOutcome outcome = hal::ExploreOutcome::kNone;
  hal::ExploreReason reason = hal::ExploreReason::kNone;
  // The link disturbed during the execution (feedback gap or stale feedback): kExternalGraspArm,
  // kExternalGraspHand (firmware/runtime/fault_codes.hpp), or 0.
  std::uint8_t disturbed_link = 0;
};

struct Topics {
  Topic<SafetyOutput> safety;            // SafetyModule, 1 kHz
  Topic<SequencerOutput> sequencer;      // SequencerModule, arm rate
  Topic<TrajectoryOutput> trajectory;    // ArmModule, arm rate
  Topic<ArmStream> arm_stream;           // the one streaming planner (servo, exploration), arm rate, before
                                         // ArmModule; ArmModule follows it while no move request runs
  Topic<ForceStopOutput> gripper;        // GripperModule, gripper rate
  Topic<CollisionOutput> collision;      // CollisionModule, F/T rate
  Topic<HostGrasp> grasp_command;        // HostCommandModule, on arrival
  Topic<ResetRequest> reset;             // HostCommandModule, on arrival
  Topic<hal::ExploreCommand> explore;    // HostCommandModule -> HandModule
  Topic<ExecutionEnd> execution_end;     // HandModule, when an affordance execution ends
  Topic<hal::VisionMeasurement> vision;  // HostCommandModule, on arrival; read by ServoModule
  Topic<VisualServoOutput> servo;        // ServoModule, arm rate (the sequencer's refine feedback)
};

}  // namespace gk::fw
