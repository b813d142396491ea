#pragma once
// A grasp of the trial sources (TrialGrasp: TCP frame with z = approach, y = closing direction) as the
// Allegro hand executes it: a thumb-finger pinch across the same closing line. The firmware's affordance
// execution (firmware/control/affordance_execution.hpp) takes one contact point per used fingertip and the
// approach; with the thumb and one finger the other two fingers join on that finger's side.
//
//   targets  where the closing line (through the grasp point, along y) meets the object's surface from
//            either side: the thumb on the -y side, the middle finger on the +y side (Moller-Trumbore, as
//            random_grasps.hpp line_entry). A line that misses the object gives no grasp.
//   filter   the hand's opposition spans up to max_span_m between the two targets (graspability).
//   start    the TCP (palm inner face) where the execution's descent would begin, so there is no transit:
//            the grasp centre backed off along the approach by palm_reach_m (the targets sit about that far
//            in front of the palm) plus start_standoff_m; oriented as the firmware's grasp frame (palm x =
//            approach, palm z = thumb -> finger).
// Units: m, world frame. Pure function; not real-time code.

#include <Eigen/Geometry>
#include <optional>

#include "sim/plant/surface_mesh.hpp"

namespace gk::sim::trials {

struct HandGraspConfig {
  double max_span_m = 0.12;        // widest thumb-finger span the opposition closes on
  double palm_reach_m = 0.075;     // targets' centroid in front of the palm (the plan's preferred depth)
  double start_standoff_m = 0.14;  // the execution's descent start plus its clear distance (0.06 + 0.08)
};

struct HandGrasp {
  Eigen::Vector3d thumb_m = Eigen::Vector3d::Zero();        // thumb target, world
  Eigen::Vector3d finger_m = Eigen::Vector3d::Zero();       // middle-finger target, world
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();      // unit, world
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();  // TCP at the start of the trial
  double span_m = 0.0;                                      // |finger - thumb|
  bool fits = false;                                        // span_m <= max_span_m
};

// The hand grasp of the TCP pose `grasp` (TrialGrasp::grasp) on `surface_world` (the object's closed surface,
// world frame), or nothing when the closing line misses the object.
std::optional<HandGrasp> hand_grasp_for(const Eigen::Isometry3d& grasp, const SurfaceMesh& surface_world,
                                        const HandGraspConfig& config = {});

}  // namespace gk::sim::trials
