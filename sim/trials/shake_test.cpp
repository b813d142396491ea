#include "sim/trials/shake_test.hpp"

#include <algorithm>
#include <cmath>

namespace gk::sim::trials {

namespace {
constexpr double kTwoPi = 6.283185307179586;

double stage_length(const ShakeConfig& c) {
  return c.stage_s + c.settle_s;
}
}  // namespace

double shake_duration_s(const ShakeConfig& config) {
  return kShakeStages * stage_length(config);
}

int shake_stage(const ShakeConfig& config, double t) {
  if (!(t >= 0.0)) return 0;
  const double len = stage_length(config);
  return len > 0.0 ? std::min(kShakeStages, static_cast<int>(t / len)) : kShakeStages;
}

double shake_stage_end_s(const ShakeConfig& config, int stage) {
  return (stage + 1) * stage_length(config);
}

Eigen::Vector3d shake_gravity(const ShakeConfig& config, const Eigen::Matrix3d& tcp_axes,
                              const Eigen::Vector3d& gravity, double t) {
  const int stage = shake_stage(config, t);
  if (stage >= kShakeStages) return gravity;
  const double local = t - stage * stage_length(config);
  if (local >= config.stage_s || config.stage_s <= 0.0) return gravity;
  const double s = std::sin(kTwoPi * local / config.stage_s);
  const Eigen::Vector3d axis = tcp_axes.col(stage % 3);
  if (stage < 3) return gravity - config.accel_m_s2 * s * axis;
  // The cell turns by +angle about the axis: the gravity it feels turns by -angle.
  return Eigen::AngleAxisd(-config.tilt_rad * s, axis) * gravity;
}

}  // namespace gk::sim::trials
