#pragma once
// Random grasps on an object, the baseline of the box planner's evaluation: a uniform approach direction
// over the hemisphere above the table (z component <= 0), a uniform roll of the jaws about it, and a
// uniform depth: the TCP on the approach line through the object's centroid, depth_min_m..depth_max_m past
// the point where that line enters the object's surface; the pre-grasp backed off by that depth plus
// standoff_m, so the pads start outside the object. Full jaw opening.
// Filters (TrialGrasp::passed_filters): graspability, the object's extent across the jaws within the pads'
// height at the TCP fits the stroke; the trial adds reachability. Deterministic per (object, seed, index).

#include <Eigen/Core>
#include <vector>

#include "sim/plant/surface_mesh.hpp"
#include "sim/trials/grasp_source.hpp"

namespace gk::sim::trials {

struct RandomGraspConfig {
  double depth_min_m = 0.005;
  double depth_max_m = 0.045;
  double standoff_m = 0.04;     // pre-grasp = the grasp backed off by depth + standoff along the approach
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
  SurfaceMesh surface_;  // world
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();
};

// Where the line centre + t * direction (unit) first enters `surface`: the smallest t of its crossings
// (Moller-Trumbore over the triangles); 0 when it misses.
double line_entry(const SurfaceMesh& surface, const Eigen::Vector3d& centre,
                  const Eigen::Vector3d& direction);

// The object's extent across the jaws of `grasp` within the pads' height: the graspability filter.
double width_across_jaws(const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& grasp,
                         double pad_height_m);

}  // namespace gk::sim::trials
