#pragma once
// Host-side check of the motions the firmware will make for a GraspCommand, before it is sent.
//
// The firmware's sequencer goes to the pre-grasp with a JOINT move (a straight line in joint space from the
// joints it holds to IK(pre-grasp) solved from them) and then approaches on a straight Cartesian line; it
// checks neither against the scene. A hypothesis can therefore pass the planner's reachability filter (the
// pose has a good IK solution) and still sweep the gripper through the object on the way: a side grasp
// from a home pose above the object, or an IK branch far from home. This check replays what the sequencer
// will do with the firmware's own kinematics (firmware/control: the same IkDls config and seed), samples
// the gripper (finger tips and roots, the housing corners) along the joint move and along the approach,
// and reports the first sample that comes within `clearance` of a leaf box (other than the grasped box on
// the approach, which the fingers straddle by design) or of the table.
// Units: m, rad. Frames: world (z up) for the tree and the table, base for the wire poses. Not real-time.

#include <string>
#include <vector>

#include "firmware/control/ik_dls.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "host/decomposition/box_tree.hpp"
#include "host/grasp/grasp_hypothesis.hpp"
#include "host/pipeline/grasp_command.hpp"

namespace gk::host::pipeline {

// Gripper solids the check samples, in the TCP frame (z = approach, y = jaw axis).
struct GripperSolids {
  double finger_length_m = 0.07;  // housing face -> finger tip along z
  double pad_height_m = 0.03;     // pad extent along z (centred on the TCP)
  double pad_width_m = 0.025;     // along x
  double opening_m = 0.069;       // jaw opening during the move (the gripper opens while it moves)
  Eigen::Vector3d housing_size = Eigen::Vector3d(0.092, 0.070, 0.095);  // x, y (jaw axis), z (tool axis)
};

struct PathCheckConfig {
  fw::IkConfig ik;                            // the sequencer's validation IK (fw::SequencerConfig::ik)
  fw::JointVec start = fw::JointVec::Zero();  // the joints the pre-grasp move starts from
  link::CommandFrames frames;
  GripperSolids gripper;
  double table_z = 0.0;
  double clearance_m = 0.01;  // keep this far from boxes and the table
  int samples = 60;           // along the joint move (the approach line gets samples / 3)
};

struct PathCheck {
  bool clear = false;
  std::string reason;                                    // why not (one sentence), empty when clear
  fw::JointVec pre_grasp_joints = fw::JointVec::Zero();  // IK(pre-grasp) as the firmware will solve it
  double joint_travel_rad = 0.0;                         // max |q1 - q0| of the joint move
  double min_table_clearance_m = 0.0;  // lowest gripper sample above the table along both motions
};

// Replays the sequencer's pre-grasp joint move and approach line of `command` (the wire form of `h`) and
// checks them against the leaf boxes `leaves` of `tree` (the grasped box is h.box) and the table.
PathCheck check_grasp_motion(const grasp::GraspHypothesis& h, const hal::GraspCommand& command,
                             const BoxTree& tree, const std::vector<BoxId>& leaves,
                             const PathCheckConfig& config);

}  // namespace gk::host::pipeline
