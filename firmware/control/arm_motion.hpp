#pragma once
// The arm-motion request a planner (the grasp sequencer, a host command, the visual servo) hands to the
// trajectory generator, and the generator's report about it. Plain, trivially copyable structs.
//
// Request protocol: a request is identified by `id`. The generator acts on a request once, on the first tick
// it sees a new non-zero id; repeating the same struct every tick is harmless. The generator reports the last
// id it acted on and that request's state; terminal states (kDone, kStopped, kFailed) mean the arm is at
// rest. There is one report: a request refused while another runs (kRejected, kWouldBlock) replaces the
// report of the running one, so one planner at a time should own the arm (the sequencer, or the visual servo
// while refining). Units: rad, m, unit quaternion (base frame).

#include <cstdint>

#include "firmware/control/math_types.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

enum class ArmMotionKind : std::uint8_t {
  kNone = 0,
  kJointMove,      // straight line in joint space to joint_goal
  kCartesianMove,  // straight line of the TCP to pose_goal (linear position, slerp orientation)
  kStop,           // controlled stop along the current path, then hold
};

struct ArmMotionRequest {
  std::uint32_t id = 0;  // 0 = no request
  ArmMotionKind kind = ArmMotionKind::kNone;
  JointVec joint_goal = JointVec::Zero();
  Pose pose_goal{};
  double speed_scale = 1.0;  // (0, 1]: scales the speed and acceleration limits of this move
};

enum class RequestState : std::uint8_t {
  kNone = 0,  // nothing acted on yet
  kActive,    // moving (or stopping for a kStop request)
  kDone,      // reached the goal (or, for kStop, at rest)
  kRejected,  // not started; request_status says why
  kStopped,   // interrupted by a stop (request or safety) and now at rest
  kFailed,    // aborted while moving (IK lost track or joint speed exceeded); controlled stop performed
};

const char* to_string(RequestState s);

// A streamed joint-velocity command (the visual servo, hand exploration): published every tick of the arm
// rate group by the one planner that owns the arm while it streams. The generator follows it only while it
// holds (no request-based move running), it is `active`, and fresh: 0 <= now - stamp_ns <= 2 arm periods.
// Units: rad/s; stamp_ns from the publisher's Tick (now_ns of the tick it was computed in).
struct ArmStream {
  bool active = false;
  JointVec qd_rad_s = JointVec::Zero();
  TimeNs stamp_ns = 0;
};

}  // namespace gk::fw
