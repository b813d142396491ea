#pragma once
// Damped-least-squares inverse kinematics with adaptive damping and joint limits.
//
// Each iteration:  e = pose_error(target, FK(q)), clipped to a maximum task step;
//   dq = W J^T (J W J^T + lambda^2 I)^-1 e,
// where lambda^2 grows smoothly from damping_min^2 to damping_min^2 + damping_max^2 as the smallest singular
// value of J W^(1/2) falls below singular_threshold (Nakamura-Hanafusa / Maciejewski adaptive damping), and
// scaled by min(1, |e| / damping_error_ref_m)^2 so that it fades near the solution (fast final convergence
// even close to a singularity; error-dependent damping as in Sugihara's LM method), and
// W = diag(w_i) is 1 except for joints inside `limit_margin_rad` of a limit and moving towards it, whose
// weight falls quadratically to 0 at the limit (limit avoidance: the other joints take over the motion).
// dq is scaled to |dq|_inf <= max_joint_step_rad, and q is clamped to [q_min, q_max] after every step.
//
// Termination: converged (position and orientation errors below tolerance), stalled (the best error did not
// improve by stall_improvement for stall_iterations: the pose is unreachable, best effort returned), or the
// iteration budget (config.max_iterations <= kIkMaxIterations per attempt, at most 1 + restarts attempts
// from a fixed table of seeds). The result always carries the best q seen, which is within the limits.
//
// Deterministic: same inputs give bit-identical outputs. Units: m, rad.
// Ownership: a value type owning its Config (with a copy of the kinematics).
// Real-time: solve() is @rt_safe and bounded: at most kIkMaxIterations * (1 + kIkMaxRestarts) iterations of
// FK + Jacobian + a 6x6 symmetric eigenvalue and LDLT solve (see bench_fw_control for the cost). No heap.

#include <array>
#include <cstdint>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/control/math_types.hpp"
#include "hal/base/status.hpp"

namespace gk::fw {

inline constexpr int kIkMaxIterations = 200;
inline constexpr int kIkMaxRestarts = 4;

struct IkConfig {
  ArmKinematicsConfig kinematics = ArmKinematicsConfig::ur5();
  JointVec q_min = JointVec::Constant(-2.0 * 3.14159265358979323846);
  JointVec q_max = JointVec::Constant(2.0 * 3.14159265358979323846);
  int max_iterations = 100;  // per attempt, 1..kIkMaxIterations
  int restarts = 0;          // extra attempts from the fixed seed table, 0..kIkMaxRestarts
  double position_tolerance_m = 1e-5;
  double orientation_tolerance_rad = 1e-5;
  double damping_min = 1e-4;          // always-on damping (keeps the solve well posed)
  double damping_max = 0.08;          // extra damping at a singularity
  double singular_threshold = 0.06;   // sigma_min below which damping ramps in
  double damping_error_ref_m = 0.02;  // singular damping fades as (error / ref)^2 below this error
  double max_joint_step_rad = 0.4;    // per iteration, infinity norm
  double max_position_step_m = 0.08;  // task-space error clip per iteration
  double max_orientation_step_rad = 0.5;
  double limit_margin_rad = 0.15;  // soft zone inside each joint limit
  int stall_iterations = 12;
  double stall_improvement = 1e-3;  // relative improvement of the best error that counts as progress
};

enum class IkOutcome : std::uint8_t {
  kConverged = 0,
  kIterationLimit,  // still improving when the budget ran out (status kTimeout)
  kUnreachable,     // stalled above tolerance: outside the workspace or blocked by limits (kOutOfRange)
  kInvalidInput,    // non-finite target or seed, or non-unit quaternion (kInvalid); q = clamped seed
};

const char* to_string(IkOutcome o);

struct IkResult {
  Status status = Status::kInvalid;  // kOk only when converged
  IkOutcome outcome = IkOutcome::kInvalidInput;
  std::uint16_t iterations = 0;  // total over all attempts
  std::uint8_t attempts = 0;
  double position_error_m = 0.0;  // residual of the returned q
  double orientation_error_rad = 0.0;
  JointVec q = JointVec::Zero();  // best effort, within [q_min, q_max]
};

class IkDls {
 public:
  IkDls();  // UR5 defaults
  explicit IkDls(const IkConfig& config);

  // Checks and adopts a config (@rt_unsafe only by convention: call at configure time). kInvalid keeps
  // the old one.
  Status configure(const IkConfig& config);
  const IkConfig& config() const { return config_; }
  const ArmKinematics& kinematics() const { return kinematics_; }

  // Solves for `target` (base frame) starting at `seed`. @rt_safe, bounded (see header comment).
  IkResult solve(const Pose& target, const JointVec& seed) const;
  // Same with an iteration budget below config().max_iterations and no restarts (the per-tick use).
  IkResult solve_bounded(const Pose& target, const JointVec& seed, int max_iterations) const;

  // Clamps q into [q_min, q_max].
  JointVec clamp_to_limits(const JointVec& q) const;
  bool within_limits(const JointVec& q) const;

 private:
  struct Attempt {
    JointVec q;
    double pos_err;
    double rot_err;
    int iterations;
    IkOutcome outcome;
  };
  Attempt run(const Pose& target, const JointVec& seed, int max_iterations) const;
  IkResult finish(const Attempt& a, int iterations, int attempts) const;

  IkConfig config_;
  ArmKinematics kinematics_;
};

}  // namespace gk::fw
