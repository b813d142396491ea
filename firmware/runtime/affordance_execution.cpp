#include "firmware/runtime/affordance_execution.hpp"

#include "firmware/runtime/conversions.hpp"

namespace gk::fw {
namespace {

using hal::ExploreOutcome;
using hal::ExplorePhase;
using hal::ExploreReason;

constexpr double kPreshapeTimeS = 1.5;  // the pre-shape ends when reached or after this
constexpr double kCloseSettleS = 0.2;   // every used tip in contact this long ends the close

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

void AffordanceExecution::configure(const ExploreParams& params) {
  params_ = params;
  preshaped_ = false;
  held_ = false;
  held_since_ns_ = -1;
  all_touch_since_ns_ = -1;
  lift_height_m_ = 0.0;
}

ExploreReason AffordanceExecution::start(const hal::AffordanceSpec& a, const std::array<Vec3, kRcpCount>& x) {
  int used = 0;
  Vec3 centre = Vec3::Zero();
  for (const hal::FingerTarget& t : a.fingers) {
    if (!t.used) continue;
    if (!inside(to_vec3(t.position_m), params_)) return ExploreReason::kTargetOutsideWorkspace;
    centre += to_vec3(t.position_m);
    ++used;
  }
  if (used == 0) return ExploreReason::kNoFingerAssigned;
  if (!params_.arm_enabled) return ExploreReason::kLiftFailed;
  centre /= static_cast<double>(used);
  affordance_ = a;
  grasp_centre_m_ = centre;
  const Vec3 ap = to_vec3(a.approach).normalized();
  // The approach pose keeps the hand's present shape: the TCP goes where the used fingertips' centroid
  // lands on the targets' centroid, approach_clearance_m back along the approach.
  Vec3 tips = Vec3::Zero();
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    if (a.fingers[f].used) tips += x[f] / static_cast<double>(used);
  }
  tcp_goal_m_ = centre + (x[kRcpTcp] - tips) - ap * params_.approach_clearance_m;
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    const Vec3 t = to_vec3(a.fingers[f].position_m);
    Vec3 out = t - centre;
    out -= ap * out.dot(ap);  // spread perpendicular to the approach
    const double n = out.norm();
    const Vec3 u = n > 1e-6 ? Vec3(out / n) : Vec3(-ap);
    preshape_m_[f] = t + u * params_.preshape_offset_m - ap * params_.approach_clearance_m;
    close_goal_m_[f] = t - u * params_.squeeze_depth_m;
  }
  preshaped_ = false;
  held_ = false;
  held_since_ns_ = -1;
  all_touch_since_ns_ = -1;
  lift_height_m_ = 0.0;
  return ExploreReason::kNone;
}

ExecutionTransition AffordanceExecution::step(ExplorePhase phase, TimeNs now_ns, double elapsed_s,
                                              const std::array<Vec3, kRcpCount>& x,
                                              const std::array<bool, kHandFingers>& in_contact,
                                              const PotentialFieldControllerOutputs* last,
                                              ControllerStepOptions& o) {
  o.run_field = false;
  for (bool& b : o.override_velocity) b = true;
  const Vec3 tcp = x[kRcpTcp];
  const double kp = params_.tcp_gain_per_s;
  // Light push of a touching fingertip towards the grasp centre: the PD reference keeps a squeeze.
  auto push = [&](std::size_t f) -> Vec3 {
    Vec3 d = grasp_centre_m_ - x[f];
    const double n = d.norm();
    return n > 1e-6 ? Vec3(d / n * 0.2 * params_.close_speed_m_s) : Vec3(Vec3::Zero());
  };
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

  switch (phase) {
    case ExplorePhase::kApproach: {
      // 1. pre-shape: the used fingertips take their pre-shape positions relative to the palm (TCP still);
      // 2. descent: the hand travels rigid to the approach pose.
      const bool descending = preshaped_;
      Vec3 vt = Vec3::Zero();
      if (descending) vt = tcp_tangential(p_law(tcp, tcp_goal_m_, kp, params_.tcp_max_speed_m_s));
      o.velocity_m_s[kRcpTcp] = vt;
      bool tips_there = true;
      for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
        o.velocity_m_s[f] = vt;
        if (!affordance_.fingers[f].used || descending) continue;
        const Vec3 goal = preshape_m_[f] + (tcp - tcp_goal_m_);
        o.velocity_m_s[f] = p_law(x[f], goal, kp, params_.fingertip_max_speed_m_s);
        tips_there = tips_there && (x[f] - goal).norm() <= params_.approach_tolerance_m;
      }
      if (!descending && (tips_there || elapsed_s > kPreshapeTimeS)) preshaped_ = true;
      if (descending && (tcp - tcp_goal_m_).norm() <= params_.approach_tolerance_m) return go(ExplorePhase::kClose);
      if (elapsed_s > params_.approach_timeout_s) return fail(ExploreReason::kApproachTimeout);
      return {};
    }
    case ExplorePhase::kClose: {
      const Vec3 vt = tcp_tangential(p_law(tcp, tcp_goal_m_, kp, params_.tcp_max_speed_m_s));
      o.velocity_m_s[kRcpTcp] = vt;
      bool all = true;
      for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
        if (!affordance_.fingers[f].used) {
          o.velocity_m_s[f] = vt;
          continue;
        }
        if (in_contact[f]) {
          o.velocity_m_s[f] = vt + push(f);
        } else {
          all = false;
          o.velocity_m_s[f] = vt + p_law(x[f], close_goal_m_[f], kp, params_.close_speed_m_s);
        }
      }
      if (!all) all_touch_since_ns_ = -1;
      if (all && all_touch_since_ns_ < 0) all_touch_since_ns_ = now_ns;
      if (all && to_seconds(now_ns - all_touch_since_ns_) >= kCloseSettleS) {
        lift_z0_m_ = tcp.z();
        lift_height_m_ = 0.0;
        return go(ExplorePhase::kLift);
      }
      if (elapsed_s > params_.close_timeout_s) return fail(ExploreReason::kCloseTimeout);
      return {};
    }
    case ExplorePhase::kLift:
    case ExplorePhase::kHold: {
      const bool lifting = phase == ExplorePhase::kLift;
      const Vec3 up = lifting ? Vec3(0.0, 0.0, params_.lift_speed_m_s) : Vec3(Vec3::Zero());
      for (std::size_t k = 0; k < static_cast<std::size_t>(kRcpCount); ++k) o.velocity_m_s[k] = up;
      bool all = true;
      for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
        if (!affordance_.fingers[f].used) continue;
        o.velocity_m_s[f] = up + push(f);
        all = all && in_contact[f];
      }
      lift_height_m_ = tcp.z() - lift_z0_m_;
      if (!all && !held_) {
        ExecutionTransition t = go(ExplorePhase::kIdle);
        t.finish = true;
        t.outcome = ExploreOutcome::kLost;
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
      return {};
  }
}

}  // namespace gk::fw
