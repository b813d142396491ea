// Force elements of the plant: actuators (joint motors, gripper motor) and robot probe contact.
#include <algorithm>
#include <cmath>

#include "sim/plant/detail/model.hpp"
#include "sim/plant/ellipsoid_nearest.hpp"

namespace gk::sim::detail {

using SimTK::Real;
using SimTK::SpatialVec;
using SimTK::State;
using SimTK::Transform;
using SimTK::UnitVec3;
using SimTK::Value;
using SimTK::Vec3;
using SimTK::Vector;
using SimTK::Vector_;

namespace {

double clamp_abs(double x, double limit) {
  return std::max(-limit, std::min(limit, x));
}

// Harmonic mean, as Simbody combines friction coefficients of two materials.
double combine(double a, double b) {
  return a + b > 0 ? 2 * a * b / (a + b) : 0.0;
}

}  // namespace

// ===================================================================================================
// ActuatorForce

void ActuatorForce::realizeTopology(State& s) const {
  Commands initial;
  initial.joints.resize(joints_.size());
  commands_ix_ = forces_.allocateDiscreteVariable(s, SimTK::Stage::Dynamics, new Value<Commands>(initial));
}

const Commands& ActuatorForce::commands(const State& s) const {
  return Value<Commands>::downcast(forces_.getDiscreteVariable(s, commands_ix_)).get();
}

Commands& ActuatorForce::upd_commands(State& s) const {
  return Value<Commands>::updDowncast(forces_.updDiscreteVariable(s, commands_ix_)).upd();
}

void ActuatorForce::bind(const State& s) {
  for (JointInfo& j : joints_) {
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(j.mobod);
    j.q = mb.getFirstQIndex(s);
    j.u = mb.getFirstUIndex(s);
  }
  if (gripper_.present)
    for (int k = 0; k < 2; ++k) {
      const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(gripper_.jaw[k]);
      gripper_.q[k] = mb.getFirstQIndex(s);
      gripper_.u[k] = mb.getFirstUIndex(s);
    }
}

double ActuatorForce::encoder(const State& s, int j) const {
  const JointInfo& info = joints_[static_cast<std::size_t>(j)];
  return s.getQ()[info.q] - info.offset;
}

double ActuatorForce::joint_rate(const State& s, int j) const {
  return s.getU()[joints_[static_cast<std::size_t>(j)].u];
}

double ActuatorForce::torque_of(const State& s, const JointCommand& c, const JointInfo& info) const {
  double tau = c.torque;
  if (c.mode == JointMode::kServo) {
    const JointServo& v = c.servo;
    tau = v.kp * (v.q_target - (s.getQ()[info.q] - info.offset)) + v.kd * (v.qd_target - s.getU()[info.u]) +
          v.tau_ff;
  }
  if (!std::isfinite(tau)) return 0.0;
  return clamp_abs(tau, info.torque_limit);
}

double ActuatorForce::joint_torque(const State& s, int j) const {
  const auto k = static_cast<std::size_t>(j);
  return torque_of(s, commands(s).joints[k], joints_[k]);
}

double ActuatorForce::gripper_opening(const State& s) const {
  if (!gripper_.present) return 0;
  return s.getQ()[gripper_.q[0]] + s.getQ()[gripper_.q[1]];
}

double ActuatorForce::gripper_rate(const State& s) const {
  if (!gripper_.present) return 0;
  return s.getU()[gripper_.u[0]] + s.getU()[gripper_.u[1]];
}

ActuatorForce::Reference ActuatorForce::gripper_reference(const State& s, const GripperCommand& g) const {
  const double dt = std::max(0.0, s.getTime() - g.t0);
  if (g.mode == GripperMode::kVelocity) return {g.ref0 + g.rate * dt, g.rate};
  // Position: ramp at the rate towards the target, then hold.
  const double distance = g.target - g.ref0;
  const double travel = g.rate * dt;
  if (travel >= std::abs(distance)) return {g.target, 0.0};
  const double dir = distance > 0 ? 1.0 : -1.0;
  return {g.ref0 + dir * travel, dir * g.rate};
}

double ActuatorForce::gripper_servo_error_limit(const GripperCommand& g) const {
  // Position error at which the P term alone reaches the current limit; the reference never runs
  // further ahead (anti-windup), so a blocked jaw holds exactly the limited force.
  return gripper_.force_constant * std::min(g.current_limit, gripper_.max_current) / gripper_.kp;
}

double ActuatorForce::gripper_motor_force(const State& s) const {
  if (!gripper_.present) return 0;
  return gripper_force_of(s, commands(s).gripper);
}

double ActuatorForce::gripper_force_of(const State& s, const GripperCommand& g) const {
  const double rate = gripper_rate(s);
  if (g.mode == GripperMode::kCurrent) {
    double f = -gripper_.force_constant * clamp_abs(g.current, gripper_.max_current);
    // The drive limits speed: beyond the rated opening rate the motor brakes (continuous dead zone).
    const double excess =
        std::abs(rate) > gripper_.max_rate ? rate - std::copysign(gripper_.max_rate, rate) : 0.0;
    f -= gripper_.kd * excess;
    return std::isfinite(f) ? f : 0.0;
  }
  const Reference ref = gripper_reference(s, g);
  const double limit = gripper_servo_error_limit(g);
  const double error = clamp_abs(ref.opening - gripper_opening(s), limit);
  const double f = gripper_.kp * error + gripper_.kd * (ref.rate - rate);
  const double f_max = gripper_.force_constant * std::min(g.current_limit, gripper_.max_current);
  return std::isfinite(f) ? clamp_abs(f, f_max) : 0.0;
}

void ActuatorForce::post_step(State& s) const {
  if (!gripper_.present) return;
  const GripperCommand& g = commands(s).gripper;
  if (g.mode == GripperMode::kCurrent) return;
  const Reference ref = gripper_reference(s, g);
  const double opening = gripper_opening(s);
  const double limit = gripper_servo_error_limit(g);
  if (std::abs(ref.opening - opening) <= limit) return;
  GripperCommand& u = upd_commands(s).gripper;
  u.ref0 = opening + clamp_abs(ref.opening - opening, limit);
  u.t0 = s.getTime();
}

void ActuatorForce::calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&,
                              Vector& mobility_forces) const {
  const Commands& cmd = commands(s);
  const Vector& u = s.getU();
  for (std::size_t j = 0; j < joints_.size(); ++j)
    mobility_forces[joints_[j].u] +=
        torque_of(s, cmd.joints[j], joints_[j]) - joints_[j].damping * u[joints_[j].u];
  if (gripper_.present) {
    const double f = gripper_force_of(s, cmd.gripper);
    for (int k : gripper_.u) mobility_forces[k] += f - gripper_.damping * u[k];
  }
}

// ===================================================================================================
// ProbeContactForce

ProbeContactForce::ProbeContactForce(const SimTK::SimbodyMatterSubsystem& matter,
                                     const SimTK::GeneralForceSubsystem& forces, std::vector<Probe> probes,
                                     std::vector<ProbeGroup> groups, std::vector<ProbeMaterial> materials,
                                     std::vector<Target> targets, double stick_displacement,
                                     double stick_damping_time, double transition_velocity)
    : matter_(matter),
      forces_(forces),
      probes_(std::move(probes)),
      groups_(std::move(groups)),
      materials_(std::move(materials)),
      targets_(std::move(targets)),
      stick_displacement_(stick_displacement),
      stick_damping_time_(stick_damping_time),
      transition_velocity_(transition_velocity) {
  auto slot_of = [&](SimTK::MobilizedBodyIndex b) {
    for (std::size_t i = 0; i < bodies_.size(); ++i)
      if (bodies_[i] == b) return static_cast<int>(i);
    bodies_.push_back(b);
    return static_cast<int>(bodies_.size()) - 1;
  };
  for (ProbeGroup& g : groups_) g.slot = slot_of(g.body);
  for (Target& t : targets_) t.slot = slot_of(t.body);
  kinematics_.resize(bodies_.size());
  for (const ProbeMaterial& m : materials_)
    for (const Target& t : targets_)
      friction_table_.push_back({combine(m.mu_s, t.mu_s), combine(m.mu_d, t.mu_d), combine(m.mu_v, t.mu_v)});
}

void ProbeContactForce::fetch_kinematics(const State& s) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(bodies_[i]);
    const SpatialVec& V = mb.getBodyVelocity(s);
    kinematics_[i] = {mb.getBodyTransform(s), V[0], V[1]};
  }
}

void ProbeContactForce::realizeTopology(State& s) const {
  anchors_ix_ = forces_.allocateDiscreteVariable(s, SimTK::Stage::Dynamics, new Value<Anchors>(Anchors{}));
}

const Anchors& ProbeContactForce::anchors(const State& s) const {
  return Value<Anchors>::downcast(forces_.getDiscreteVariable(s, anchors_ix_)).get();
}

Vec3 ProbeContactForce::nearest(const Target& t, const Vec3& p, bool& inside, UnitVec3& normal) const {
  switch (t.kind) {
    case TargetKind::kPlane:  // z = 0, solid below
      inside = p[2] < 0;
      normal = UnitVec3(SimTK::ZAxis);
      return Vec3(p[0], p[1], 0);
    case TargetKind::kBox: {
      const Vec3& h = t.size;
      inside = std::abs(p[0]) <= h[0] && std::abs(p[1]) <= h[1] && std::abs(p[2]) <= h[2];
      if (inside) {
        int axis = 0;
        double best = h[0] - std::abs(p[0]);
        for (int i = 1; i < 3; ++i)
          if (h[i] - std::abs(p[i]) < best) {
            best = h[i] - std::abs(p[i]);
            axis = i;
          }
        Vec3 q = p;
        const double sign = p[axis] >= 0 ? 1.0 : -1.0;
        q[axis] = sign * h[axis];
        Vec3 n(0);
        n[axis] = sign;
        normal = UnitVec3(n, true);
        return q;
      }
      const Vec3 q(clamp_abs(p[0], h[0]), clamp_abs(p[1], h[1]), clamp_abs(p[2], h[2]));
      normal = UnitVec3(p - q);
      return q;
    }
    case TargetKind::kSphere: {
      const double r = t.size[0], d = p.norm();
      inside = d < r;
      normal = d > 1e-12 ? UnitVec3(p / d, true) : UnitVec3(SimTK::ZAxis);
      return r * Vec3(normal);
    }
    case TargetKind::kCylinder: {
      const double r = t.size[0], h = t.size[2];
      const double rho = std::sqrt(p[0] * p[0] + p[1] * p[1]);
      const Vec3 radial = rho > 1e-12 ? Vec3(p[0] / rho, p[1] / rho, 0) : Vec3(1, 0, 0);
      inside = rho <= r && std::abs(p[2]) <= h;
      if (inside) {
        const double to_side = r - rho, to_cap = h - std::abs(p[2]);
        if (to_side < to_cap) {
          normal = UnitVec3(radial, true);
          return Vec3(r * radial[0], r * radial[1], p[2]);
        }
        const double sign = p[2] >= 0 ? 1.0 : -1.0;
        normal = UnitVec3(Vec3(0, 0, sign), true);
        return Vec3(p[0], p[1], sign * h);
      }
      const double rc = std::min(rho, r), zc = clamp_abs(p[2], h);
      const Vec3 q(rc * radial[0], rc * radial[1], zc);
      normal = UnitVec3(p - q);
      return q;
    }
    case TargetKind::kEllipsoid: {  // not Simbody's: it throws for some points (ellipsoid_nearest.hpp)
      const EllipsoidNearest e = nearest_point_on_ellipsoid(Eigen::Vector3d(t.size[0], t.size[1], t.size[2]),
                                                            Eigen::Vector3d(p[0], p[1], p[2]));
      inside = e.inside;
      normal = UnitVec3(Vec3(e.normal.x(), e.normal.y(), e.normal.z()), true);
      return Vec3(e.point.x(), e.point.y(), e.point.z());
    }
    case TargetKind::kMesh:
      return t.geometry->findNearestPoint(p, inside, normal);
  }
  inside = false;
  return p;
}

template <class Visit>
void ProbeContactForce::for_each_contact(const State& s, Visit&& visit) const {
  fetch_kinematics(s);
  const int n_targets = static_cast<int>(targets_.size());
  for (const ProbeGroup& g : groups_) {
    const Kinematics& pk = kinematics_[static_cast<std::size_t>(g.slot)];
    const Transform& X_GP = pk.X_GB;
    const Vec3 centre_G = X_GP * g.centre_B;
    for (int ti = 0; ti < n_targets; ++ti) {
      const Target& t = targets_[static_cast<std::size_t>(ti)];
      if (t.body == g.body) continue;  // an object's own parts
      if (t.kind == TargetKind::kPlane && !g.touches_table) continue;
      // Object-object pairs are handled once: between two supported parts by the lower-indexed object's
      // points (one-sided elastic foundation), between a supported part and a sphere by the sphere probe;
      // the table and sphere-sphere/-ellipsoid pairs by Simbody.
      if (g.object >= 0) {
        if (g.sphere_part ? !t.supported
                          : (t.kind == TargetKind::kSphere || (t.supported && t.object < g.object)))
          continue;
      }
      const Kinematics& tk = kinematics_[static_cast<std::size_t>(t.slot)];
      const Transform X_GS = tk.X_GB * t.X_BS;
      if (t.kind == TargetKind::kPlane) {
        if ((~X_GS * centre_G)[2] > g.radius) continue;
      } else if ((centre_G - X_GS * t.bound_centre_S).norm() > g.radius + t.bound_radius) {
        continue;
      }
      const Transform X_SP = ~X_GS * X_GP;
      const bool plane = t.kind == TargetKind::kPlane;
      for (int pi = g.begin; pi < g.end; ++pi) {
        const Probe& probe = probes_[static_cast<std::size_t>(pi)];
        const Vec3 p_S = X_SP * probe.p_B;
        const bool sphere = probe.kind == ProbeKind::kSphere;
        if (plane && p_S[2] >= (sphere ? probe.radius : 0.0)) continue;  // the common case: above the table
        bool inside = false;
        UnitVec3 n_S;
        const Vec3 q_S = nearest(t, p_S, inside, n_S);
        const double dist = (p_S - q_S).norm();
        double depth = 0;
        if (sphere)
          depth = inside ? probe.radius + dist : probe.radius - dist;
        else
          depth = inside ? dist : -1.0;
        if (!(depth > 0)) continue;

        ContactSample c;
        c.probe = pi;
        c.target = ti;
        c.probe_body = g.body;
        c.probe_slot = g.slot;
        c.X_GS = X_GS;
        c.depth = depth;
        c.normal_G = X_GS.R() * n_S;
        c.point_G = X_GS * (q_S - Vec3(n_S) * (depth / 2));
        c.velocity_G = pk.station_velocity(c.point_G) - tk.station_velocity(c.point_G);
        c.probe_object = g.object;
        const double depth_rate = -SimTK::dot(c.velocity_G, c.normal_G);

        const ProbeMaterial& m = materials_[static_cast<std::size_t>(probe.material)];
        if (probe.kind == ProbeKind::kSphere) {
          double radius = probe.radius;
          if (t.kind == TargetKind::kSphere) radius = radius * t.size[0] / (radius + t.size[0]);
          c.elastic = 4.0 / 3.0 * m.stiffness * std::sqrt(radius) * depth * std::sqrt(depth);
          c.normal_force = c.elastic * (1 + 1.5 * m.dissipation * depth_rate);
        } else {
          c.elastic = m.stiffness * probe.area * depth;
          c.normal_force = c.elastic * (1 + m.dissipation * depth_rate);
        }
        if (!(c.normal_force > 0)) continue;
        visit(c);
      }
    }
  }
}

double ProbeContactForce::mu_cap(const Friction& f, double slip_speed) const {
  double mu = f.mu_d + f.mu_v * slip_speed;
  if (f.mu_s > f.mu_d) {  // Stribeck drop from static to dynamic friction
    const double x = slip_speed / transition_velocity_;
    mu += (f.mu_s - f.mu_d) * std::exp(-x * x);
  }
  return mu;
}

Vec3 ProbeContactForce::friction(const Anchors& a, const ContactSample& c) const {
  const int k = key(c.probe, c.target);
  const auto it = std::lower_bound(a.points.begin(), a.points.end(), k,
                                   [](const std::pair<int, Vec3>& e, int kk) { return e.first < kk; });
  if (it == a.points.end() || it->first != k)
    return Vec3(0);  // not anchored yet: frictionless until step end
  const Friction& fr = friction_of(probes_[static_cast<std::size_t>(c.probe)].material, c.target);
  const Vec3& n = c.normal_G;
  const Vec3 slip_velocity = c.velocity_G - SimTK::dot(c.velocity_G, n) * n;
  const Vec3 stretch = c.point_G - c.X_GS * it->second;
  const Vec3 stretch_t = stretch - SimTK::dot(stretch, n) * n;
  const double k_t = fr.mu_s * c.normal_force / stick_displacement_;
  Vec3 f = -k_t * (stretch_t + stick_damping_time_ * slip_velocity);
  const double cap = mu_cap(fr, slip_velocity.norm()) * c.normal_force;
  const double mag2 = f.normSqr();
  if (mag2 > cap * cap) f *= cap / std::sqrt(mag2);
  return f;
}

void ProbeContactForce::calcForce(const State& s, Vector_<SpatialVec>& body_forces, Vector_<Vec3>&,
                                  Vector&) const {
  try {
    add_forces(s, body_forces);
  } catch (const std::exception& e) {
    // The integrator turns this into ever smaller steps and then "Unable to advance time": keep the cause.
    if (first_error_.empty()) first_error_ = e.what();
    throw;
  }
}

void ProbeContactForce::add_forces(const State& s, Vector_<SpatialVec>& body_forces) const {
  const Anchors& a = anchors(s);
  for_each_contact(s, [&](const ContactSample& c) {
    const Target& t = targets_[static_cast<std::size_t>(c.target)];
    const Vec3 force = c.normal_force * Vec3(c.normal_G) + friction(a, c);
    // Body forces are applied at the body origin, expressed in ground.
    const Vec3 r_probe = c.point_G - kinematics_[static_cast<std::size_t>(c.probe_slot)].X_GB.p();
    body_forces[c.probe_body] += SpatialVec(r_probe % force, force);
    if (t.body != SimTK::GroundIndex) {
      const Vec3 r_target = c.point_G - kinematics_[static_cast<std::size_t>(t.slot)].X_GB.p();
      body_forces[t.body] -= SpatialVec(r_target % force, force);
    }
  });
}

Real ProbeContactForce::calcPotentialEnergy(const State& s) const {
  Real pe = 0;
  for_each_contact(s, [&](const ContactSample& c) {
    const bool sphere = probes_[static_cast<std::size_t>(c.probe)].kind == ProbeKind::kSphere;
    pe += (sphere ? 0.4 : 0.5) * c.elastic * c.depth;
  });
  return pe;
}

void ProbeContactForce::post_step(State& s) const {
  const Anchors& old = anchors(s);
  Anchors next;
  next.points.reserve(old.points.size() + 8);
  bool changed = false;
  for_each_contact(s, [&](const ContactSample& c) {
    const int k = key(c.probe, c.target);
    const auto it = std::lower_bound(old.points.begin(), old.points.end(), k,
                                     [](const std::pair<int, Vec3>& e, int kk) { return e.first < kk; });
    if (it == old.points.end() || it->first != k) {
      next.points.emplace_back(k, ~c.X_GS * c.point_G);  // touch-down: stick where it touched
      changed = true;
      return;
    }
    const Friction& fr = friction_of(probes_[static_cast<std::size_t>(c.probe)].material, c.target);
    const Vec3& n = c.normal_G;
    const Vec3 slip_velocity = c.velocity_G - SimTK::dot(c.velocity_G, n) * n;
    const Vec3 stretch = c.point_G - c.X_GS * it->second;
    const Vec3 stretch_t = stretch - SimTK::dot(stretch, n) * n;
    // The spring alone may hold at most mu N: beyond that the anchor slides along (sliding friction).
    const double limit = fr.mu_s > 0 ? stick_displacement_ * mu_cap(fr, slip_velocity.norm()) / fr.mu_s : 0.0;
    const double len = stretch_t.norm();
    if (len > limit) {
      next.points.emplace_back(k, ~c.X_GS * (c.point_G - stretch_t * (limit / len)));
      changed = true;
    } else {
      next.points.push_back(*it);
    }
  });
  std::sort(next.points.begin(), next.points.end(),
            [](const std::pair<int, Vec3>& a, const std::pair<int, Vec3>& b) { return a.first < b.first; });
  if (!changed && next.points.size() == old.points.size()) return;  // nothing placed, slid or lifted
  Value<Anchors>::updDowncast(forces_.updDiscreteVariable(s, anchors_ix_)).upd() = std::move(next);
}

std::vector<RobotProbeContact> ProbeContactForce::robot_contacts(const State& s, int object) const {
  const Anchors& a = anchors(s);
  std::vector<RobotProbeContact> out;
  for_each_contact(s, [&](const ContactSample& c) {
    if (c.probe_object >= 0 || targets_[static_cast<std::size_t>(c.target)].object != object) return;
    const Probe& p = probes_[static_cast<std::size_t>(c.probe)];
    out.push_back(
        {c.point_G, Vec3(c.normal_G), c.normal_force * Vec3(c.normal_G) + friction(a, c), p.pad, p.tactile});
  });
  return out;
}

TactileReading ProbeContactForce::tactile(const State& s, int finger, const Transform& X_G_tip) const {
  TactileReading r;
  Vec3 weighted(0);
  for_each_contact(s, [&](const ContactSample& c) {
    if (probes_[static_cast<std::size_t>(c.probe)].tactile != finger) return;
    r.normal_force_n += c.normal_force;
    weighted += c.normal_force * c.point_G;
  });
  if (r.normal_force_n <= 0) return r;
  r.contact = true;
  // Report the pressure centre projected onto the undeformed tip sphere, in the fingertip frame.
  const Vec3 dir = ~X_G_tip.R() * (weighted / r.normal_force_n - X_G_tip.p());
  double radius = 0;
  for (const Probe& p : probes_)
    if (p.tactile == finger) radius = p.radius;
  const double len = dir.norm();
  const Vec3 loc = len > 1e-12 ? dir * (radius / len) : Vec3(0, 0, radius);
  r.location = Eigen::Vector3d(loc[0], loc[1], loc[2]);
  return r;
}

double ProbeContactForce::pad_normal_force(const State& s) const {
  double total = 0;
  for_each_contact(s, [&](const ContactSample& c) {
    const Probe& p = probes_[static_cast<std::size_t>(c.probe)];
    if (p.pad >= 0) total += c.normal_force;
  });
  return total / 2;
}

}  // namespace gk::sim::detail
