#include "firmware/control/affordance_plan.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace gk::fw {
namespace {

constexpr double kIkDamping = 0.01;    // lambda, m
constexpr double kIkMaxStepRad = 0.3;  // per iteration, per finger (norm)
constexpr int kCoarseZ = 9;            // m_z -0.04 .. 0.12 (kPlanCoarseCandidates / 9 = 7: m_x 0.02 .. 0.14)
constexpr double kCoarseStep = 0.02;
constexpr double kFineStep = 0.007;  // refine: 3 x 3 x 3 around the coarse best
// Among reachable placements prefer the grasp centre kPreferredPalmDistanceM in front of the palm (palm x):
// without this term the search's first zero-residual candidate is the nearest one (m_x ~0.04), which puts
// the palm on a carton's top (safety stop); 1 cm off costs as much as 0.3 mm of residual.
constexpr double kPreferredPalmDistanceM = 0.075;
constexpr double kPalmDistanceWeight = 0.03;

bool finite(const Vec3& v) {
  return v.allFinite();
}

Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Vec3(v / n) : fallback;
}

}  // namespace

FingerIkResult finger_ik(const HandKinematics& hand, int finger, const Vec3& target,
                         const FingerJointVec& seed, int iterations) {
  FingerIkResult r;
  const HandJointVec lo = hand.lower_limits();
  const HandJointVec hi = hand.upper_limits();
  const int base = kHandJointsPerFinger * finger;
  FingerJointVec q = seed;
  for (int j = 0; j < kHandJointsPerFinger; ++j)
    q(j) = std::fmin(std::fmax(q(j), lo(base + j)), hi(base + j));
  for (int it = 0; it < iterations; ++it) {
    const FingertipKinematics k = hand.fingertip(finger, q);
    const Vec3 e = target - k.frame.block<3, 1>(0, 3);
    if (e.norm() < 1e-5) break;
    const Mat3 jjt = k.jacobian * k.jacobian.transpose() + kIkDamping * kIkDamping * Mat3::Identity();
    FingerJointVec dq = k.jacobian.transpose() * jjt.ldlt().solve(e);
    const double n = dq.norm();
    if (n > kIkMaxStepRad) dq *= kIkMaxStepRad / n;
    q += dq;
    for (int j = 0; j < kHandJointsPerFinger; ++j)
      q(j) = std::fmin(std::fmax(q(j), lo(base + j)), hi(base + j));
  }
  r.q = q;
  r.position_m = hand.fingertip_position(finger, q);
  r.residual_m = (target - r.position_m).norm();
  return r;
}

FingerJointVec finger_ik_seed(int finger) {
  FingerJointVec q;
  if (finger == kThumb) {
    q << 1.3, 0.3, 0.9, 0.3;
  } else {
    q << 0.0, 0.6, 0.6, 0.6;
  }
  return q;
}

AffordanceReason AffordancePlanner::begin(const Affordance& a, const Mat3& palm_now,
                                          const std::array<Vec3, kHandFingers>& tips_now_palm,
                                          const HandKinematics& hand, const AffordancePlanConfig& config) {
  hand_ = &hand;
  config_ = config;
  tips_now_palm_ = tips_now_palm;
  stage_ = Stage::kDone;
  index_ = 0;
  evaluated_ = 0;
  AffordancePlan& p = plan_;
  p = AffordancePlan{};
  const double r_tip = hand.config().fingertip_radius_m;
  used_ = 0;
  int used_fingers = 0;
  Vec3 centre = Vec3::Zero();
  Vec3 fingers_centre = Vec3::Zero();
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    p.target_m[f] = a.target_m[f];
    p.used[f] = a.used[f];
    if (!p.used[f]) continue;
    if (!finite(p.target_m[f])) {
      p.reason = AffordanceReason::kInvalidInput;
      return p.reason;
    }
    centre += p.target_m[f];
    ++used_;
    if (static_cast<int>(f) != kThumb) {
      fingers_centre += p.target_m[f];
      ++used_fingers;
    }
  }
  const Vec3 approach_raw = a.approach;
  if (!finite(approach_raw) || approach_raw.norm() < 1e-9) {
    p.reason = AffordanceReason::kInvalidInput;
    return p.reason;
  }
  if (used_ == 0) {
    p.reason = AffordanceReason::kNoFingerAssigned;
    return p.reason;
  }
  centre /= static_cast<double>(used_);
  p.centre_m = centre;
  p.approach = approach_raw.normalized();
  thumb_ = p.used[kThumb];
  const auto th = static_cast<std::size_t>(kThumb);

  // Grasp frame.
  p.opposition = false;
  p.palm_rotation = palm_now;
  if (thumb_ && used_fingers > 0) {
    fingers_centre /= static_cast<double>(used_fingers);
    Vec3 g = fingers_centre - p.target_m[th];
    g -= p.approach * g.dot(p.approach);
    if (g.norm() > 1e-3) {
      p.opposition = true;
      p.grasp_axis = g.normalized();
      Mat3 R;
      R.col(0) = p.approach;
      R.col(2) = p.grasp_axis;
      R.col(1) = p.grasp_axis.cross(p.approach);
      p.palm_rotation = R;
    }
  }
  const Mat3& R = p.palm_rotation;
  // Inward directions (into the object) and the palm-y order of the finger targets.
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!p.used[f]) continue;
    Vec3 in;
    if (p.opposition) {
      in = static_cast<int>(f) == kThumb ? p.grasp_axis : Vec3(-p.grasp_axis);
    } else {
      Vec3 d = centre - p.target_m[f];
      d -= p.approach * d.dot(p.approach);
      in = unit_or(d, p.approach);
    }
    p.inward_palm[f] = R.transpose() * in;
  }
  if (p.opposition) {
    // Re-order the used finger targets by palm y (index at +y): a simple insertion sort over <= 3.
    std::array<std::size_t, 3> slots{};
    std::size_t n = 0;
    for (std::size_t f = 0; f < 3; ++f) {
      if (p.used[f]) slots[n++] = f;
    }
    std::array<Vec3, 3> t{};
    for (std::size_t i = 0; i < n; ++i) t[i] = p.target_m[slots[i]];
    for (std::size_t i = 1; i < n; ++i) {
      for (std::size_t k = i; k > 0 && (R.transpose() * t[k]).y() > (R.transpose() * t[k - 1]).y(); --k) {
        const Vec3 tmp = t[k];
        t[k] = t[k - 1];
        t[k - 1] = tmp;
      }
    }
    for (std::size_t i = 0; i < n; ++i) p.target_m[slots[i]] = t[i];
  }

  // Touch points relative to the centre, palm frame (add m for the palm-frame goal).
  rel_ = zero_array<Vec3, kHandFingers>();
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (p.used[f]) rel_[f] = R.transpose() * (p.target_m[f] - centre) - r_tip * p.inward_palm[f];
  }
  best_ = Vec3(0.08, 0.0, 0.04);
  best_cost_ = 1e9;
  if (!p.opposition) {
    // No thumb: the hand keeps its shape; the used tips' centroid lands clearance_m back along the approach
    // from the targets' centroid.
    Vec3 tips = Vec3::Zero();
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
      if (p.used[f]) tips += tips_now_palm[f] / static_cast<double>(used_);
    }
    best_ = tips + config.clearance_m * (R.transpose() * p.approach);
    stage_ = Stage::kFinish;
  } else {
    stage_ = Stage::kCoarse;
  }
  p.reason = AffordanceReason::kNone;
  return p.reason;
}

double AffordancePlanner::cost(const Vec3& m, std::array<FingerIkResult, kHandFingers>* out) const {
  double c = 0.0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!plan_.used[f]) continue;
    const int fi = static_cast<int>(f);
    const FingerIkResult ik = finger_ik(*hand_, fi, rel_[f] + m, finger_ik_seed(fi));
    if (out) (*out)[f] = ik;
    c += (fi == kThumb ? 2.0 : 1.0) * ik.residual_m;
  }
  return c + kPalmDistanceWeight * std::fabs(m.x() - kPreferredPalmDistanceM);
}

void AffordancePlanner::consider(const Vec3& m) {
  const double c = cost(m, nullptr);
  if (c < best_cost_) {
    best_cost_ = c;
    best_ = m;
  }
}

bool AffordancePlanner::step(int max_candidates) {
  for (int n = 0; n < max_candidates && stage_ != Stage::kDone; ++n) {
    ++evaluated_;
    if (stage_ == Stage::kCoarse) {
      const int ix = index_ / kCoarseZ;
      const int iz = index_ % kCoarseZ;
      consider(Vec3(0.02 + kCoarseStep * ix, 0.0, -0.04 + kCoarseStep * iz));
      if (++index_ >= kPlanCoarseCandidates) {
        coarse_ = best_;
        index_ = 0;
        stage_ = Stage::kFine;
      }
    } else if (stage_ == Stage::kFine) {
      const int ix = index_ / 9 - 1;
      const int iy = (index_ / 3) % 3 - 1;
      const int iz = index_ % 3 - 1;
      consider(coarse_ + kFineStep * Vec3(ix, iy, iz));
      if (++index_ >= kPlanFineCandidates) stage_ = Stage::kFinish;
    } else {
      finish();
      stage_ = Stage::kDone;
    }
  }
  return stage_ == Stage::kDone;
}

void AffordancePlanner::finish() {
  AffordancePlan& p = plan_;
  const HandKinematics& hand = *hand_;
  std::array<FingerIkResult, kHandFingers> ik{};
  (void)cost(best_, &ik);
  const Mat3& R = p.palm_rotation;
  p.centre_in_palm_m = best_;
  p.palm_position_m = p.centre_m - R * best_;

  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!p.used[f]) continue;
    p.residual_m[f] = ik[f].residual_m;
    if (p.opposition && ik[f].residual_m > config_.reach_tolerance_m) {
      p.used[f] = false;
      p.dropped = static_cast<std::uint8_t>(p.dropped | (1u << f));
    }
  }
  const auto th = static_cast<std::size_t>(kThumb);
  int left_fingers = 0;
  for (std::size_t f = 0; f < 3; ++f) left_fingers += p.used[f] ? 1 : 0;
  if ((thumb_ && !p.used[th]) || (p.opposition && left_fingers == 0) || (!thumb_ && left_fingers == 0)) {
    p.reason = AffordanceReason::kTargetUnreachable;
    return;
  }
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    const int fi = static_cast<int>(f);
    if (p.used[f]) {
      // With the thumb the reached point (within reach_tolerance_m); without, the wanted one (best effort).
      p.touch_palm[f] = p.opposition ? ik[f].position_m : Vec3(rel_[f] + best_);
      // The open goal lies opening_m out along the face normal; for a tip that pushes up (on a bottom
      // face) that would be under the table, so it opens back along the approach instead.
      const Vec3 inward_base = R * p.inward_palm[f];
      const Vec3 out_palm =
          inward_base.z() > 0.5 ? Vec3(-(R.transpose() * p.approach)) : Vec3(-p.inward_palm[f]);
      const FingerIkResult open =
          finger_ik(hand, fi, p.touch_palm[f] + config_.opening_m * out_palm, ik[f].q);
      p.open_palm[f] = open.position_m;
      p.squeeze_palm[f] = p.touch_palm[f] + config_.squeeze_m * p.inward_palm[f];
    } else if (fi != kThumb) {
      // Straight (clear of the object) unless the fingers point down (a handle gripped from the side,
      // thumb on top): straight they would reach the table, so they curl into a fist.
      FingerJointVec q = FingerJointVec::Zero();
      if (p.opposition && p.grasp_axis.z() < -0.5) q << 0.0, 1.4, 1.5, 1.4;
      p.open_palm[f] = p.touch_palm[f] = p.squeeze_palm[f] = hand.fingertip_position(fi, q);
    } else {
      p.open_palm[f] = p.touch_palm[f] = p.squeeze_palm[f] = tips_now_palm_[f];
    }
  }
}

AffordancePlan plan_affordance(const Affordance& a, const Mat3& palm_now,
                               const std::array<Vec3, kHandFingers>& tips_now_palm,
                               const HandKinematics& hand, const AffordancePlanConfig& config) {
  AffordancePlanner planner;
  if (planner.begin(a, palm_now, tips_now_palm, hand, config) == AffordanceReason::kNone) {
    (void)planner.step(kPlanMaxCandidates);
  }
  return planner.plan();
}

}  // namespace gk::fw
