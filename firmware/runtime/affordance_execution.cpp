#include "firmware/runtime/affordance_execution.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "firmware/runtime/conversions.hpp"

namespace gk::fw {
namespace {

using hal::ExploreOutcome;
using hal::ExplorePhase;
using hal::ExploreReason;

constexpr double kCloseSettleS = 0.2;  // every used tip in contact this long (and gripping) ends the close
constexpr double kGripRampS = 0.3;     // a tip's grip force ramps in over this after its contact
constexpr double kDropAfterS = 1.0;    // close: a finger still not touching this long after the grip: dropped
constexpr double kGripReady = 0.7;     // the lift may begin once every used tip's grip is this far in
constexpr double kMaxPalmRateRadS = 1.0;  // palm rotation speed limit
constexpr double kOrientedRad = 0.05;     // orientation reached (~3 deg)
constexpr double kDescendSettleS = 2.0;   // descend: at the grasp pose this long -> close, tips or not
constexpr double kTurnedRad = 0.2;        // orient: the TCP goes down to the clear point within this
constexpr double kOrientTimeS = 4.0;      // orient stage: go on after this when within 2 x kOrientedRad
constexpr double kHoldInsideM = 0.003;    // lift/hold: tips held this far inside where they touched
constexpr double kNeighbourM = 0.03;      // start: neighbour finger targets this far from a single finger's
constexpr double kReshapeGainPerS = 4.0;  // reshape: P gain of the PD reference towards the recorded shape
constexpr double kRefThereRad = 0.01;     // reshape: the reference is at the shape within this
constexpr double kReshapeSettleS = 1.0;   // reshape: go on this long after the reference got there

Vec3 p_law(const Vec3& x, const Vec3& goal, double gain_per_s, double max_speed) {
  Vec3 v = gain_per_s * (goal - x);
  const double n = v.norm();
  if (n > max_speed && n > 0.0) v *= max_speed / n;
  return v;
}

bool inside(const Vec3& x, const ExploreParams& p) {
  for (int k = 0; k < 3; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (!(x(k) >= p.workspace_min_m[ks] && x(k) <= p.workspace_max_m[ks])) return false;
  }
  return true;
}

// Rotation vector of R_goal * R^T (base frame), |.| = the angle.
Vec3 rotation_error(const Mat3& goal, const Mat3& now) {
  const Eigen::AngleAxisd e(Mat3(goal * now.transpose()));
  return e.axis() * e.angle();
}

// How long `cond` has held (s), tracked in `since_ns` (-1 while false); -1 when false now.
double true_for_s(bool cond, TimeNs now_ns, TimeNs& since_ns) {
  if (!cond) {
    since_ns = -1;
    return -1.0;
  }
  if (since_ns < 0) since_ns = now_ns;
  return to_seconds(now_ns - since_ns);
}

// Fingertip positions in the palm frame (palm rotation R, origin p, base frame).
std::array<Vec3, kHandFingers> in_palm(const Mat3& R, const Vec3& p, const std::array<Vec3, kRcpCount>& x) {
  std::array<Vec3, kHandFingers> tips = zero_array<Vec3, kHandFingers>();
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f)
    tips[f] = R.transpose() * (x[f] - p);
  return tips;
}

// Thumb + a single finger: the other two fingers join on the same face, kNeighbourM either side across the
// approach (the planner drops them when unreachable, the close when they miss).
void widen_single_finger(hal::AffordanceSpec& a) {
  int single = -1;
  int fingers = 0;
  for (int f = 0; f < 3; ++f) {
    if (a.fingers[static_cast<std::size_t>(f)].used) {
      single = f;
      ++fingers;
    }
  }
  if (fingers != 1 || !a.fingers[kThumb].used) return;
  const Vec3 tf = to_vec3(a.fingers[static_cast<std::size_t>(single)].position_m);
  const Vec3 d = to_vec3(a.approach).cross(tf - to_vec3(a.fingers[kThumb].position_m));
  if (d.norm() <= 1e-6) return;
  const Vec3 u = d.normalized() * kNeighbourM;
  int k = 0;
  for (std::size_t f = 0; f < 3; ++f) {
    if (static_cast<int>(f) == single) continue;
    const Vec3 t = tf + (k++ == 0 ? u : Vec3(-u));
    a.fingers[f].position_m = {t.x(), t.y(), t.z()};
    a.fingers[f].used = true;
  }
}

ExecutionTransition fail(ExploreReason reason) {
  ExecutionTransition t;
  t.finish = true;
  t.outcome = ExploreOutcome::kFailed;
  t.reason = reason;
  t.change_phase = true;
  t.phase = ExplorePhase::kIdle;
  return t;
}

ExecutionTransition go(ExplorePhase p) {
  ExecutionTransition t;
  t.change_phase = true;
  t.phase = p;
  return t;
}

}  // namespace

const char* to_string(ApproachStage s) {
  switch (s) {
    case ApproachStage::kRise:
      return "rise";
    case ApproachStage::kReshape:
      return "reshape";
    case ApproachStage::kPlan:
      return "plan";
    case ApproachStage::kClear:
      return "clear";
    case ApproachStage::kOrient:
      return "orient";
    case ApproachStage::kDescend:
      return "descend";
    case ApproachStage::kDone:
      return "done";
  }
  return "unknown";
}

void AffordanceExecution::configure(const ExploreParams& params, const HandKinematics& hand) {
  params_ = params;
  hand_ = &hand;
  const Mat4& t = hand.config().tcp_to_palm;
  tcp_to_palm_m_ = t.block<3, 3>(0, 0).transpose() * t.block<3, 1>(0, 3);
  held_ = false;
  held_since_ns_ = -1;
  all_touch_since_ns_ = -1;
  lift_height_m_ = 0.0;
  grip_tau_.setZero();
  stage_ = ApproachStage::kPlan;
  have_start_q_ = false;
  reshape_error_rad_ = -1.0;
}

void AffordanceExecution::set_start_shape(const HandJointVec& q) {
  have_start_q_ = q.allFinite();
  if (have_start_q_) start_q_ = q;
}

ExploreReason AffordanceExecution::start(const hal::AffordanceSpec& spec, const Mat4& palm,
                                         const std::array<Vec3, kRcpCount>& x) {
  if (hand_ == nullptr) return ExploreReason::kHandNotReady;
  hal::AffordanceSpec a = spec;
  widen_single_finger(a);
  int used = 0;
  for (const hal::FingerTarget& t : a.fingers) {
    if (!t.used) continue;
    if (!inside(to_vec3(t.position_m), params_)) return ExploreReason::kTargetOutsideWorkspace;
    ++used;
  }
  if (used == 0) return ExploreReason::kNoFingerAssigned;
  if (!params_.arm_enabled) return ExploreReason::kLiftFailed;
  const Mat3 R = palm.block<3, 3>(0, 0);
  const Vec3 p = palm.block<3, 1>(0, 3);
  const std::array<Vec3, kHandFingers> tips = in_palm(R, p, x);
  AffordancePlanConfig& pc = plan_config_;
  pc.opening_m = params_.preshape_offset_m;
  pc.squeeze_m = params_.squeeze_depth_m;
  pc.clearance_m = params_.approach_clearance_m;
  const ExploreReason r = planner_.begin(a, R, tips, *hand_, pc);
  if (r != ExploreReason::kNone) return r;

  affordance_ = a;
  plan_ = planner_.plan();
  start_palm_ = tips;
  const bool reshape = have_start_q_ && params_.reshape_speed_rad_s > 0.0;
  stage_ = reshape ? ApproachStage::kRise : ApproachStage::kPlan;
  const Vec3 tcp = x[kRcpTcp];
  const double top = std::fmax(tcp.z(), params_.workspace_max_m[2]);
  tcp_rise_m_ = Vec3(tcp.x(), tcp.y(), std::fmin(tcp.z() + params_.reshape_rise_m, top));
  ref_there_ns_ = -1;
  reshape_error_rad_ = -1.0;
  stage_start_ns_ = -1;
  descend_there_ns_ = -1;
  last_step_ns_ = -1;
  grip_ramp_ = {};
  grip_tau_.setZero();
  held_ = false;
  held_since_ns_ = -1;
  all_touch_since_ns_ = -1;
  opposed_since_ns_ = -1;
  lift_height_m_ = 0.0;
  return ExploreReason::kNone;
}

void AffordanceExecution::grip(const PotentialFieldControllerInputs& in, const Mat4& palm,
                               const std::array<bool, kHandFingers>& in_contact, double dt_s, bool keep) {
  (void)palm;
  grip_tau_.setZero();
  if (!plan_.opposition) return;  // no opposing thumb: no squeeze to balance
  int fingers = 0;
  for (std::size_t f = 0; f < 3; ++f) fingers += plan_.used[f] ? 1 : 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!plan_.used[f]) continue;
    if (in_contact[f]) {
      grip_ramp_[f] = std::fmin(1.0, grip_ramp_[f] + dt_s / kGripRampS);
    } else if (!keep) {
      grip_ramp_[f] =
          std::fmax(0.0, grip_ramp_[f] - 2.0 * dt_s / kGripRampS);  // closing: fades without contact
    }
    if (grip_ramp_[f] <= 0.0) continue;
    const int fi = static_cast<int>(f);
    // The thumb squeezes with grip_force_n and the other used fingers share it (without the thumb too).
    const double force =
        fi == kThumb ? params_.grip_force_n : params_.grip_force_n / static_cast<double>(fingers);
    const auto b = static_cast<Eigen::Index>(kHandJointsPerFinger * fi);
    const FingerJointVec q = in.hand_q.segment<kHandJointsPerFinger>(b);
    const FingertipKinematics k = hand_->fingertip(fi, q);
    grip_tau_.segment<kHandJointsPerFinger>(b) =
        k.jacobian.transpose() * (grip_ramp_[f] * force * plan_.inward_palm[f]);
  }
}

ExecutionTransition AffordanceExecution::step(ExplorePhase phase, TimeNs now_ns, double elapsed_s,
                                              const Mat4& palm, const std::array<Vec3, kRcpCount>& x,
                                              const PotentialFieldControllerInputs& in,
                                              const std::array<bool, kHandFingers>& in_contact,
                                              const PotentialFieldControllerOutputs* last,
                                              ControllerStepOptions& o) {
  o.run_field = false;
  for (bool& b : o.override_velocity) b = true;
  const Mat3 R = palm.block<3, 3>(0, 0);
  const Vec3 p = palm.block<3, 1>(0, 3);
  const Vec3 tcp = x[kRcpTcp];
  const double kp = params_.tcp_gain_per_s;
  const double dt = last_step_ns_ >= 0 && now_ns > last_step_ns_ ? to_seconds(now_ns - last_step_ns_) : 0.0;
  last_step_ns_ = now_ns;
  const double tol = params_.approach_tolerance_m;
  if (stage_start_ns_ < 0) stage_start_ns_ = now_ns;
  const double stage_s = to_seconds(now_ns - stage_start_ns_);

  // The arm must not press a touching fingertip into the object: the TCP velocity loses its component
  // into the surface at every fingertip contact of the last tick.
  auto tcp_tangential = [&](Vec3 v) {
    if (last == nullptr) return v;
    for (const ContactEstimate& ce : last->contacts) {
      if (!ce.valid) continue;
      const double into = v.dot(ce.normal);
      if (into < 0.0) v -= into * ce.normal;
    }
    return v;
  };
  // Light push of a touching fingertip towards the targets' centroid (no thumb).
  auto push = [&](std::size_t f) -> Vec3 {
    const Vec3 d = plan_.centre_m - x[f];
    const double n = d.norm();
    return n > 1e-6 ? Vec3(d / n * 0.2 * params_.close_speed_m_s) : Vec3(Vec3::Zero());
  };
  const Vec3 rot_err = rotation_error(plan_.palm_rotation, R);
  Vec3 w = kp * rot_err;
  if (w.norm() > kMaxPalmRateRadS) w *= kMaxPalmRateRadS / w.norm();
  // Every RCP moves with the palm (v_tcp, w) plus a P law towards its palm-frame goal.
  auto drive = [&](const Vec3& v_tcp, const Vec3& omega, const std::array<Vec3, kHandFingers>& goal_palm,
                   double tip_speed) {
    o.velocity_m_s[kRcpTcp] = v_tcp;
    o.palm_angular_velocity_rad_s = omega;
    double worst = 0.0;
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
      const Vec3 g = p + R * goal_palm[f];
      o.velocity_m_s[f] = v_tcp + omega.cross(x[f] - tcp) + p_law(x[f], g, kp, tip_speed);
      worst = std::fmax(worst, (x[f] - g).norm());
    }
    return worst;
  };

  switch (phase) {
    case ExplorePhase::kApproach: {
      grip_tau_.setZero();
      if (stage_s > params_.approach_timeout_s) return fail(ExploreReason::kApproachTimeout);  // per stage
      auto next = [&](ApproachStage s) {
        stage_ = s;
        stage_start_ns_ = now_ns;
      };
      switch (stage_) {
        case ApproachStage::kRise: {
          // Straight up, the fingertips rigid with the palm.
          const Vec3 v = p_law(tcp, tcp_rise_m_, kp, params_.tcp_max_speed_m_s);
          (void)drive(v, Vec3::Zero(), start_palm_, params_.fingertip_max_speed_m_s);
          if ((tcp - tcp_rise_m_).norm() <= tol) next(ApproachStage::kReshape);
          return {};
        }
        case ApproachStage::kReshape: {
          // Joint space: the PD reference moves to the kStart shape; the TCP holds, the tips go with it.
          const Vec3 v = p_law(tcp, tcp_rise_m_, kp, params_.tcp_max_speed_m_s);
          o.velocity_m_s[kRcpTcp] = v;
          for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) o.velocity_m_s[f] = v;
          o.palm_angular_velocity_rad_s = Vec3::Zero();
          const HandJointVec ref = last != nullptr ? last->hand_q_ref : in.hand_q;
          const double lim = params_.reshape_speed_rad_s;
          o.override_hand_qdot = true;
          o.hand_qdot = (kReshapeGainPerS * (start_q_ - ref)).cwiseMax(-lim).cwiseMin(lim);
          const double err = (in.hand_q - start_q_).cwiseAbs().maxCoeff();
          const bool ref_there = (ref - start_q_).cwiseAbs().maxCoeff() <= kRefThereRad;
          const bool settled = true_for_s(ref_there, now_ns, ref_there_ns_) >= kReshapeSettleS;
          if (err > params_.reshape_tolerance_rad && !settled) return {};
          reshape_error_rad_ = err;
          // Plan again from the fingertips in the recorded shape.
          const std::array<Vec3, kHandFingers> tips = in_palm(R, p, x);
          const ExploreReason r = planner_.begin(affordance_, R, tips, *hand_, plan_config_);
          if (r != ExploreReason::kNone) return fail(r);
          plan_ = planner_.plan();
          start_palm_ = tips;
          o.hand_qdot.setZero();
          next(ApproachStage::kPlan);
          return {};
        }
        case ApproachStage::kPlan: {
          // The hand holds still while the palm search runs, kPlanCandidatesPerTick candidates a tick.
          (void)drive(Vec3::Zero(), Vec3::Zero(), start_palm_, params_.fingertip_max_speed_m_s);
          if (!planner_.step(kPlanCandidatesPerTick)) return {};
          plan_ = planner_.plan();
          if (plan_.reason != ExploreReason::kNone) return fail(plan_.reason);
          tcp_goal_m_ = plan_.palm_position_m - plan_.palm_rotation * tcp_to_palm_m_;
          const double back = params_.approach_standoff_m + (plan_.opposition ? kClearM : 0.0);
          tcp_clear_m_ = tcp_goal_m_ - plan_.approach * back;
          next(ApproachStage::kClear);
          return {};
        }
        case ApproachStage::kClear: {
          // Never down in the hand's start shape (its fingertips would land on the object's top): rise
          // first when below the clear point, else go across at the present height; the orient stage
          // goes down.
          const bool below = tcp.z() < tcp_clear_m_.z() - tol;
          const Vec3 goal = below ? Vec3(tcp.x(), tcp.y(), tcp_clear_m_.z())
                                  : Vec3(tcp_clear_m_.x(), tcp_clear_m_.y(), tcp.z());
          const Vec3 v = tcp_tangential(p_law(tcp, goal, kp, params_.tcp_max_speed_m_s));
          (void)drive(v, Vec3::Zero(), start_palm_, params_.fingertip_max_speed_m_s);
          if (!below && (tcp - goal).norm() <= tol) next(ApproachStage::kOrient);
          return {};
        }
        case ApproachStage::kOrient: {
          // Down to the clear point only once nearly turned (kTurnedRad).
          const Vec3 goal = rot_err.norm() > kTurnedRad ? Vec3(tcp_clear_m_.x(), tcp_clear_m_.y(),
                                                               std::fmax(tcp.z(), tcp_clear_m_.z()))
                                                        : tcp_clear_m_;
          const Vec3 v = p_law(tcp, goal, kp, params_.tcp_max_speed_m_s);
          const double tips = drive(v, w, plan_.open_palm, params_.fingertip_max_speed_m_s);
          const double e = rot_err.norm();
          const bool there = (tcp - tcp_clear_m_).norm() <= tol;
          if (there && ((e <= kOrientedRad && tips <= 2.0 * tol) ||
                        (stage_s > kOrientTimeS && e <= 2.0 * kOrientedRad))) {
            next(ApproachStage::kDescend);
          }
          return {};
        }
        case ApproachStage::kDescend:
        case ApproachStage::kDone: {
          const Vec3 v = tcp_tangential(p_law(tcp, tcp_goal_m_, kp, params_.tcp_max_speed_m_s));
          const double tips = drive(v, w, plan_.open_palm, params_.fingertip_max_speed_m_s);
          // A fingertip that does not reach its open goal (stuck after exploration) does not hold the
          // close up for more than kDescendSettleS once the hand is there: the close drives it on.
          const bool there = (tcp - tcp_goal_m_).norm() <= 0.5 * tol;
          const double there_s = true_for_s(there, now_ns, descend_there_ns_);
          if (there && (tips <= 2.0 * tol || there_s >= kDescendSettleS)) {
            stage_ = ApproachStage::kDone;
            return go(ExplorePhase::kClose);
          }
          return {};
        }
      }
      return {};
    }
    case ExplorePhase::kClose: {
      const Vec3 v = tcp_tangential(p_law(tcp, tcp_goal_m_, kp, params_.tcp_max_speed_m_s));
      o.velocity_m_s[kRcpTcp] = v;
      o.palm_angular_velocity_rad_s = w;
      bool all = true;
      bool gripping = true;
      for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
        const Vec3 rigid = v + w.cross(x[f] - tcp);
        if (!plan_.used[f]) {
          o.velocity_m_s[f] =
              rigid + p_law(x[f], p + R * plan_.open_palm[f], kp, params_.fingertip_max_speed_m_s);
          continue;
        }
        if (in_contact[f]) {
          // Stops advancing; the grip torque squeezes (without the thumb: a light push towards the centre
          // keeps the PD reference squeezing).
          o.velocity_m_s[f] = plan_.opposition ? rigid : Vec3(rigid + push(f));
        } else {
          all = false;
          o.velocity_m_s[f] = rigid + p_law(x[f], p + R * plan_.squeeze_palm[f], kp, params_.close_speed_m_s);
        }
        gripping = gripping && (!plan_.opposition || grip_ramp_[f] >= kGripReady);
      }
      grip(in, palm, in_contact, dt, false);
      true_for_s(all, now_ns, all_touch_since_ns_);
      // The thumb and at least one finger gripping: a finger that has not touched kDropAfterS later is
      // dropped (its target is off the object as it lies now) and the lift goes on with the rest.
      bool opposed = plan_.opposition && in_contact[kThumb] && grip_ramp_[kThumb] >= kGripReady;
      bool one_finger = false;
      for (std::size_t f = 0; f < 3; ++f)
        one_finger = one_finger || (plan_.used[f] && in_contact[f] && grip_ramp_[f] >= kGripReady);
      opposed = opposed && one_finger;
      const double opposed_s = true_for_s(opposed, now_ns, opposed_since_ns_);
      if (!all && opposed_s >= kDropAfterS) {
        for (std::size_t f = 0; f < 3; ++f) {
          if (plan_.used[f] && !in_contact[f]) {
            plan_.used[f] = false;
            plan_.dropped = static_cast<std::uint8_t>(plan_.dropped | (1u << f));
          }
        }
        all = true;
        gripping = true;
        all_touch_since_ns_ = now_ns - from_seconds(kCloseSettleS);
      }
      if (all && gripping && to_seconds(now_ns - all_touch_since_ns_) >= kCloseSettleS) {
        lift_z0_m_ = tcp.z();
        lift_height_m_ = 0.0;
        for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
          hold_palm_[f] = plan_.used[f]
                              ? Vec3(R.transpose() * (x[f] - p) + kHoldInsideM * plan_.inward_palm[f])
                              : plan_.open_palm[f];
        }
        return go(ExplorePhase::kLift);
      }
      if (elapsed_s > params_.close_timeout_s) return fail(ExploreReason::kCloseTimeout);
      return {};
    }
    case ExplorePhase::kLift:
    case ExplorePhase::kHold: {
      const bool lifting = phase == ExplorePhase::kLift;
      const Vec3 up = lifting ? Vec3(0.0, 0.0, params_.lift_speed_m_s) : Vec3(Vec3::Zero());
      (void)drive(up, w, hold_palm_, params_.fingertip_max_speed_m_s);
      if (!plan_.opposition) {
        for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
          if (plan_.used[f]) o.velocity_m_s[f] = up + push(f);
        }
      }
      grip(in, palm, in_contact, dt, true);
      // The grasp holds while the thumb (if used) and at least one other used finger touch: a finger that
      // slips off alone is tolerated (ExploreStatus::fingers_in_contact shows it).
      bool thumb_ok = !plan_.used[kThumb] || in_contact[kThumb];
      bool finger_ok = false;
      for (std::size_t f = 0; f < 3; ++f) finger_ok = finger_ok || (plan_.used[f] && in_contact[f]);
      if (!plan_.used[0] && !plan_.used[1] && !plan_.used[2]) finger_ok = true;
      lift_height_m_ = tcp.z() - lift_z0_m_;
      if (!(thumb_ok && finger_ok) && !held_) {
        ExecutionTransition t = go(ExplorePhase::kIdle);
        t.finish = true;
        t.outcome = ExploreOutcome::kLost;
        grip_tau_.setZero();
        return t;
      }
      if (lifting && lift_height_m_ >= affordance_.lift_height_m) {
        held_since_ns_ = now_ns;
        return go(ExplorePhase::kHold);
      }
      if (lifting && elapsed_s > params_.lift_timeout_s) return fail(ExploreReason::kLiftFailed);
      if (!lifting && !held_ && to_seconds(now_ns - held_since_ns_) >= params_.hold_time_s) {
        held_ = true;
        ExecutionTransition t;
        t.finish = true;
        t.outcome = ExploreOutcome::kHeld;
        return t;
      }
      return {};
    }
    default:
      grip_tau_.setZero();
      return {};
  }
}

}  // namespace gk::fw
