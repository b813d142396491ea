#include "sim/trials/random_grasps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "host/perception/random.hpp"
#include "sim/devices/noise.hpp"
#include "sim/plant/surface_mesh.hpp"
#include "sim/trials/object_points.hpp"

namespace gk::sim::trials {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}

double width_across_jaws(const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& grasp,
                         double pad_height_m) {
  const Eigen::Vector3d z = grasp.linear().col(2), y = grasp.linear().col(1);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d d = p - grasp.translation();
    if (std::abs(d.dot(z)) > pad_height_m / 2) continue;
    lo = std::min(lo, d.dot(y));
    hi = std::max(hi, d.dot(y));
  }
  return hi >= lo ? hi - lo : 0.0;
}

void RandomGrasps::prepare(const TrialObject& object, std::uint64_t seed) {
  seed_ = derive_seed(seed, "random-grasps:" + object.id);
  points_ = object_points_in_world(object);
  centroid_ = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points_) centroid_ += p;
  if (!points_.empty()) centroid_ /= static_cast<double>(points_.size());
}

TrialGrasp RandomGrasps::grasp(std::size_t index) const {
  host::Rng rng(derive_seed(seed_, std::to_string(index)));
  // Uniform over the lower hemisphere of directions: z uniform in [-1, 0], azimuth uniform.
  const double z = -rng.uniform();
  const double phi = kTwoPi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const Eigen::Vector3d a(r * std::cos(phi), r * std::sin(phi), z);
  // Jaw axis: a unit vector perpendicular to a, turned by a uniform roll.
  const Eigen::Vector3d ref = std::abs(a.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e1 = a.cross(ref).normalized(), e2 = a.cross(e1);
  const double roll = kTwoPi * rng.uniform();
  const Eigen::Vector3d y = std::cos(roll) * e1 + std::sin(roll) * e2;
  const double depth = rng.uniform(config_.depth_min_m, config_.depth_max_m);
  double entry = 0.0;  // the object's first extent along a, from the centroid
  for (const Eigen::Vector3d& p : points_) entry = std::min(entry, (p - centroid_).dot(a));

  TrialGrasp g;
  g.grasp.linear().col(0) = y.cross(a);
  g.grasp.linear().col(1) = y;
  g.grasp.linear().col(2) = a;
  g.grasp.translation() = centroid_ + (entry + depth) * a;
  g.approach_distance_m = config_.approach_distance_m;
  g.opening_m = config_.stroke_m;
  g.force_n = config_.force_n;
  g.source = kind();
  const bool fits = width_across_jaws(points_, g.grasp, config_.pad_height_m) < config_.stroke_m;
  g.passed_filters = fits;
  g.rejected_by = fits ? 0 : static_cast<std::uint8_t>(1u << 3);  // FilterKind::kGraspability
  return g;
}

}  // namespace gk::sim::trials
