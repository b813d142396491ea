#include "firmware/control/affordance_execution.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace gk::fw {
namespace {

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

bool inside(const Vec3& x, const AffordanceExecutionConfig& c) {
  for (int k = 0; k < 3; ++k) {
    if (!(x(k) >= c.workspace_min_m(k) && x(k) <= c.workspace_max_m(k))) return false;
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
void widen_single_finger(Affordance& a) {
  int single = -1;
  int fingers = 0;
  for (int f = 0; f < 3; ++f) {
    if (a.used[static_cast<std::size_t>(f)]) {
      single = f;
      ++fingers;
    }
  }
  if (fingers != 1 || !a.used[kThumb]) return;
  const Vec3 tf = a.target_m[static_cast<std::size_t>(single)];
  const Vec3 d = a.approach.cross(tf - a.target_m[kThumb]);
  if (d.norm() <= 1e-6) return;
  const Vec3 u = d.normalized() * kNeighbourM;
  int k = 0;
  for (std::size_t f = 0; f < 3; ++f) {
    if (static_cast<int>(f) == single) continue;
    a.target_m[f] = tf + (k++ == 0 ? u : Vec3(-u));
    a.used[f] = true;
  }
}

ExecutionTransition fail(AffordanceReason reason) {
  ExecutionTransition t;
  t.finish = true;
  t.outcome = ExecutionOutcome::kFailed;
  t.reason = reason;
  t.change_phase = true;
  t.phase = ExecutionPhase::kIdle;
  return t;
}

ExecutionTransition go(ExecutionPhase p) {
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

void AffordanceExecution::configure(const AffordanceExecutionConfig& config, const HandKinematics& hand) {
  config_ = config;
  hand_ = &hand;
  const Mat4& t = hand.config().tcp_to_palm;
  tcp_to_palm_m_ = t.block<3, 3>(0, 0).transpose() * t.block<3, 1>(0, 3);
  s_.held = false;
  s_.held_since_ns = -1;
  s_.all_touch_since_ns = -1;
  s_.lift_height_m = 0.0;
  s_.grip_tau.setZero();
  s_.stage = ApproachStage::kPlan;
  s_.have_start_q = false;
  s_.reshape_error_rad = -1.0;
}

void AffordanceExecution::set_start_shape(const HandJointVec& q) {
  s_.have_start_q = q.allFinite();
  if (s_.have_start_q) s_.start_q = q;
}

AffordanceReason AffordanceExecution::start(const Affordance& affordance, const Mat4& palm,
                                            const std::array<Vec3, kRcpCount>& x) {
  if (hand_ == nullptr) return AffordanceReason::kNotConfigured;
  Affordance a = affordance;
  widen_single_finger(a);
  int used = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!a.used[f]) continue;
    if (!inside(a.target_m[f], config_)) return AffordanceReason::kTargetOutsideWorkspace;
    ++used;
  }
  if (used == 0) return AffordanceReason::kNoFingerAssigned;
  if (!config_.arm_enabled) return AffordanceReason::kLiftFailed;
  const Mat3 R = palm.block<3, 3>(0, 0);
  const Vec3 p = palm.block<3, 1>(0, 3);
  const std::array<Vec3, kHandFingers> tips = in_palm(R, p, x);
  const AffordanceReason r = s_.planner.begin(a, R, tips, *hand_, config_.plan);
  if (r != AffordanceReason::kNone) return r;

  s_.affordance = a;
  s_.plan = s_.planner.plan();
  s_.start_palm = tips;
  const bool reshape = s_.have_start_q && config_.reshape_speed_rad_s > 0.0;
  s_.stage = reshape ? ApproachStage::kRise : ApproachStage::kPlan;
  const Vec3 tcp = x[kRcpTcp];
  const double top = std::fmax(tcp.z(), config_.workspace_max_m.z());
  s_.tcp_rise_m = Vec3(tcp.x(), tcp.y(), std::fmin(tcp.z() + config_.reshape_rise_m, top));
  s_.ref_there_ns = -1;
  s_.reshape_error_rad = -1.0;
  s_.stage_start_ns = -1;
  s_.descend_there_ns = -1;
  s_.last_step_ns = -1;
  s_.grip_ramp = {};
  s_.grip_tau.setZero();
  s_.held = false;
  s_.held_since_ns = -1;
  s_.all_touch_since_ns = -1;
  s_.opposed_since_ns = -1;
  s_.lift_height_m = 0.0;
  return AffordanceReason::kNone;
}

void AffordanceExecution::grip(const ExecutionTick& t, bool keep) {
  const AffordancePlan& plan = s_.plan;
  s_.grip_tau.setZero();
  if (!plan.opposition) return;  // no opposing thumb: no squeeze to balance
  int fingers = 0;
  for (std::size_t f = 0; f < 3; ++f) fingers += plan.used[f] ? 1 : 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (!plan.used[f]) continue;
    double& ramp = s_.grip_ramp[f];
    if (t.in_contact[f]) {
      ramp = std::fmin(1.0, ramp + t.dt_s / kGripRampS);
    } else if (!keep) {
      ramp = std::fmax(0.0, ramp - 2.0 * t.dt_s / kGripRampS);  // closing: fades without contact
    }
    if (ramp <= 0.0) continue;
    const int fi = static_cast<int>(f);
    // The thumb squeezes with grip_force_n and the other used fingers share it (without the thumb too).
    const double force =
        fi == kThumb ? config_.grip_force_n : config_.grip_force_n / static_cast<double>(fingers);
    const auto b = static_cast<Eigen::Index>(kHandJointsPerFinger * fi);
    const FingerJointVec q = t.in.hand_q.segment<kHandJointsPerFinger>(b);
    const FingertipKinematics k = hand_->fingertip(fi, q);
    s_.grip_tau.segment<kHandJointsPerFinger>(b) =
        k.jacobian.transpose() * (ramp * force * plan.inward_palm[f]);
  }
}

ExecutionTick AffordanceExecution::begin_tick(TimeNs now_ns, double elapsed_s, const Mat4& palm,
                                              const std::array<Vec3, kRcpCount>& x,
                                              const PotentialFieldControllerInputs& in,
                                              const std::array<bool, kHandFingers>& in_contact,
                                              const PotentialFieldControllerOutputs* last) {
  ExecutionTick t;
  t.now_ns = now_ns;
  t.elapsed_s = elapsed_s;
  t.palm_rotation = palm.block<3, 3>(0, 0);
  t.palm_origin_m = palm.block<3, 1>(0, 3);
  t.x = x;
  t.in = in;
  t.in_contact = in_contact;
  t.last = last;
  t.dt_s = s_.last_step_ns >= 0 && now_ns > s_.last_step_ns ? to_seconds(now_ns - s_.last_step_ns) : 0.0;
  s_.last_step_ns = now_ns;
  if (s_.stage_start_ns < 0) s_.stage_start_ns = now_ns;
  t.stage_s = to_seconds(now_ns - s_.stage_start_ns);
  t.rotation_error = rotation_error(s_.plan.palm_rotation, t.palm_rotation);
  Vec3 w = config_.tcp_gain_per_s * t.rotation_error;
  if (w.norm() > kMaxPalmRateRadS) w *= kMaxPalmRateRadS / w.norm();
  t.palm_rate_rad_s = w;
  return t;
}

void AffordanceExecution::next(ApproachStage stage, TimeNs now_ns) {
  s_.stage = stage;
  s_.stage_start_ns = now_ns;
}

double AffordanceExecution::drive(const ExecutionTick& t, const Vec3& v_tcp, const Vec3& omega,
                                  const std::array<Vec3, kHandFingers>& goal_palm, double tip_speed,
                                  ControllerStepOptions& o) const {
  const Vec3& tcp = t.x[kRcpTcp];
  o.velocity_m_s[kRcpTcp] = v_tcp;
  o.palm_angular_velocity_rad_s = omega;
  double worst = 0.0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    const Vec3 g = t.palm_origin_m + t.palm_rotation * goal_palm[f];
    o.velocity_m_s[f] =
        v_tcp + omega.cross(t.x[f] - tcp) + p_law(t.x[f], g, config_.tcp_gain_per_s, tip_speed);
    worst = std::fmax(worst, (t.x[f] - g).norm());
  }
  return worst;
}

Vec3 AffordanceExecution::tangential(const ExecutionTick& t, Vec3 v) const {
  if (t.last == nullptr) return v;
  for (const ContactEstimate& ce : t.last->contacts) {
    if (!ce.valid) continue;
    const double into = v.dot(ce.normal);
    if (into < 0.0) v -= into * ce.normal;
  }
  return v;
}

Vec3 AffordanceExecution::push(const ExecutionTick& t, std::size_t f) const {
  const Vec3 d = s_.plan.centre_m - t.x[f];
  const double n = d.norm();
  return n > 1e-6 ? Vec3(d / n * 0.2 * config_.close_speed_m_s) : Vec3(Vec3::Zero());
}

ExecutionTransition AffordanceExecution::rise(const ExecutionTick& t, ControllerStepOptions& o) {
  // Straight up, the fingertips rigid with the palm.
  const Vec3& tcp = t.x[kRcpTcp];
  const Vec3 v = p_law(tcp, s_.tcp_rise_m, config_.tcp_gain_per_s, config_.tcp_max_speed_m_s);
  (void)drive(t, v, Vec3::Zero(), s_.start_palm, config_.fingertip_max_speed_m_s, o);
  if ((tcp - s_.tcp_rise_m).norm() <= config_.approach_tolerance_m) next(ApproachStage::kReshape, t.now_ns);
  return {};
}

ExecutionTransition AffordanceExecution::reshape(const ExecutionTick& t, ControllerStepOptions& o) {
  // Joint space: the PD reference moves to the kStart shape; the TCP holds, the tips go with it.
  const Vec3& tcp = t.x[kRcpTcp];
  const Vec3 v = p_law(tcp, s_.tcp_rise_m, config_.tcp_gain_per_s, config_.tcp_max_speed_m_s);
  o.velocity_m_s[kRcpTcp] = v;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) o.velocity_m_s[f] = v;
  o.palm_angular_velocity_rad_s = Vec3::Zero();
  const HandJointVec ref = t.last != nullptr ? t.last->hand_q_ref : t.in.hand_q;
  const double lim = config_.reshape_speed_rad_s;
  o.override_hand_qdot = true;
  o.hand_qdot = (kReshapeGainPerS * (s_.start_q - ref)).cwiseMax(-lim).cwiseMin(lim);
  const double err = (t.in.hand_q - s_.start_q).cwiseAbs().maxCoeff();
  const bool ref_there = (ref - s_.start_q).cwiseAbs().maxCoeff() <= kRefThereRad;
  const bool settled = true_for_s(ref_there, t.now_ns, s_.ref_there_ns) >= kReshapeSettleS;
  if (err > config_.reshape_tolerance_rad && !settled) return {};
  s_.reshape_error_rad = err;
  // Plan again from the fingertips in the recorded shape.
  const std::array<Vec3, kHandFingers> tips = in_palm(t.palm_rotation, t.palm_origin_m, t.x);
  const AffordanceReason r = s_.planner.begin(s_.affordance, t.palm_rotation, tips, *hand_, config_.plan);
  if (r != AffordanceReason::kNone) return fail(r);
  s_.plan = s_.planner.plan();
  s_.start_palm = tips;
  o.hand_qdot.setZero();
  next(ApproachStage::kPlan, t.now_ns);
  return {};
}

ExecutionTransition AffordanceExecution::plan_palm(const ExecutionTick& t, ControllerStepOptions& o) {
  // The hand holds still while the palm search runs, kPlanCandidatesPerTick candidates a tick.
  (void)drive(t, Vec3::Zero(), Vec3::Zero(), s_.start_palm, config_.fingertip_max_speed_m_s, o);
  if (!s_.planner.step(kPlanCandidatesPerTick)) return {};
  s_.plan = s_.planner.plan();
  if (s_.plan.reason != AffordanceReason::kNone) return fail(s_.plan.reason);
  s_.tcp_goal_m = s_.plan.palm_position_m - s_.plan.palm_rotation * tcp_to_palm_m_;
  const double back = config_.approach_standoff_m + (s_.plan.opposition ? kClearM : 0.0);
  s_.tcp_clear_m = s_.tcp_goal_m - s_.plan.approach * back;
  next(ApproachStage::kClear, t.now_ns);
  return {};
}

ExecutionTransition AffordanceExecution::clear(const ExecutionTick& t, ControllerStepOptions& o) {
  // Never down in the hand's start shape (its fingertips would land on the object's top): rise first when
  // below the clear point, else go across at the present height; the orient stage goes down.
  const Vec3& tcp = t.x[kRcpTcp];
  const double tol = config_.approach_tolerance_m;
  const bool below = tcp.z() < s_.tcp_clear_m.z() - tol;
  const Vec3 goal = below ? Vec3(tcp.x(), tcp.y(), s_.tcp_clear_m.z())
                          : Vec3(s_.tcp_clear_m.x(), s_.tcp_clear_m.y(), tcp.z());
  const Vec3 v = tangential(t, p_law(tcp, goal, config_.tcp_gain_per_s, config_.tcp_max_speed_m_s));
  (void)drive(t, v, Vec3::Zero(), s_.start_palm, config_.fingertip_max_speed_m_s, o);
  if (!below && (tcp - goal).norm() <= tol) next(ApproachStage::kOrient, t.now_ns);
  return {};
}

ExecutionTransition AffordanceExecution::orient(const ExecutionTick& t, ControllerStepOptions& o) {
  // Down to the clear point only once nearly turned (kTurnedRad).
  const Vec3& tcp = t.x[kRcpTcp];
  const double tol = config_.approach_tolerance_m;
  const double e = t.rotation_error.norm();
  const Vec3 goal = e > kTurnedRad
                        ? Vec3(s_.tcp_clear_m.x(), s_.tcp_clear_m.y(), std::fmax(tcp.z(), s_.tcp_clear_m.z()))
                        : s_.tcp_clear_m;
  const Vec3 v = p_law(tcp, goal, config_.tcp_gain_per_s, config_.tcp_max_speed_m_s);
  const double tips = drive(t, v, t.palm_rate_rad_s, s_.plan.open_palm, config_.fingertip_max_speed_m_s, o);
  const bool there = (tcp - s_.tcp_clear_m).norm() <= tol;
  if (there &&
      ((e <= kOrientedRad && tips <= 2.0 * tol) || (t.stage_s > kOrientTimeS && e <= 2.0 * kOrientedRad))) {
    next(ApproachStage::kDescend, t.now_ns);
  }
  return {};
}

ExecutionTransition AffordanceExecution::descend(const ExecutionTick& t, ControllerStepOptions& o) {
  const Vec3& tcp = t.x[kRcpTcp];
  const double tol = config_.approach_tolerance_m;
  const Vec3 v = tangential(t, p_law(tcp, s_.tcp_goal_m, config_.tcp_gain_per_s, config_.tcp_max_speed_m_s));
  const double tips = drive(t, v, t.palm_rate_rad_s, s_.plan.open_palm, config_.fingertip_max_speed_m_s, o);
  // A fingertip that does not reach its open goal (stuck after exploration) does not hold the close up for
  // more than kDescendSettleS once the hand is there: the close drives it on.
  const bool there = (tcp - s_.tcp_goal_m).norm() <= 0.5 * tol;
  const double there_s = true_for_s(there, t.now_ns, s_.descend_there_ns);
  if (there && (tips <= 2.0 * tol || there_s >= kDescendSettleS)) {
    s_.stage = ApproachStage::kDone;
    return go(ExecutionPhase::kClose);
  }
  return {};
}

ExecutionTransition AffordanceExecution::close(const ExecutionTick& t, ControllerStepOptions& o) {
  AffordancePlan& plan = s_.plan;
  const Mat3& R = t.palm_rotation;
  const Vec3& p = t.palm_origin_m;
  const Vec3& tcp = t.x[kRcpTcp];
  const Vec3& w = t.palm_rate_rad_s;
  const double kp = config_.tcp_gain_per_s;
  const Vec3 v = tangential(t, p_law(tcp, s_.tcp_goal_m, kp, config_.tcp_max_speed_m_s));
  o.velocity_m_s[kRcpTcp] = v;
  o.palm_angular_velocity_rad_s = w;
  bool all = true;
  bool gripping = true;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    const Vec3 rigid = v + w.cross(t.x[f] - tcp);
    if (!plan.used[f]) {
      o.velocity_m_s[f] =
          rigid + p_law(t.x[f], p + R * plan.open_palm[f], kp, config_.fingertip_max_speed_m_s);
      continue;
    }
    if (t.in_contact[f]) {
      // Stops advancing; the grip torque squeezes (without the thumb: a light push towards the centre keeps
      // the PD reference squeezing).
      o.velocity_m_s[f] = plan.opposition ? rigid : Vec3(rigid + push(t, f));
    } else {
      all = false;
      o.velocity_m_s[f] = rigid + p_law(t.x[f], p + R * plan.squeeze_palm[f], kp, config_.close_speed_m_s);
    }
    gripping = gripping && (!plan.opposition || s_.grip_ramp[f] >= kGripReady);
  }
  grip(t, false);
  true_for_s(all, t.now_ns, s_.all_touch_since_ns);
  // The thumb and at least one finger gripping: a finger that has not touched kDropAfterS later is dropped
  // (its target is off the object as it lies now) and the lift goes on with the rest.
  bool opposed = plan.opposition && t.in_contact[kThumb] && s_.grip_ramp[kThumb] >= kGripReady;
  bool one_finger = false;
  for (std::size_t f = 0; f < 3; ++f)
    one_finger = one_finger || (plan.used[f] && t.in_contact[f] && s_.grip_ramp[f] >= kGripReady);
  opposed = opposed && one_finger;
  const double opposed_s = true_for_s(opposed, t.now_ns, s_.opposed_since_ns);
  if (!all && opposed_s >= kDropAfterS) {
    for (std::size_t f = 0; f < 3; ++f) {
      if (plan.used[f] && !t.in_contact[f]) {
        plan.used[f] = false;
        plan.dropped = static_cast<std::uint8_t>(plan.dropped | (1u << f));
      }
    }
    all = true;
    gripping = true;
    s_.all_touch_since_ns = t.now_ns - from_seconds(kCloseSettleS);
  }
  if (all && gripping && to_seconds(t.now_ns - s_.all_touch_since_ns) >= kCloseSettleS) {
    s_.lift_z0_m = tcp.z();
    s_.lift_height_m = 0.0;
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
      s_.hold_palm[f] = plan.used[f] ? Vec3(R.transpose() * (t.x[f] - p) + kHoldInsideM * plan.inward_palm[f])
                                     : plan.open_palm[f];
    }
    return go(ExecutionPhase::kLift);
  }
  if (t.elapsed_s > config_.close_timeout_s) return fail(AffordanceReason::kCloseTimeout);
  return {};
}

ExecutionTransition AffordanceExecution::carry(const ExecutionTick& t, bool lifting,
                                               ControllerStepOptions& o) {
  const AffordancePlan& plan = s_.plan;
  const Vec3 up = lifting ? Vec3(0.0, 0.0, config_.lift_speed_m_s) : Vec3(Vec3::Zero());
  (void)drive(t, up, t.palm_rate_rad_s, s_.hold_palm, config_.fingertip_max_speed_m_s, o);
  if (!plan.opposition) {
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
      if (plan.used[f]) o.velocity_m_s[f] = up + push(t, f);
    }
  }
  grip(t, true);
  // The grasp holds while the thumb (if used) and at least one other used finger touch: a finger that slips
  // off alone is tolerated (the caller's contact status shows it).
  const bool thumb_ok = !plan.used[kThumb] || t.in_contact[kThumb];
  bool finger_ok = false;
  for (std::size_t f = 0; f < 3; ++f) finger_ok = finger_ok || (plan.used[f] && t.in_contact[f]);
  if (!plan.used[0] && !plan.used[1] && !plan.used[2]) finger_ok = true;
  s_.lift_height_m = t.x[kRcpTcp].z() - s_.lift_z0_m;
  if (!(thumb_ok && finger_ok) && !s_.held) {
    ExecutionTransition lost = go(ExecutionPhase::kIdle);
    lost.finish = true;
    lost.outcome = ExecutionOutcome::kLost;
    s_.grip_tau.setZero();
    return lost;
  }
  return {};
}

ExecutionTransition AffordanceExecution::lift(const ExecutionTick& t, ControllerStepOptions& o) {
  const ExecutionTransition lost = carry(t, true, o);
  if (lost.finish) return lost;
  if (s_.lift_height_m >= s_.affordance.lift_height_m) {
    s_.held_since_ns = t.now_ns;
    return go(ExecutionPhase::kHold);
  }
  if (t.elapsed_s > config_.lift_timeout_s) return fail(AffordanceReason::kLiftFailed);
  return {};
}

ExecutionTransition AffordanceExecution::hold(const ExecutionTick& t, ControllerStepOptions& o) {
  const ExecutionTransition lost = carry(t, false, o);
  if (lost.finish) return lost;
  if (!s_.held && to_seconds(t.now_ns - s_.held_since_ns) >= config_.hold_time_s) {
    s_.held = true;
    ExecutionTransition held;
    held.finish = true;
    held.outcome = ExecutionOutcome::kHeld;
    return held;
  }
  return {};
}

ExecutionTransition AffordanceExecution::step(ExecutionPhase phase, TimeNs now_ns, double elapsed_s,
                                              const Mat4& palm, const std::array<Vec3, kRcpCount>& x,
                                              const PotentialFieldControllerInputs& in,
                                              const std::array<bool, kHandFingers>& in_contact,
                                              const PotentialFieldControllerOutputs* last,
                                              ControllerStepOptions& o) {
  o.run_field = false;
  for (bool& b : o.override_velocity) b = true;
  const ExecutionTick t = begin_tick(now_ns, elapsed_s, palm, x, in, in_contact, last);
  switch (phase) {
    case ExecutionPhase::kApproach:
      s_.grip_tau.setZero();
      if (t.stage_s > config_.approach_timeout_s)
        return fail(AffordanceReason::kApproachTimeout);  // per stage
      switch (s_.stage) {
        case ApproachStage::kRise:
          return rise(t, o);
        case ApproachStage::kReshape:
          return reshape(t, o);
        case ApproachStage::kPlan:
          return plan_palm(t, o);
        case ApproachStage::kClear:
          return clear(t, o);
        case ApproachStage::kOrient:
          return orient(t, o);
        case ApproachStage::kDescend:
        case ApproachStage::kDone:
          return descend(t, o);
      }
      return {};
    case ExecutionPhase::kClose:
      return close(t, o);
    case ExecutionPhase::kLift:
      return lift(t, o);
    case ExecutionPhase::kHold:
      return hold(t, o);
    case ExecutionPhase::kIdle:
      break;
  }
  s_.grip_tau.setZero();
  return {};
}

}  // namespace gk::fw
