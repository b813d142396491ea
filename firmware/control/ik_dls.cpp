#include "firmware/control/ik_dls.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "hal/base/check.hpp"
#include "hal/base/units.hpp"

namespace gk::fw {
namespace {

constexpr double kOrientationScaleM = 0.1;  // metres per radian when position and rotation errors are summed

double wrap_pi(double a) {
  // One-shot wrap into [-pi, pi] for finite inputs of moderate size (bounded: no loop).
  return std::remainder(a, 2.0 * units::kPi);
}

// Seed table for restarts: q2..q6 of typical UR postures; q1 aims the arm at the target.
constexpr std::array<std::array<double, kNumJoints>, kIkMaxRestarts> kSeeds = {{
    {0.0, -1.2, 1.5, -1.9, -1.5708, 0.0},         // elbow up, wrist down
    {0.0, -1.9, -1.5, -1.2, -1.5708, 0.0},        // elbow down
    {0.0, -1.2, 1.5, -1.9, 1.5708, 0.0},          // wrist flipped
    {units::kPi, -1.9, -1.5, -1.2, 1.5708, 0.0},  // shoulder on the other side
}};

}  // namespace

const char* to_string(IkOutcome o) {
  switch (o) {
    case IkOutcome::kConverged:
      return "converged";
    case IkOutcome::kIterationLimit:
      return "iteration-limit";
    case IkOutcome::kUnreachable:
      return "unreachable";
    case IkOutcome::kInvalidInput:
      return "invalid-input";
  }
  return "unknown";
}

IkDls::IkDls() : kinematics_(config_.kinematics) {}

IkDls::IkDls(const IkConfig& config) : kinematics_(config_.kinematics) {
  (void)configure(config);
}

Status IkDls::configure(const IkConfig& c) {
  if (!c.q_min.allFinite() || !c.q_max.allFinite() || (c.q_min.array() > c.q_max.array()).any()) {
    return Status::kInvalid;
  }
  if (c.max_iterations < 1 || c.max_iterations > kIkMaxIterations) return Status::kInvalid;
  if (c.restarts < 0 || c.restarts > kIkMaxRestarts) return Status::kInvalid;
  if (!(c.position_tolerance_m > 0.0) || !(c.orientation_tolerance_rad > 0.0)) return Status::kInvalid;
  if (!(c.damping_min > 0.0) || !(c.damping_max >= 0.0) || !(c.singular_threshold > 0.0) ||
      !(c.damping_error_ref_m > 0.0)) {
    return Status::kInvalid;
  }
  if (!(c.max_joint_step_rad > 0.0) || !(c.max_position_step_m > 0.0) ||
      !(c.max_orientation_step_rad > 0.0)) {
    return Status::kInvalid;
  }
  if (!(c.limit_margin_rad >= 0.0) || c.stall_iterations < 1 || !(c.stall_improvement >= 0.0)) {
    return Status::kInvalid;
  }
  ArmKinematics k;
  GK_TRY(k.configure(c.kinematics));
  config_ = c;
  kinematics_ = k;
  return Status::kOk;
}

JointVec IkDls::clamp_to_limits(const JointVec& q) const {
  return q.cwiseMax(config_.q_min).cwiseMin(config_.q_max);
}

bool IkDls::within_limits(const JointVec& q) const {
  return q.allFinite() && (q.array() >= config_.q_min.array()).all() &&
         (q.array() <= config_.q_max.array()).all();
}

IkDls::Attempt IkDls::run(const Pose& target, const JointVec& seed, int max_iterations) const {
  const IkConfig& c = config_;
  JointVec q = clamp_to_limits(seed);
  Attempt best{q, 1e300, 1e300, 0, IkOutcome::kIterationLimit};
  double best_norm = 1e300;
  double stall_ref = 1e300;  // best norm at the start of the current stall window
  int since_progress = 0;

  Mat4 t;
  Mat6 j;
  for (int it = 0; it <= max_iterations; ++it) {
    kinematics_.forward_and_jacobian(q, &t, &j);
    Vec6 e = pose_error(target, to_pose(t));
    const double pe = e.head<3>().norm();
    const double re = e.tail<3>().norm();
    const double norm = pe + kOrientationScaleM * re;
    if (norm < best_norm) {
      best_norm = norm;
      best = Attempt{q, pe, re, it, IkOutcome::kIterationLimit};
    }
    if (pe <= c.position_tolerance_m && re <= c.orientation_tolerance_rad) {
      best = Attempt{q, pe, re, it, IkOutcome::kConverged};
      return best;
    }
    if (it == max_iterations) break;

    // Stall detection over a window of iterations.
    if (best_norm < stall_ref * (1.0 - c.stall_improvement)) {
      stall_ref = best_norm;
      since_progress = 0;
    } else if (++since_progress >= c.stall_iterations) {
      best.outcome = IkOutcome::kUnreachable;
      best.iterations = it;
      return best;
    }

    // Clip the task step.
    if (pe > c.max_position_step_m) e.head<3>() *= c.max_position_step_m / pe;
    if (re > c.max_orientation_step_rad) e.tail<3>() *= c.max_orientation_step_rad / re;

    // Weighted, adaptively damped least squares. Pass 0 is unweighted; pass 1 runs only when a joint inside
    // its limit margin would move towards the limit.
    JointVec w = JointVec::Ones();
    JointVec dq = JointVec::Zero();
    for (int pass = 0; pass < 2; ++pass) {
      const Mat6 jw = j * w.asDiagonal();
      const Mat6 a = jw * j.transpose();
      const Eigen::SelfAdjointEigenSolver<Mat6> eig(a, Eigen::EigenvaluesOnly);
      const double sigma_min = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
      double lambda2 = c.damping_min * c.damping_min;
      if (sigma_min < c.singular_threshold) {
        // Singular-value ramp, faded out as the error vanishes so the last iterations are Gauss-Newton.
        const double r = sigma_min / c.singular_threshold;
        const double fade = std::min(1.0, norm / c.damping_error_ref_m);
        lambda2 += (1.0 - r * r) * fade * fade * c.damping_max * c.damping_max;
      }
      const Mat6 m = a + lambda2 * Mat6::Identity();
      const Vec6 y = m.ldlt().solve(e);
      dq = jw.transpose() * y;
      if (pass == 1 || c.limit_margin_rad <= 0.0) break;
      bool reweigh = false;
      for (int i = 0; i < kNumJoints; ++i) {
        const double room = dq(i) > 0.0 ? c.q_max(i) - q(i) : q(i) - c.q_min(i);
        if (dq(i) != 0.0 && room < c.limit_margin_rad) {
          const double r = std::max(0.0, room) / c.limit_margin_rad;
          w(i) = r * r;
          reweigh = true;
        }
      }
      if (!reweigh) break;
    }
    if (!dq.allFinite()) {  // cannot happen with damping_min > 0; keep the best effort if it does
      best.outcome = IkOutcome::kUnreachable;
      best.iterations = it;
      return best;
    }
    const double step = dq.cwiseAbs().maxCoeff();
    if (step > c.max_joint_step_rad) dq *= c.max_joint_step_rad / step;
    q = clamp_to_limits(q + dq);
  }
  best.iterations = max_iterations;
  best.outcome = IkOutcome::kIterationLimit;
  return best;
}

IkResult IkDls::finish(const Attempt& a, int iterations, int attempts) const {
  IkResult r;
  r.outcome = a.outcome;
  r.iterations = static_cast<std::uint16_t>(iterations);
  r.attempts = static_cast<std::uint8_t>(attempts);
  r.position_error_m = a.pos_err;
  r.orientation_error_rad = a.rot_err;
  r.q = a.q;
  switch (a.outcome) {
    case IkOutcome::kConverged:
      r.status = Status::kOk;
      break;
    case IkOutcome::kIterationLimit:
      r.status = Status::kTimeout;
      break;
    case IkOutcome::kUnreachable:
      r.status = Status::kOutOfRange;
      break;
    case IkOutcome::kInvalidInput:
      r.status = Status::kInvalid;
      break;
  }
  return r;
}

IkResult IkDls::solve_bounded(const Pose& target, const JointVec& seed, int max_iterations) const {
  if (!is_valid_pose(target) || !seed.allFinite()) {
    IkResult r;
    r.q = clamp_to_limits(seed.allFinite() ? seed : JointVec::Zero());
    return r;
  }
  const int n = max_iterations < 1
                    ? 1
                    : (max_iterations > config_.max_iterations ? config_.max_iterations : max_iterations);
  const Attempt a = run(target, seed, n);
  return finish(a, a.iterations, 1);
}

IkResult IkDls::solve(const Pose& target, const JointVec& seed) const {
  if (!is_valid_pose(target) || !seed.allFinite()) {
    IkResult r;
    r.q = clamp_to_limits(seed.allFinite() ? seed : JointVec::Zero());
    return r;
  }
  Attempt best = run(target, seed, config_.max_iterations);
  int iterations = best.iterations;
  int attempts = 1;
  const Vec3 rel = target.position - kinematics_.shoulder_position();
  const double azimuth = std::atan2(rel.y(), rel.x()) + units::kPi;  // UR: q1 = 0 points the arm along -x
  for (int k = 0; k < config_.restarts && best.outcome != IkOutcome::kConverged; ++k) {
    JointVec s;
    for (int i = 0; i < kNumJoints; ++i)
      s(i) = kSeeds[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
    s(0) = wrap_pi(s(0) + azimuth);
    const Attempt a = run(target, s, config_.max_iterations);
    iterations += a.iterations;
    ++attempts;
    const double na = a.pos_err + kOrientationScaleM * a.rot_err;
    const double nb = best.pos_err + kOrientationScaleM * best.rot_err;
    if (a.outcome == IkOutcome::kConverged || na < nb) best = a;
  }
  return finish(best, iterations, attempts);
}

}  // namespace gk::fw
