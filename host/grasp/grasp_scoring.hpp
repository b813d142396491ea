#pragma once
// Grasp-wrench-space scoring of a hypothesis (the selection step of the planner).
//
// Jaw contacts: the pads close along y onto the two box faces perpendicular to y. On each jaw the pad
// (pad_length along z, centred on the TCP; pad_width along x) overlaps the box face in a rectangle;
// its two diagonal corners are the jaw's 2 contact points (4 contacts in all, mirrored on the two
// jaws), with inward normals -+y and the gripper's friction. No overlap (the pad misses the box): no
// contacts, epsilon 0. Torques are about the object's centre (the whole cloud's centroid, not the
// leaf box: the grasp has to hold the object), scaled by the object's radius (host/quality default).

#include <vector>

#include "host/decomposition/box_tree.hpp"
#include "host/grasp/grasp_hypothesis.hpp"
#include "host/quality/grasp_quality.hpp"

namespace gk::host::grasp {

// The 4 jaw contacts of `h` on `box` (empty when the pads miss the box).
std::vector<quality::Contact> jaw_contacts(const GraspHypothesis& h, const Box& box,
                                           const GripperModel& gripper);

// The object frame of a decomposition: centroid and max distance of its points (root box centre and
// half diagonal when the tree has no points).
quality::ObjectFrame object_frame(const BoxTree& tree);

// Weights of the ranking score:
//   total = epsilon_weight * epsilon + volume_weight * volume^(1/6) + reach_weight * reach_rating.
// volume^(1/6) is the GWS's linear size, commensurate with epsilon. Hypotheses that are not force
// closure rank after all force-closure ones (PlanResult::ranking).
struct ScoreWeights {
  double epsilon = 1.0;
  double volume = 0.5;
  double reach = 0.25;
};

double total_score(const ScoreComponents& s, const ScoreWeights& w);

}  // namespace gk::host::grasp
