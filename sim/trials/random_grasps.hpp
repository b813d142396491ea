#pragma once
// Random grasps on an object, the baseline of the box planner's evaluation: a uniform approach direction
// over the hemisphere above the table (z component <= 0), a uniform roll of the jaws about it, and a
// uniform depth: the TCP on the approach line through the object's centroid, depth_min_m..depth_max_m past
// the object's first extent along the approach. Full jaw opening.
// Filters (TrialGrasp::passed_filters): graspability, the object's extent across the jaws within the pads'
// height at the TCP fits the stroke; the trial adds reachability. Deterministic per (object, seed, index).

#include <Eigen/Core>
#include <vector>

#include "sim/trials/grasp_source.hpp"

namespace gk::sim::trials {

struct RandomGraspConfig {
  double depth_min_m = 0.005;
  double depth_max_m = 0.045;
  double approach_distance_m = 0.06;
  double stroke_m = 0.069;      // jaw opening (the PG70's full stroke)
  double pad_height_m = 0.030;  // along the approach, centred on the TCP
  double force_n = 40.0;
};

class RandomGrasps final : public GraspSource {
 public:
  explicit RandomGrasps(const RandomGraspConfig& config = {}) : config_(config) {}
  host::dataset::HypothesisSource kind() const override { return host::dataset::HypothesisSource::kRandom; }
  void prepare(const TrialObject& object, std::uint64_t seed) override;
  std::size_t size() const override { return kUnbounded; }
  TrialGrasp grasp(std::size_t index) const override;

 private:
  RandomGraspConfig config_;
  std::uint64_t seed_ = 0;
  std::vector<Eigen::Vector3d> points_;  // object surface vertices, world
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();
};

// The object's extent across the jaws of `grasp` within the pads' height: the graspability filter.
double width_across_jaws(const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& grasp,
                         double pad_height_m);

}  // namespace gk::sim::trials
