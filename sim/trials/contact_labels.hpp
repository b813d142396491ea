#pragma once
// Static labels of a grasp trial: the plant's robot-object contact set at the end of the close, in the
// object frame, and its grasp-wrench-space quality on the object (eps_L1, vol_L1, force closure; 8-edge
// friction cones, torques about the object's centroid scaled by its radius, host/quality).
//
// Quality uses a reduced set: each robot part (jaw, fingertip, other link) contributes the extremes of its
// contact patch (at most 4 samples: the extreme points along the patch's two principal directions), the
// way a planner models a pad by its corners; the record keeps every sample. Not real-time code.

#include <Eigen/Geometry>
#include <vector>

#include "host/dataset/trial_record.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim::trials {

struct ContactLabels {
  std::vector<host::dataset::TrialContact> contacts;  // object frame
  double eps_l1 = 0.0;
  double vol_l1 = 0.0;
  bool force_closure = false;
};

// `contacts` world frame (Plant::robot_contacts), `object_pose` the object frame in world, `surface` the
// object surface in its frame, `mu` the Coulomb coefficient of the pad/fingertip-object pair.
ContactLabels contact_labels(const std::vector<RobotContact>& contacts, const Eigen::Isometry3d& object_pose,
                             const SurfaceMesh& surface, double mu);

// The robot part of a contact sample as stored in TrialContact::link.
int contact_link(const RobotContact& c);

}  // namespace gk::sim::trials
