#include "sim/trials/perturbed_grasps.hpp"

#include <Eigen/Geometry>
#include <string>

#include "host/perception/random.hpp"
#include "sim/devices/noise.hpp"

namespace gk::sim::trials {

void PerturbedGrasps::prepare(const TrialObject& object, std::uint64_t seed) {
  parents_->prepare(object, seed);
  seed_ = derive_seed(seed, "perturbed-grasps:" + object.id);
}

TrialGrasp PerturbedGrasps::grasp(std::size_t index) const {
  const std::size_t parent = index % parents_->size();
  TrialGrasp g = parents_->grasp(parent);
  host::Rng rng(derive_seed(seed_, std::to_string(index)));
  const Eigen::Vector3d dt(rng.normal(), rng.normal(), rng.normal());
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  if (axis.norm() < 1e-12) axis = Eigen::Vector3d::UnitZ();
  const double angle = config_.sigma_rotation_rad * rng.normal();
  g.grasp.translation() += config_.sigma_translation_m * dt;
  g.grasp.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * g.grasp.linear();
  g.source = kind();
  g.parent_index = static_cast<std::int64_t>(parent);
  return g;
}

}  // namespace gk::sim::trials
