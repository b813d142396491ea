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

double line_entry(const SurfaceMesh& surface, const Eigen::Vector3d& centre,
                  const Eigen::Vector3d& direction) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : surface.faces) {
    const Eigen::Vector3d& v0 = surface.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d e1 = surface.vertices[static_cast<std::size_t>(f[1])] - v0;
    const Eigen::Vector3d e2 = surface.vertices[static_cast<std::size_t>(f[2])] - v0;
    const Eigen::Vector3d p = direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Eigen::Vector3d s = centre - v0;
    const double u = s.dot(p) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = direction.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    best = std::min(best, e2.dot(q) / det);
  }
  return std::isfinite(best) ? best : 0.0;
}

void RandomGrasps::prepare(const TrialObject& object, std::uint64_t seed) {
  seed_ = derive_seed(seed, "random-grasps:" + object.id);
  surface_ = object_surface(object);
  for (Eigen::Vector3d& v : surface_.vertices) v = object.config.pose * v;
  // The centre of the enclosed volume (the surface's own centroid for a union of overlapping parts).
  centroid_ = compute_mass_properties(surface_).centroid;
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
  const double entry = line_entry(surface_, centroid_, a);

  TrialGrasp g;
  g.grasp.linear().col(0) = y.cross(a);
  g.grasp.linear().col(1) = y;
  g.grasp.linear().col(2) = a;
  g.grasp.translation() = centroid_ + (entry + depth) * a;
  g.approach_distance_m = depth + config_.standoff_m;
  g.opening_m = config_.stroke_m;
  g.force_n = config_.force_n;
  g.source = kind();
  const bool fits = width_across_jaws(surface_.vertices, g.grasp, config_.pad_height_m) < config_.stroke_m;
  g.passed_filters = fits;
  g.rejected_by = fits ? 0 : static_cast<std::uint8_t>(1u << 3);  // FilterKind::kGraspability
  return g;
}

}  // namespace gk::sim::trials
