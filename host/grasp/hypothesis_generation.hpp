#pragma once
// Generation of grasp hypotheses on a box: every face gives 4 hypotheses, approach along
// the inward face normal, closing direction along the face's edges (face.u, face.v, -face.u, -face.v:
// 4 orientations at 90 degrees about the approach). See grasp_hypothesis.hpp for the gripper frame.
//
// Grasp depth (TCP below the face plane, along the approach):
//   power: the palm touches the face (TCP at finger_length - pad_length/2), then backs up by
//          power_backoff: depth = finger_length - pad_length/2 - power_backoff (>= 0).
//   pinch: the TCP goes to the box-centre depth (half the box depth along the approach), clamped to
//          [0, finger_length - pad_length/2].
// Pre-grasp: the TCP pregrasp_distance outside the face plane, same orientation, fingers open to
// min(max_aperture, object_width + opening_clearance). Pure functions; allocate.

#include <vector>

#include "host/decomposition/box_tree.hpp"
#include "host/grasp/grasp_hypothesis.hpp"

namespace gk::host::grasp {

// The hypothesis through `face` (0..5) with closing orientation `orientation` (0..3). id = 0.
GraspHypothesis make_hypothesis(const Box& box, int face, int orientation, GraspType type,
                                const GripperModel& gripper);

// The 24 hypotheses of a box in (face, orientation) order, ids first_id, first_id + 1, ...
std::vector<GraspHypothesis> box_hypotheses(const Box& box, GraspType type, const GripperModel& gripper,
                                            int first_id = 0);

// Index (0..5) of the face of `box` whose outward normal is closest to `direction`.
int face_along(const Box& box, const Eigen::Vector3d& direction);

}  // namespace gk::host::grasp
