#include "sim/trials/hand_grasp.hpp"

#include "sim/trials/random_grasps.hpp"

namespace gk::sim::trials {

namespace {
// The closing line is cast from this far outside the grasp point (beyond any object of the set).
constexpr double kCastFromM = 1.0;
}  // namespace

std::optional<HandGrasp> hand_grasp_for(const Eigen::Isometry3d& grasp, const SurfaceMesh& surface_world,
                                        const HandGraspConfig& config) {
  const Eigen::Vector3d c = grasp.translation();
  const Eigen::Vector3d a = grasp.linear().col(2).normalized();
  const Eigen::Vector3d y = grasp.linear().col(1).normalized();
  const Eigen::Vector3d thumb_from = c - kCastFromM * y, finger_from = c + kCastFromM * y;
  const double t_thumb = line_entry(surface_world, thumb_from, y);
  const double t_finger = line_entry(surface_world, finger_from, -y);
  if (t_thumb <= 0.0 || t_finger <= 0.0) return std::nullopt;
  HandGrasp h;
  h.thumb_m = thumb_from + t_thumb * y;
  h.finger_m = finger_from - t_finger * y;
  h.approach = a;
  h.span_m = (h.finger_m - h.thumb_m).norm();
  h.fits = h.span_m <= config.max_span_m;
  const Eigen::Vector3d centre = 0.5 * (h.thumb_m + h.finger_m);
  h.start.linear().col(0) = a;
  h.start.linear().col(1) = y.cross(a);
  h.start.linear().col(2) = y;
  h.start.translation() = centre - (config.palm_reach_m + config.start_standoff_m) * a;
  return h;
}

}  // namespace gk::sim::trials
