#pragma once
// Pose perturbations of given grasps, for robustness labels: grasp i perturbs parent i mod P (the
// parents' sequence, e.g. the box planner's ranked valid hypotheses) by a translation with independent
// normal components of sigma_translation_m and a rotation by a normal angle of sigma_rotation_rad about a
// uniform random axis (about the TCP). TrialGrasp::parent_index names the parent. Deterministic per
// (object, seed, index).

#include <memory>

#include "sim/trials/grasp_source.hpp"

namespace gk::sim::trials {

struct PerturbConfig {
  double sigma_translation_m = 0.005;
  double sigma_rotation_rad = 0.087;  // 5 degrees
};

class PerturbedGrasps final : public GraspSource {
 public:
  PerturbedGrasps(std::unique_ptr<GraspSource> parents, const PerturbConfig& config = {})
      : parents_(std::move(parents)), config_(config) {}
  host::dataset::HypothesisSource kind() const override { return host::dataset::HypothesisSource::kPerturb; }
  void prepare(const TrialObject& object, std::uint64_t seed) override;
  std::size_t size() const override { return parents_->size() == 0 ? 0 : kUnbounded; }
  TrialGrasp grasp(std::size_t index) const override;
  std::string failure() const override { return parents_->failure(); }

  const GraspSource& parents() const { return *parents_; }

 private:
  std::unique_ptr<GraspSource> parents_;
  PerturbConfig config_;
  std::uint64_t seed_ = 0;
};

}  // namespace gk::sim::trials
