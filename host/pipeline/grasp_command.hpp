#pragma once
// The one conversion from a planned grasp (host/grasp) to the GraspCommand a host sends to the firmware
// over the host link (hal/api/devices/host_messages.hpp). Everything that turns a hypothesis into wire
// numbers goes through here; gripkit demo and its tests use nothing else.
//
// Conventions (pinned by tests/unit/host/pipeline): host/grasp hypotheses are TCP poses in the world
// (cloud) frame, origin between the pad centres; the wire poses and approach are host/link/wire_pose.hpp's
// (the flange in the arm base frame, w >= 0). The PG70 on the flange has its jaw axis along flange y and its
// tool axis along flange z, so the plant's jaws close along the hypothesis' closing direction.
//  * type: kParallelJaw for both host grasp types. The firmware's kPower is the multi-finger hand's
//    approach-until-contact; a PG70 reports no palm contact, so the host's power grasp (TCP at the nominal
//    palm contact minus the back-up, GraspHypothesis::grasp) is executed as a straight approach to that
//    pose, which is where approach-until-contact would end.
// Units: m, rad, N. Pure functions, not real-time (host code).

#include <cstdint>

#include "hal/api/devices/host_messages.hpp"
#include "host/grasp/grasp_hypothesis.hpp"
#include "host/link/wire_pose.hpp"

namespace gk::host::pipeline {

struct CommandOptions {
  std::uint32_t id = 1;
  double force_limit_n = 40.0;         // grip force limit sent with the command
  double stroke_m = 0.069;             // the gripper's full opening: the opening is clamped to it
  double min_opening_margin_m = 0.01;  // opening >= object width + this (when the stroke allows)
};

// The GraspCommand for hypothesis `h`: pre-grasp and grasp as wire poses, approach in the base frame,
// opening = max(h.opening_width, h.object_width + min_opening_margin_m) clamped to the stroke, force,
// lift 0 (the firmware's sequencer.lift_height_m), type kParallelJaw.
hal::GraspCommand to_grasp_command(const grasp::GraspHypothesis& h, const link::CommandFrames& frames,
                                   const CommandOptions& options = {});

}  // namespace gk::host::pipeline
