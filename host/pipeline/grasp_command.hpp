#pragma once
// The one conversion from a planned grasp (host/grasp) to the GraspCommand a host sends to the firmware
// over the host link (hal/api/devices/host_messages.hpp). Everything that turns a hypothesis into wire
// numbers goes through here; gripkit demo and its tests use nothing else.
//
// Conventions it bridges (pinned by tests/unit/host/pipeline):
//  * host/grasp: poses of the gripper's TCP in the world (cloud) frame; TCP frame z = approach (towards
//    the object), y = closing (the jaws move along +-y), x = y x z; origin between the pad centres.
//  * wire / firmware: poses in the ARM BASE frame of the point the firmware's kinematics end at. The
//    firmware's arm model carries no tool offset (firmware/control ArmKinematicsConfig::tool = identity,
//    IK and the sequencer's straight lines act on DH frame 6), so that point is the FLANGE:
//      base_T_flange = inverse(base_in_world) * world_T_tcp * inverse(flange_to_tcp).
//    The PG70 on the flange has its jaw axis along flange y and its tool axis along flange z, so with
//    flange_to_tcp a pure offset along z the flange orientation equals the TCP orientation: the plant's
//    jaws close along the hypothesis' closing direction.
//  * approach: unit vector in the base frame (the hypothesis' approach rotated into the base); the
//    firmware checks that pre-grasp -> grasp runs along it (flange and TCP lines are parallel because the
//    orientation is the same at both poses).
//  * quaternion: (w, x, y, z), w >= 0 (q and -q are the same rotation; w >= 0 keeps logs comparable).
//  * type: kParallelJaw for both host grasp types. The firmware's kPower is the multi-finger hand's
//    approach-until-contact; a PG70 reports no palm contact, so the host's power grasp (TCP at the nominal
//    palm contact minus the back-up, GraspHypothesis::grasp) is executed as a straight approach to that
//    pose, which is where approach-until-contact would end.
// Units: m, rad, N. Pure functions, not real-time (host code).

#include <Eigen/Geometry>
#include <cstdint>

#include "hal/api/devices/host_messages.hpp"
#include "host/grasp/grasp_hypothesis.hpp"

namespace gk::host::pipeline {

// Where the firmware's frames are, seen from the host.
struct CommandFrames {
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();  // arm base (DH frame 0 parent) in world
  Eigen::Isometry3d flange_to_tcp = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.15));  // TCP in flange
};

struct CommandOptions {
  std::uint32_t id = 1;
  double force_limit_n = 40.0;         // grip force limit sent with the command
  double stroke_m = 0.069;             // the gripper's full opening: the opening is clamped to it
  double min_opening_margin_m = 0.01;  // opening >= object width + this (when the stroke allows)
};

// World TCP pose -> wire pose (flange in the base frame).
hal::Pose to_wire_pose(const Eigen::Isometry3d& tcp_in_world, const CommandFrames& frames);
// Wire pose -> the world TCP pose it commands (the inverse of to_wire_pose).
Eigen::Isometry3d tcp_from_wire_pose(const hal::Pose& wire, const CommandFrames& frames);

// The GraspCommand for hypothesis `h`: pre-grasp and grasp as wire poses, approach in the base frame,
// opening = max(h.opening_width, h.object_width + min_opening_margin_m) clamped to the stroke, force,
// lift 0 (the firmware's sequencer.lift_height_m), type kParallelJaw.
hal::GraspCommand to_grasp_command(const grasp::GraspHypothesis& h, const CommandFrames& frames,
                                   const CommandOptions& options = {});

// The flange -> TCP transform of a parallel gripper whose TCP lies `tcp_offset_m` along the flange z axis
// (host/grasp's GripperModel::tcp_offset).
Eigen::Isometry3d flange_to_tcp_offset(double tcp_offset_m);

}  // namespace gk::host::pipeline
