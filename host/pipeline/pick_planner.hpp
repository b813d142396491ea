#pragma once
// The planning half of a pick: an object's cloud -> box decomposition -> grasp hypotheses,
// filters and ranking with the task, the gripper, the sensor's viewpoint, the table and the
// arm's base, and the candidates in the order a host tries them. Timed. Deterministic for a given input.
// Units: metres, seconds; frames: world (the cloud's), z up. Not real-time.

#include <cstddef>
#include <optional>
#include <vector>

#include "host/decomposition/fit_and_split.hpp"
#include "host/grasp/grasp_planner.hpp"
#include "host/perception/point_cloud.hpp"

namespace gk::host::pipeline {

// The parallel gripper as the planner models it (host/grasp GripperModel) from its datasheet numbers.
struct GripperGeometry {
  double stroke_m = 0.069;        // full opening between the pads
  double finger_length_m = 0.07;  // beyond the housing, along the tool axis
  double pad_height_m = 0.03;     // pad extent along the tool axis
  double pad_width_m = 0.025;     // pad extent across
  double tcp_offset_m = 0.1833;   // flange -> TCP (between the pad centres) along the flange z axis
  double friction = 0.5;          // pad / object, for the quality metric
};
grasp::GripperModel gripper_model(const GripperGeometry& g);

struct PickPlannerConfig {
  DecomposeOptions decomposition;
  grasp::PlannerConfig planner;  // task, gripper, viewpoint, table_z, reach (base, tcp offset) ...
};

// Planner settings of a pick with `gripper` by a UR5 at `base_in_world`, seen from `viewpoint`, with the
// table at `table_z`: task pick, all five filters, gain 0.9, 50 points per box at least.
PickPlannerConfig pick_config(const GripperGeometry& gripper, const Eigen::Isometry3d& base_in_world,
                              const Eigen::Vector3d& viewpoint, double table_z);

struct PickPlan {
  BoxTree tree;
  grasp::PlanResult plan;
  double decompose_s = 0.0;  // wall time of the decomposition
  double plan_s = 0.0;       // wall time of hypotheses, filters, scoring, ranking
  std::size_t valid = 0;     // hypotheses that passed every filter

  const grasp::GraspHypothesis* best() const { return plan.best(); }
  // The valid hypotheses, best first (PlanResult::ranking), at most `max_count`.
  std::vector<const grasp::GraspHypothesis*> candidates(std::size_t max_count) const;
};

// Throws std::invalid_argument (from decompose()) for an empty or non-finite cloud.
PickPlan plan_pick(const PointCloud& object, const PickPlannerConfig& config);

}  // namespace gk::host::pipeline
