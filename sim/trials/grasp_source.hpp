#pragma once
// Where the grasps of a trial set come from. A source is prepared for one object (it may plan on a view of
// it) and then holds a fixed, deterministic sequence: grasp(i) depends only on the object, the seed and i,
// never on which other grasps were asked for, so shards of a run and resumed runs try the same grasps.
// Implementations: box_grasps.hpp (the box planner on a simulated depth view), random_grasps.hpp (uniform
// approach, roll and depth), perturbed_grasps.hpp (pose perturbations of a given grasp). The edge-contour
// and 2D-strategy generators plug in by implementing this interface. Not real-time code.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "host/dataset/trial_record.hpp"
#include "sim/trials/grasp_trial.hpp"

namespace gk::sim::trials {

inline constexpr std::size_t kUnbounded = std::numeric_limits<std::size_t>::max();

class GraspSource {
 public:
  virtual ~GraspSource() = default;
  virtual host::dataset::HypothesisSource kind() const = 0;
  // Fixes the sequence for `object` (resting at object.config.pose) and `seed`.
  virtual void prepare(const TrialObject& object, std::uint64_t seed) = 0;
  // Length of the sequence (kUnbounded for samplers).
  virtual std::size_t size() const = 0;
  // Grasp `index` < size() of the prepared sequence.
  virtual TrialGrasp grasp(std::size_t index) const = 0;
  // Why the last prepare() gave a short sequence (e.g. the planner saw no object), else empty.
  virtual std::string failure() const { return {}; }
};

}  // namespace gk::sim::trials
