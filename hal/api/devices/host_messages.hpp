#pragma once
// Messages of the host link (host <-> firmware), as plain fixed-size values.
// The wire encoding is hal/protocol/host_link.hpp; transport is ISO-TP on the host bus.
// Units: m, rad, N, N·m, ns on the firmware clock. Orientation: unit quaternion (w, x, y, z), base frame.

#include <array>
#include <cstddef>
#include <cstdint>
#include <variant>

#include "hal/api/devices/arm.hpp"
#include "hal/api/devices/ft_sensor.hpp"
#include "hal/api/devices/hand.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

using Vec3 = std::array<double, 3>;

struct Pose {
  Vec3 position_m{};
  std::array<double, 4> orientation_wxyz{1.0, 0.0, 0.0, 0.0};
};

inline constexpr std::size_t kMaxAttractors = 32;        // per ExploreCommand
inline constexpr std::size_t kMaxContactsPerBatch = 16;  // per ContactStream

enum class GraspType : std::uint8_t {
  kParallelJaw = 0,  // two-jaw gripper, force-stop close
  kPower = 1,        // multi-finger, approach until contact, back off, close
  kPinch = 2,        // multi-finger fingertip grasp at the face
};
inline constexpr std::uint8_t kGraspTypeCount = 3;

// Phases of the grasp sequencer as reported to the host.
enum class SequencerPhase : std::uint8_t {
  kIdle = 0,
  kPreGrasp,
  kApproach,
  kServo,
  kClose,
  kLift,
  kVerify,
  kHome,
  kReverify,
  kDone,
  kExplore,
  kFault,
};
inline constexpr std::uint8_t kSequencerPhaseCount = 12;

// Outcome of the last grasp (blocked, reached, empty, lost and timeout are distinct).
enum class GraspOutcome : std::uint8_t {
  kNone = 0,   // nothing finished yet
  kStable,     // held through lift and return home
  kBlocked,    // gripper stopped on the object (closing result, before verification)
  kReached,    // gripper reached its target without contact
  kEmpty,      // closed fully: nothing between the jaws
  kLost,       // object lost after lift or after return home
  kTimeout,    // a step exceeded its timeout
  kAborted,    // stopped by an abort or a reset
  kCollision,  // unexpected contact during the approach
  kRejected,   // the command was not started (StatusReport::reason says why)
  kFault,      // safety, arm, gripper or refinement fault during the sequence
};
inline constexpr std::uint8_t kGraspOutcomeCount = 11;

// Why the last grasp failed or was rejected (StatusReport::reason; docs/firmware.md).
enum class GraspReason : std::uint8_t {
  kNone = 0,
  kInvalidCommand,  // non-finite, non-unit, or out of the gripper's range
  kOutsideWorkspace,
  kJointLimits,       // no IK solution within the joint limits
  kApproachMismatch,  // pre-grasp -> grasp is not along the approach vector
  kBusy,              // a sequence is running
  kArmNotReady,       // the arm has no valid position yet
  kSafetyNotReady,    // motion not allowed when the command arrived
  kSafetyFault,       // motion no longer allowed during the sequence
  kTrajectoryRejected,
  kTrajectoryFailed,  // stopped or failed while moving
  kGripperFault,
  kGripperTimeout,
  kStepTimeout,
  kRefineFailed,  // the visual servo failed
  kUnexpectedContact,
  kNoObject,
  kObjectLost,
  kAbortRequested,
  kVisionLost,  // servo: no fresh vision measurement within the servo's timeout
};
inline constexpr std::uint8_t kGraspReasonCount = 20;

// Which device a fault concerns.
enum class DeviceId : std::uint8_t { kFirmware = 0, kArm, kGripper, kHand, kFtSensor, kHostLink };
inline constexpr std::uint8_t kDeviceIdCount = 6;

// ---- host -> firmware ----

struct GraspCommand {
  std::uint32_t id = 0;           // chosen by the host, echoed in StatusReport
  Pose pre_grasp;                 // TCP pose before the approach
  Pose grasp;                     // TCP pose at the grasp
  Vec3 approach{0.0, 0.0, -1.0};  // unit approach direction, base frame
  double opening_m = 0.0;         // jaw opening / hand pre-shape width before closing
  double force_limit_n = 0.0;     // grip force limit
  double lift_height_m = 0.0;     // lift after closing
  GraspType type = GraspType::kParallelJaw;
};

// What an ExploreCommand asks of the hand (docs/tactile-exploration.md). Each mode carries only its own
// fields on the wire; the others are ignored.
enum class ExploreMode : std::uint8_t {
  kAttractors = 0,  // add/replace the host attractors (the centres of the largest contact-hull faces)
  kStart = 1,       // lay the initial field over `box` and start exploring (clears the previous field)
  kExecute = 2,     // execute `affordance`: approach, fingertips to targets, close until contact, lift, hold
  kStop = 3,        // stop exploring or executing; the hand holds still (zero velocity, PD on the last pose)
};
inline constexpr std::uint8_t kExploreModeCount = 4;

// The exploration box: a rough object pose and size. The firmware rejects (ExploreStatus::reason) a box
// that is empty (an edge < 1 mm), inverted (an edge < 0) or has a corner outside its workspace.
struct ExplorationBoxSpec {
  Pose pose;      // box centre and axes, base frame
  Vec3 size_m{};  // edge lengths along the box axes (the codec passes negative ones: the firmware names them)
};

// One fingertip's target of an affordance (hand finger order: 0 index, 1 middle, 2 ring, 3 thumb).
struct FingerTarget {
  Vec3 position_m{};  // contact point on the object surface, base frame
  bool used = false;  // false: the finger stays out of the grasp (its target fell off the face)
};

struct AffordanceSpec {
  std::array<FingerTarget, kHandFingers> fingers{};
  Vec3 approach{0.0, 0.0, -1.0};  // unit direction the TCP moves in on the approach, base frame
  double lift_height_m = 0.0;     // [0, 1] m: rise of the TCP after closing
};

struct ExploreCommand {
  std::uint32_t id = 0;  // chosen by the host, echoed in ExploreStatus
  ExploreMode mode = ExploreMode::kAttractors;
  ExplorationBoxSpec box;                           // kStart
  std::uint8_t count = 0;                           // kAttractors: valid entries in attractors_m
  std::array<Vec3, kMaxAttractors> attractors_m{};  // kAttractors: base frame; replace the previous ones
  AffordanceSpec affordance;                        // kExecute
};

struct VisionMeasurement {
  TimeNs capture_time_ns = 0;  // when the images were taken, firmware clock (host maps it from Status)
  Pose hand;                   // measured hand (marker) pose, camera-independent base frame
  Pose target;                 // measured target (grasp) pose, same frame
  double quality = 0.0;        // 0..1, 0 = unusable
};

struct ResetCommand {
  std::uint32_t token = 0;  // echoed nowhere; lets the host tell its resets apart in logs
};

// Sent by the host at a fixed period (100 ms) while it is connected; any authenticated command also
// counts. The firmware's host watchdog (params host.watchdog_ms) latches a fault when both stop.
struct Heartbeat {};

// ---- firmware -> host ----

struct StatusReport {
  TimeNs time_ns = 0;            // firmware time when sent
  std::uint32_t command_id = 0;  // id of the current/last GraspCommand
  SequencerPhase phase = SequencerPhase::kIdle;
  GraspOutcome outcome = GraspOutcome::kNone;
  std::uint16_t active_faults = 0;          // latched faults (0: none)
  std::uint16_t first_fault_code = 0;       // fault_code.hpp packing of the first latched fault (0: none)
  GraspReason reason = GraspReason::kNone;  // why the last grasp failed or was rejected
  double lift_height_m = 0.0;               // current TCP height above the grasp pose
  // Host-link authentication state (hal/protocol/host_link_auth.hpp).
  std::uint32_t session = 0;           // this boot's session: hosts authenticate their commands under it
  std::uint32_t host_counter = 0;      // last accepted host counter: a host continues above it
  std::uint16_t rejected_bad_mac = 0;  // host messages refused since boot, saturating: MAC wrong
  std::uint16_t rejected_stale_counter = 0;  // counter <= last accepted
  std::uint16_t rejected_wrong_session = 0;  // authenticated under another session
};

struct Telemetry {
  TimeNs time_ns = 0;
  ArmJoints arm_position_rad{};
  double gripper_opening_m = 0.0;
  double gripper_force_n = 0.0;
  Wrench wrench;
};

// Phase of the hand's explorer (ExploreStatus).
enum class ExplorePhase : std::uint8_t {
  kIdle = 0,              // nothing started (or stopped): hand holds still
  kExploring,             // field descent
  kSmallReconfiguration,  // attractors inverted for a while (escape from a structural minimum)
  kLargeReconfiguration,  // returning to the initial configuration
  kExhausted,             // no attractor left: waiting for host attractors
  kApproach,              // execute: TCP and fingertips to the pre-shape before the targets
  kClose,                 // execute: assigned fingertips move onto their targets until all touch
  kLift,                  // execute: arm lifts
  kHold,                  // execute: lifted, holding
};
inline constexpr std::uint8_t kExplorePhaseCount = 9;

enum class ExploreOutcome : std::uint8_t {
  kNone = 0,  // nothing finished
  kHeld,      // execute: every assigned fingertip in contact through the lift and the hold time
  kLost,      // execute: an assigned fingertip lost contact during the lift or hold
  kFailed,    // execute: a step timed out or a fault stopped it (reason says which)
  kRejected,  // the command was not started (reason says why)
  kStopped,   // a Stop command or a host Reset ended it
};
inline constexpr std::uint8_t kExploreOutcomeCount = 6;

enum class ExploreReason : std::uint8_t {
  kNone = 0,
  kBoxNonFinite,
  kBoxBadOrientation,
  kBoxEmpty,                // an edge shorter than 1 mm
  kBoxInverted,             // an edge of negative length
  kBoxOutsideWorkspace,     // a corner outside the explore workspace (params explore.workspace_*)
  kHandNotReady,            // hand stale, servo off, or safety does not allow motion
  kNoFieldStarted,          // attractors before any Start
  kNoFingerAssigned,        // execute with no used finger
  kTargetOutsideWorkspace,  // an execute target outside the workspace
  kApproachTimeout,
  kCloseTimeout,       // not every assigned fingertip touched within the close timeout
  kLiftFailed,         // the arm could not lift (no arm, arm not operational, or the move failed)
  kSafetyStop,         // the safety supervisor stopped motion
  kInvalidInput,       // non-finite hand feedback or affordance
  kTargetUnreachable,  // execute: the thumb or every other used finger cannot reach its target
};
inline constexpr std::uint8_t kExploreReasonCount = 16;

// The explorer's state, sent by the hand module at explore.status_period_ms and on every change of
// phase, outcome or reason.
struct ExploreStatus {
  TimeNs time_ns = 0;
  std::uint32_t command_id = 0;  // id of the last ExploreCommand acted on (or rejected)
  ExplorePhase phase = ExplorePhase::kIdle;
  ExploreOutcome outcome = ExploreOutcome::kNone;
  ExploreReason reason = ExploreReason::kNone;
  std::uint32_t contacts = 0;                // contacts inserted into the field since the last Start
  std::uint32_t contacts_sent = 0;           // contacts streamed (ContactStream) since configure
  std::uint32_t contacts_dropped = 0;        // contacts dropped (stream overflow) since configure
  std::uint16_t small_reconfigurations = 0;  // since the last Start
  std::uint16_t large_reconfigurations = 0;
  std::uint16_t attractors = 0;         // attractors in the field now
  std::uint8_t fingers_in_contact = 0;  // bit f: fingertip f touches now
  double lift_height_m = 0.0;           // TCP rise since the start of the lift (execute)
};

struct Contact {
  Vec3 position_m{};  // contact point, base frame
  Vec3 normal{};      // outward surface normal estimate (unit)
  double normal_force_n = 0.0;
  std::uint8_t fingertip = 0;  // 0..kHandFingers-1
  TimeNs time_ns = 0;
};

struct ContactStream {
  std::uint8_t count = 0;
  std::array<Contact, kMaxContactsPerBatch> contacts{};
};

struct FaultReport {
  std::uint16_t code = 0;  // FaultCode and index, packed as in fault_code.hpp (docs/firmware.md)
  DeviceId device = DeviceId::kFirmware;
  std::uint8_t detail = 0;         // node / finger / unit index
  std::uint16_t device_error = 0;  // device's own error code (EMCY, SMP), 0 when none
  TimeNs time_ns = 0;
};

using HostCommand = std::variant<GraspCommand, ExploreCommand, VisionMeasurement, ResetCommand, Heartbeat>;
using FirmwareReport = std::variant<StatusReport, Telemetry, ContactStream, FaultReport, ExploreStatus>;

}  // namespace gk::hal
