// Reachability by IK on firmware/control's arm model. See reachability.hpp.
#include "host/grasp/reachability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

namespace gk::host::grasp {
namespace {

gk::fw::IkConfig ik_config(const ReachabilityConfig& c) {
  gk::fw::IkConfig ik;
  ik.kinematics = gk::fw::ArmKinematicsConfig::ur5();
  ik.kinematics.tool = gk::fw::Mat4::Identity();
  ik.kinematics.tool(2, 3) = c.tcp_offset;
  ik.max_iterations = std::clamp(c.max_iterations, 1, gk::fw::kIkMaxIterations);
  ik.restarts = 0;
  ik.position_tolerance_m = c.position_tolerance;
  ik.orientation_tolerance_rad = c.orientation_tolerance;
  return ik;
}

double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

}  // namespace

Reachability::Reachability(const ReachabilityConfig& config) : config_(config), ik_(ik_config(config)) {}

double Reachability::posture_distance(const std::array<double, 6>& q) const {
  double s = 0.0;
  for (size_t i = 0; i < 6; ++i) {
    const double d = wrap(q[i] - config_.natural_posture[i]);
    s += config_.posture_weights[i] * d * d;
  }
  return std::sqrt(s);
}

ReachResult Reachability::solve(const Eigen::Isometry3d& tcp_in_world) const {
  ReachResult out;
  const Eigen::Isometry3d in_base = config_.base_in_world.inverse() * tcp_in_world;
  gk::fw::Pose target;
  target.position = in_base.translation();
  target.orientation = gk::fw::Quat(in_base.rotation()).normalized();
  if (!target.position.allFinite() || !target.orientation.coeffs().allFinite()) {
    out.reason = "non-finite target pose";
    return out;
  }
  // Quick reject: beyond the arm's reach sphere around the shoulder.
  const gk::fw::ArmKinematics& kin = ik_.kinematics();
  const double reach = (target.position - kin.shoulder_position()).norm();
  if (reach > kin.reach_upper_bound_m()) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "TCP %.3f m from the shoulder, beyond the arm's reach (%.3f m)", reach,
                  kin.reach_upper_bound_m());
    out.reason = buf;
    return out;
  }
  std::mt19937 rng(config_.seed);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  double best_distance = std::numeric_limits<double>::infinity();
  double best_error = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= config_.restarts; ++attempt) {
    gk::fw::JointVec seed;
    for (int i = 0; i < 6; ++i) {
      seed[i] = attempt == 0 ? config_.natural_posture[static_cast<size_t>(i)] : angle(rng);
    }
    const gk::fw::IkResult r = ik_.solve(target, seed);
    ++out.attempts;
    std::array<double, 6> q{};
    for (int i = 0; i < 6; ++i) q[static_cast<size_t>(i)] = r.q[i];
    bool through_table = false;
    if (r.outcome == gk::fw::IkOutcome::kConverged && config_.table_z) {
      std::array<gk::fw::Mat4, gk::fw::kNumJoints + 1> frames;
      gk::fw::Mat4 tcp;
      kin.frames(r.q, &frames, &tcp);
      for (size_t j = 1; j < frames.size(); ++j) {
        const Eigen::Vector3d p = config_.base_in_world * Eigen::Vector3d(frames[j].block<3, 1>(0, 3));
        if (p.z() < *config_.table_z + config_.table_clearance) through_table = true;
      }
      const Eigen::Vector3d tcp_world = config_.base_in_world * Eigen::Vector3d(tcp.block<3, 1>(0, 3));
      if (tcp_world.z() < *config_.table_z) through_table = true;
      if (through_table) ++out.table_collisions;
    }
    if (r.outcome == gk::fw::IkOutcome::kConverged && !through_table) {
      ++out.converged_attempts;
      const double d = posture_distance(q);
      if (d < best_distance) {
        best_distance = d;
        out.reachable = true;
        out.q = q;
        out.posture_distance = d;
        out.position_error = r.position_error_m;
        out.orientation_error = r.orientation_error_rad;
      }
      if (config_.stop_at_first) break;
    } else if (!out.reachable) {
      const double e = r.position_error_m + 0.1 * r.orientation_error_rad;
      if (e < best_error) {
        best_error = e;
        out.q = q;
        out.position_error = r.position_error_m;
        out.orientation_error = r.orientation_error_rad;
      }
    }
  }
  if (out.reachable) {
    const double x = out.posture_distance / config_.rating_scale;
    out.rating = std::exp(-x * x);
  } else {
    char buf[200];
    if (out.table_collisions > 0) {
      std::snprintf(buf, sizeof buf, "all %d IK solutions found (of %d attempts) go through the table",
                    out.table_collisions, out.attempts);
    } else {
      std::snprintf(buf, sizeof buf, "IK did not converge in %d attempts (best residual %.3f m, %.3f rad)",
                    out.attempts, out.position_error, out.orientation_error);
    }
    out.reason = buf;
  }
  return out;
}

}  // namespace gk::host::grasp
