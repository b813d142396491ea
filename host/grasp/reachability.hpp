#pragma once
// Reachability of gripper poses by the arm (the fifth planner filter): inverse kinematics from the natural
// posture and from seeded random restarts, rated by the distance of the solution to the natural posture.
//
// Arm model: firmware/control's ArmKinematics / IkDls (UR5 DH table: d1 = 0.089159, a2 = -0.425,
// a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823; damped-least-squares steps, i.e. a damped
// Jacobian pseudo-inverse), reused, not copied. The arm base is placed at `base_in_world`; the tool
// transform is flange -> TCP = translation(0, 0, tcp_offset) (the gripper frame convention of
// grasp_hypothesis.hpp has z along the flange axis).
//
// Determinism: every solve uses the same restart sequence (std::mt19937 seeded with `seed`, restarts
// uniform in [-pi, pi]^6), so a pose's result does not depend on what was solved before.
// Cost: (1 + restarts) IK attempts of at most max_iterations steps each; ~0.1-1 ms per pose.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "firmware/control/ik_dls.hpp"

namespace gk::host::grasp {

struct ReachabilityConfig {
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  double tcp_offset = 0.15;  // m, flange -> TCP along the flange z axis
  int restarts = 8;          // random restarts after the natural-posture seed
  std::uint32_t seed = 1;
  // Natural posture (rad): elbow up, tool pointing down, reaching out along the base's +x axis (its
  // TCP is at about (0.49, 0.11, 0.28) m in the base frame with tcp_offset 0.15).
  std::array<double, 6> natural_posture = {3.14159265358979, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  std::array<double, 6> posture_weights = {1.0, 1.0, 1.0, 0.5, 0.5, 0.25};
  double rating_scale = 1.5;            // rad: rating = exp(-(distance / rating_scale)^2)
  double position_tolerance = 1e-4;     // m
  double orientation_tolerance = 1e-3;  // rad
  int max_iterations = 100;             // per attempt (<= gk::fw::kIkMaxIterations)
  bool stop_at_first = false;           // stop at the first converged attempt (faster, less natural)
  // Support plane z (world up = +z): a solution whose joint frames 1..6 (shoulder .. flange) are not
  // at least table_clearance above it, or whose TCP is below it, does not count (the arm would go
  // through the table).
  std::optional<double> table_z;
  double table_clearance = 0.02;  // m
};

struct ReachResult {
  bool reachable = false;
  std::array<double, 6> q{};       // best converged solution (or best effort when unreachable)
  double posture_distance = 0.0;   // rad, weighted, angles wrapped to [-pi, pi]
  double rating = 0.0;             // (0, 1] when reachable, 0 otherwise
  double position_error = 0.0;     // m, of q
  double orientation_error = 0.0;  // rad, of q
  int attempts = 0;
  int converged_attempts = 0;
  int table_collisions = 0;  // converged attempts discarded by the table check
  std::string reason;        // why not reachable
};

class Reachability {
 public:
  explicit Reachability(const ReachabilityConfig& config = {});
  const ReachabilityConfig& config() const { return config_; }

  // TCP pose in the world frame.
  ReachResult solve(const Eigen::Isometry3d& tcp_in_world) const;

  // Weighted joint-space distance (rad) of q to the natural posture.
  double posture_distance(const std::array<double, 6>& q) const;

 private:
  ReachabilityConfig config_;
  gk::fw::IkDls ik_;
};

}  // namespace gk::host::grasp
