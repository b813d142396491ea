#include "host/tactile/kinematic_explorer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gk::host {

double ImplicitObject::signed_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest,
                                       Eigen::Vector3d* normal) const {
  if (kind == Kind::kSphere) {
    const double r = half_extents.x();
    Eigen::Vector3d d = p - centre;
    const double n = d.norm();
    const Eigen::Vector3d dir = n > 1e-12 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
    *closest = centre + r * dir;
    *normal = dir;
    return n - r;
  }
  const Eigen::Matrix3d R = orientation.toRotationMatrix();
  const Eigen::Vector3d l = R.transpose() * (p - centre);
  const Eigen::Vector3d h = half_extents;
  const Eigen::Vector3d q = l.cwiseAbs() - h;
  if ((q.array() > 0.0).any()) {  // outside: clamp
    const Eigen::Vector3d c = l.cwiseMax(-h).cwiseMin(h);
    const Eigen::Vector3d d = l - c;
    *closest = centre + R * c;
    *normal = R * d.normalized();
    return d.norm();
  }
  // Inside: the nearest face.
  Eigen::Index k = 0;
  q.maxCoeff(&k);
  Eigen::Vector3d c = l;
  c(k) = l(k) >= 0.0 ? h(k) : -h(k);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n(k) = l(k) >= 0.0 ? 1.0 : -1.0;
  *closest = centre + R * c;
  *normal = R * n;
  return q(k);
}

KinematicExplorerConfig table_scene(ImplicitObject::Kind kind) {
  KinematicExplorerConfig c;
  c.object.kind = kind;
  c.object.centre = Eigen::Vector3d(0.5, 0.0, 0.15);
  const bool box = kind == ImplicitObject::Kind::kBox;
  c.object.half_extents = box ? Eigen::Vector3d(0.03, 0.05, 0.04) : Eigen::Vector3d::Constant(0.05);
  c.table = true;
  c.table_z = box ? 0.11 : 0.10;
  c.box.centre_m = c.object.centre + Eigen::Vector3d(0.01, -0.005, 0.005);
  c.box.size_m = box ? Eigen::Vector3d(0.09, 0.13, 0.11) : Eigen::Vector3d::Constant(0.13);
  if (!box) c.box.centre_m.z() = c.table_z + 0.005 + c.box.size_m.z() / 2;  // clipped at the table
  const Eigen::Vector3d o = c.object.centre + Eigen::Vector3d(0, 0, 0.15);
  c.start = {o + Eigen::Vector3d(0.03, 0.045, 0), o + Eigen::Vector3d(0.03, 0, 0),
             o + Eigen::Vector3d(0.03, -0.045, 0), o + Eigen::Vector3d(-0.05, 0.0, 0),
             o + Eigen::Vector3d(0, 0, 0.1)};
  c.dt_s = 0.01;
  return c;
}

KinematicExplorer::KinematicExplorer(const KinematicExplorerConfig& config)
    : config_(config),
      field_(std::make_unique<fw::PotentialField>()),
      contacts_(config.contacts),
      supervisor_(config.supervisor_config),
      x_(config.start),
      rng_(config.seed ? config.seed : 1) {
  (void)field_->configure(config_.field);
}

double KinematicExplorer::gauss() {
  // Box-Muller on a 64-bit LCG: deterministic across platforms.
  auto uni = [&]() {
    rng_ = rng_ * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(rng_ >> 11) + 0.5) / 9007199254740992.0;
  };
  const double u1 = uni(), u2 = uni();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

fw::FieldInitResult KinematicExplorer::start() {
  if (field_->configure(config_.field) != Status::kOk) return fw::FieldInitResult{};
  return field_->init_from_box(config_.box);
}

void KinematicExplorer::step() {
  fw::PotentialFieldInputs in;
  std::array<bool, fw::kRcpCount> on_object{};
  for (int k = 0; k < fw::kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    fw::RcpInput& r = in.rcp[ks];
    r.position_m = x_[ks];
    Eigen::Vector3d c, n;
    const double sd = surface(x_[ks], &c, &n);
    if (sd <= config_.radius[ks] + config_.contact_tolerance_m) {
      on_object[ks] = true;
      r.contact = true;
      r.contact_point_m = c;
      Eigen::Vector3d noisy = n;
      if (config_.normal_noise > 0.0) {
        noisy += config_.normal_noise * Eigen::Vector3d(gauss(), gauss(), gauss());
        noisy.normalize();
      }
      r.contact_normal = noisy;
      ++stats_.contact_samples;
      if (config_.field.senses_contact[ks]) {
        TactileContact tc;
        tc.position = c;
        tc.normal = noisy;
        tc.normal_force_n = 1.0;
        tc.fingertip = static_cast<std::uint8_t>(k);
        tc.time_ns = now_ns_;
        (void)contacts_.add(tc);
        if (config_.on_contact) config_.on_contact(tc);
      }
    } else if (config_.table &&
               x_[ks].z() - config_.radius[ks] <= config_.table_z + config_.contact_tolerance_m) {
      r.contact = true;  // the table: tangential motion, but no tactile contact for the host
      r.contact_point_m = Eigen::Vector3d(x_[ks].x(), x_[ks].y(), config_.table_z);
      r.contact_normal = Eigen::Vector3d::UnitZ();
    }
  }
  // The table is not a tactile contact: keep it out of the field's contact insertion.
  fw::PotentialFieldInputs field_in = in;
  for (int k = 0; k < fw::kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (field_in.rcp[ks].contact && !on_object[ks]) field_in.rcp[ks].contact = false;
  }
  Tick t;
  t.period_ns = from_seconds(config_.dt_s);
  t.now_ns = now_ns_;
  t.index = stats_.steps;
  const fw::PotentialFieldOutputs out = field_->step(t, field_in);
  if (out.event == fw::ReconfigurationEvent::kSmallStarted) ++stats_.small_reconfigurations;
  if (out.event == fw::ReconfigurationEvent::kLargeStarted) ++stats_.large_reconfigurations;
  for (int k = 0; k < fw::kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    Eigen::Vector3d v = out.velocity_m_s[ks];
    if (in.rcp[ks].contact && !on_object[ks]) {  // the table: no motion into it
      const double vn = v.z();
      if (vn < 0.0) v.z() = 0.0;
    }
    x_[ks] += v * config_.dt_s;
    Eigen::Vector3d c, n;
    const double sd = surface(x_[ks], &c, &n);
    if (sd < config_.radius[ks]) x_[ks] = c + config_.radius[ks] * n;
    if (config_.table && x_[ks].z() < config_.table_z + config_.radius[ks])
      x_[ks].z() = config_.table_z + config_.radius[ks];
  }
  now_ns_ += t.period_ns;
  ++stats_.steps;
  if (config_.trace_every > 0 && stats_.steps % config_.trace_every == 0) trace_.push_back(x_);
  if (config_.supervisor) {
    if (auto cmd = supervisor_.update(now_ns_, contacts_)) {
      std::array<fw::Vec3, hal::kMaxAttractors> pts{};
      for (std::size_t i = 0; i < cmd->count; ++i)
        pts[i] = fw::Vec3(cmd->attractors_m[i][0], cmd->attractors_m[i][1], cmd->attractors_m[i][2]);
      (void)field_->set_host_attractors(pts.data(), cmd->count);
      ++stats_.explore_commands;
    }
  }
}

Status KinematicExplorer::set_host_attractors(const std::vector<Eigen::Vector3d>& points) {
  std::array<fw::Vec3, hal::kMaxAttractors> pts{};
  const std::size_t n = std::min(points.size(), pts.size());
  for (std::size_t i = 0; i < n; ++i) pts[i] = points[i];
  ++stats_.explore_commands;
  return field_->set_host_attractors(pts.data(), n);
}

void KinematicExplorer::run(std::size_t steps) {
  for (std::size_t i = 0; i < steps; ++i) step();
}

std::vector<OrientedPoint> KinematicExplorer::oriented_points() const {
  std::vector<OrientedPoint> out;
  out.reserve(contacts_.size());
  for (const auto& c : contacts_.points()) out.push_back({c.position, c.normal});
  return out;
}

}  // namespace gk::host
