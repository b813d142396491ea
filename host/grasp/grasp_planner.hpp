#pragma once
// The box-based grasp planner: hypotheses on the leaf boxes of a decomposition, the five
// switchable filters, GWS + reachability scoring and a deterministic ranking.
//
// Pipeline (plan_grasps):
//  1. Generate 24 hypotheses per leaf box (6 faces x 4 orientations), type by task (pick -> power,
//     show -> pinch). Ids follow (leaf id, face, orientation) order.
//  2. Filters, each recording a Rejection with a reason; every enabled cheap filter runs on every
//     hypothesis so that a rejected one lists all causes:
//     task:         pick keeps the largest leaf box (volume), show the outermost one (leaf centre
//                   farthest from the cloud centroid, or from the robot base);
//     visibility:   with a viewpoint, keep faces whose outward normal points towards it
//                   (cos(normal, viewpoint - face centre) > visibility_min_cos);
//     occlusion:    drop faces occluded by another leaf box / the table, and hypotheses whose
//                   finger-side faces are occluded (occlusion.hpp);
//     graspability: the box width across the closing direction must be <= the gripper aperture;
//     reachability: the grasp pose (and the pre-grasp pose) must have an IK solution (reachability.hpp).
//     Reachability and scoring run only on hypotheses that passed the cheap filters (all of them with
//     evaluate_rejected), because they cost ~1 ms each.
//  3. Score: GWS epsilon/volume of the jaw contacts (grasp_scoring.hpp) + reachability rating.
//  4. Ranking: valid hypotheses, force closure first, then total score descending, then id.
// Deterministic: same tree and config give the same result bit for bit.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "host/decomposition/box_tree.hpp"
#include "host/grasp/grasp_hypothesis.hpp"
#include "host/grasp/grasp_scoring.hpp"
#include "host/grasp/occlusion.hpp"
#include "host/grasp/reachability.hpp"
#include "host/quality/grasp_quality.hpp"

namespace gk::host::grasp {

enum class Task { kPick, kShow };
const char* to_string(Task t);
bool parse_task(const std::string& name, Task* out);

enum class OutermostReference { kCloudCentroid, kRobotBase };

struct PlannerConfig {
  Task task = Task::kPick;
  GripperModel gripper;
  std::array<bool, kAllFilters.size()> filter_enabled{true, true, true, true, true};
  std::optional<Eigen::Vector3d> viewpoint;  // world frame; visibility is skipped without it
  double visibility_min_cos = 0.0;
  // Support plane z (world up = +z). When set it overrides occlusion.table_z and reach.table_z: faces
  // below it are occluded, and IK solutions through it do not count.
  std::optional<double> table_z;
  OcclusionConfig occlusion;
  ReachabilityConfig reach;        // tcp_offset is taken from gripper.tcp_offset
  bool reach_pregrasp = true;      // the pre-grasp pose must be reachable too
  quality::QualityParams quality;  // cone edges, torque scale (0 = object radius)
  ScoreWeights weights;
  OutermostReference outermost = OutermostReference::kCloudCentroid;
  bool evaluate_rejected = false;  // score hypotheses rejected by the cheap filters too

  void enable(FilterKind f, bool on) { filter_enabled[static_cast<size_t>(f)] = on; }
  bool enabled(FilterKind f) const { return filter_enabled[static_cast<size_t>(f)]; }
};

struct PlanResult {
  Task task = Task::kPick;
  BoxId target_box = kNoBox;                          // the task's box (kNoBox: no leaves)
  std::vector<BoxId> leaves;                          // boxes hypotheses were generated on
  std::vector<GraspHypothesis> hypotheses;            // all of them, hypotheses[i].id == i
  std::vector<int> ranking;                           // ids of valid hypotheses, best first
  std::array<int, kAllFilters.size()> rejected_by{};  // per filter: hypotheses it rejected
  std::array<bool, kAllFilters.size()> applied{};     // per filter: ran (enabled and applicable)

  const GraspHypothesis* best() const {
    return ranking.empty() ? nullptr : &hypotheses[static_cast<size_t>(ranking.front())];
  }
  // One line per filter with its rejection count, e.g. "task: 24, visibility: 10, ..." .
  std::string rejection_summary() const;
};

// Plans on `leaves` (default: tree.leaves()).
PlanResult plan_grasps(const BoxTree& tree, const PlannerConfig& config,
                       const std::vector<BoxId>* leaves = nullptr);

// Copies the hypotheses into their boxes' Box::hypotheses (HypothesisRecord), valid ones with their
// score, rejected ones with score NaN and attribute "rejected" = 1. Replaces existing records.
void attach_hypotheses(BoxTree& tree, const PlanResult& result);

}  // namespace gk::host::grasp
