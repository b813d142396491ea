#pragma once
// The one conversion between a world TCP pose (what a host plans: the point between the gripper's pads) and
// the pose a GraspCommand carries on the host link (hal/api/devices/host_messages.hpp). Every host that
// sends a grasp (gripkit run, demo and grasp) goes through here.
//
// Conventions (pinned by tests/unit/host/link):
//  * host: poses of the gripper's TCP in the world frame; TCP frame z = approach (towards the object),
//    y = closing (the jaws move along +-y), x = y x z.
//  * wire / firmware: poses in the ARM BASE frame of the point the firmware's kinematics end at. The
//    firmware's arm model carries no tool offset (firmware/control ArmKinematicsConfig::tool = identity,
//    IK and the sequencer's straight lines act on DH frame 6), so that point is the FLANGE:
//      base_T_flange = inverse(base_in_world) * world_T_tcp * inverse(flange_to_tcp).
//    With flange_to_tcp a pure offset along the tool axis (flange z) the flange orientation equals the TCP
//    orientation.
//  * directions (the approach): unit vectors in the base frame.
//  * quaternion: (w, x, y, z), normalised, w >= 0 (q and -q are the same rotation; w >= 0 keeps logs
//    comparable).
// Units: m, rad. Pure functions, not real-time (host code).

#include <Eigen/Geometry>

#include "hal/api/devices/host_messages.hpp"

namespace gk::host::link {

// Where the firmware's frames are, seen from the host.
struct CommandFrames {
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();  // arm base (DH frame 0 parent) in world
  Eigen::Isometry3d flange_to_tcp = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.15));  // TCP in flange
};

// World TCP pose -> wire pose (flange in the base frame).
hal::Pose to_wire_pose(const Eigen::Isometry3d& tcp_in_world, const CommandFrames& frames);
// Wire pose -> the world TCP pose it commands (the inverse of to_wire_pose).
Eigen::Isometry3d tcp_from_wire_pose(const hal::Pose& wire, const CommandFrames& frames);
// World direction (any length > 0) -> unit direction in the base frame.
hal::Vec3 to_wire_direction(const Eigen::Vector3d& direction_in_world, const CommandFrames& frames);

// The flange -> TCP transform of a gripper whose TCP lies `tcp_offset_m` along the flange z axis.
Eigen::Isometry3d flange_to_tcp_offset(double tcp_offset_m);

}  // namespace gk::host::link
