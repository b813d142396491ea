#pragma once
// Box-planner grasps: the object seen by one simulated depth view (host/pipeline sensor_view: pinhole
// camera with range noise, table removed), decomposed into boxes and planned for a pick with the cell's
// PG70 (host/pipeline plan_pick: four hypotheses per valid face, the task, visibility, occlusion,
// graspability and reachability filters). The sequence is every hypothesis in the planner's order (id),
// with TrialGrasp::passed_filters / rejected_by from the filters, the face's 15x15 projection grid and its
// box's extents; `valid_only` keeps the ranked valid ones, best first.
// The camera sits where gripkit demo's does (in the arm base frame). Deterministic per (object, seed).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sim/trials/grasp_source.hpp"

namespace gk::sim::trials {

struct BoxGraspConfig {
  Eigen::Vector3d camera_in_base = Eigen::Vector3d(-0.10, -0.30, 0.80);
  double noise_sigma_m = 0.002;
  double force_n = 40.0;
  bool valid_only = false;
};

class BoxGrasps final : public GraspSource {
 public:
  explicit BoxGrasps(const BoxGraspConfig& config = {});
  host::dataset::HypothesisSource kind() const override { return host::dataset::HypothesisSource::kBox; }
  void prepare(const TrialObject& object, std::uint64_t seed) override;
  std::size_t size() const override { return grasps_.size(); }
  TrialGrasp grasp(std::size_t index) const override { return grasps_.at(index); }

  // No points seen, no boxes or no hypotheses.
  std::string failure() const override { return failure_; }

 private:
  BoxGraspConfig config_;
  Eigen::Isometry3d flange_to_tcp_;  // the gripper's, whatever the trial's effector
  std::vector<TrialGrasp> grasps_;
  std::string failure_;
};

}  // namespace gk::sim::trials
