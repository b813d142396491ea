#include "firmware/control/potential_field.hpp"

#include <cmath>

namespace gk::fw {
namespace {

using Lane = Eigen::Array<float, static_cast<int>(kPfLanes), 1>;
using LaneMap = Eigen::Map<const Lane, Eigen::Aligned32>;

constexpr float kFar = 1e6f;    // position of unused (padding) source and contact slots (m)
constexpr float kHuge = 1e30f;  // "no source" squared distance
constexpr int kMaxGridRefinements = 64;
constexpr double kMinEdge = 1e-6;

std::size_t blocks(std::size_t n) {
  return (n + kPfLanes - 1) / kPfLanes;
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

bool inside(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

// Golden-spiral direction k on the unit sphere (64 directions, deterministic).
Vec3 spiral_direction(std::uint32_t k) {
  constexpr int kN = 64;
  constexpr double kGoldenAngle = 2.39996322972865332;
  const int i = static_cast<int>(k % kN);
  const double z = 1.0 - (2.0 * i + 1.0) / kN;
  const double r = std::sqrt(1.0 - z * z);
  const double a = kGoldenAngle * i;
  return Vec3(r * std::cos(a), r * std::sin(a), z);
}

Vec3 clamp_speed(const Vec3& v, double max_speed) {
  const double s = v.norm();
  if (!(s > max_speed)) return v;
  return v * (max_speed / s);
}

}  // namespace

const char* to_string(SourceKind k) {
  switch (k) {
    case SourceKind::kGridAttractor:
      return "grid";
    case SourceKind::kCubicAttractor:
      return "cubic";
    case SourceKind::kHostAttractor:
      return "host";
    case SourceKind::kUserAttractor:
      return "user-attractor";
    case SourceKind::kContactRepulsor:
      return "contact";
    case SourceKind::kUserRepulsor:
      return "user-repulsor";
  }
  return "unknown";
}

const char* to_string(BoxReason r) {
  switch (r) {
    case BoxReason::kOk:
      return "ok";
    case BoxReason::kNonFinite:
      return "non-finite box";
    case BoxReason::kBadOrientation:
      return "orientation is not a unit quaternion";
    case BoxReason::kEmpty:
      return "empty box (an edge is zero)";
    case BoxReason::kInverted:
      return "inverted box (an edge is negative)";
    case BoxReason::kOutOfWorkspace:
      return "box outside the workspace";
    case BoxReason::kNotConfigured:
      return "field not configured";
  }
  return "unknown";
}

const char* to_string(FieldMode m) {
  switch (m) {
    case FieldMode::kIdle:
      return "idle";
    case FieldMode::kExplore:
      return "explore";
    case FieldMode::kSmallReconfiguration:
      return "small-reconfiguration";
    case FieldMode::kLargeReconfiguration:
      return "large-reconfiguration";
    case FieldMode::kExhausted:
      return "exhausted";
  }
  return "unknown";
}

PotentialField::PotentialField() {
  for (SourceArrays* a : {&att_, &rep_}) {
    a->x.fill(kFar);
    a->y.fill(kFar);
    a->z.fill(kFar);
  }
  cx_.fill(kFar);
  cy_.fill(kFar);
  cz_.fill(kFar);
  (void)configure(PotentialFieldConfig{});
}

Status PotentialField::configure(const PotentialFieldConfig& c) {
  bool good =
      finite_positive(c.softening_m) && finite_positive(c.grid_spacing_m) && c.max_grid_attractors >= 1 &&
      c.max_grid_attractors <= kPfMaxSources && finite_positive(c.grid_total_charge) &&
      finite_positive(c.contact_charge) && finite_positive(c.cubic_charge) &&
      finite_positive(c.host_charge) && c.workspace_min_m.allFinite() && c.workspace_max_m.allFinite() &&
      (c.workspace_min_m.array() < c.workspace_max_m.array()).all() && finite_nonneg(c.consume_radius_m) &&
      finite_nonneg(c.contact_clear_radius_m) && finite_nonneg(c.min_contact_spacing_m) &&
      finite_nonneg(c.isolation_radius_m) && finite_nonneg(c.cube_half_edge_m) &&
      finite_nonneg(c.dither_speed_m_s) && finite_nonneg(c.large_gain_per_s) &&
      finite_positive(c.large_tolerance_m) && finite_nonneg(c.unreachable_radius_m) &&
      finite_nonneg(c.contact_clear_depth_m) && finite_nonneg(c.fingertip_repulsion_charge) &&
      finite_nonneg(c.speed_window_s) && finite_nonneg(c.tcp_repulsion_scale) &&
      finite_nonneg(c.tcp_follow) && finite_nonneg(c.floor_gain_per_s);
  for (int k = 0; k < kRcpCount; ++k) {
    good = good && finite_nonneg(c.gain[static_cast<std::size_t>(k)]) &&
           finite_nonneg(c.max_speed_m_s[static_cast<std::size_t>(k)]);
  }
  ReconfigurationObserver probe;
  if (!good || probe.configure(c.reconfiguration) != Status::kOk) return Status::kInvalid;
  config_ = c;
  (void)observer_.configure(c.reconfiguration);
  configured_ = true;
  clear();
  return Status::kOk;
}

void PotentialField::reset_state() {
  observer_.reset();
  home_set_ = false;
  have_prev_ = false;
  window_s_ = 0.0;
  window_tcp_speed_ = window_tip_speed_ = 1.0;  // a start from rest is not a stall
}

void PotentialField::clear() {
  for (SourceArrays* a : {&att_, &rep_}) {
    const std::size_t used = blocks(a->n) * kPfLanes;
    for (std::size_t i = 0; i < used; ++i) {
      a->x[i] = a->y[i] = a->z[i] = kFar;
      a->q[i] = 0.0f;
    }
    a->n = 0;
  }
  for (std::size_t i = 0; i < m_; ++i) cx_[i] = cy_[i] = cz_[i] = kFar;
  m_ = 0;
  mode_ = FieldMode::kIdle;
  tcp_floor_z_ = tip_floor_z_ = -1e30;
  reset_state();
}

void PotentialField::set_floors(double tcp_floor_z_m, double tip_floor_z_m) {
  tcp_floor_z_ = std::isfinite(tcp_floor_z_m) ? tcp_floor_z_m : -1e30;
  tip_floor_z_ = std::isfinite(tip_floor_z_m) ? tip_floor_z_m : -1e30;
}

Status PotentialField::start() {
  if (!configured_) return Status::kInvalid;
  reset_state();
  mode_ = att_.n > 0 ? FieldMode::kExplore : FieldMode::kExhausted;
  return Status::kOk;
}

FieldInitResult PotentialField::init_from_box(const ExplorationBox& box) {
  FieldInitResult r;
  if (!configured_) return r;
  r.reason = BoxReason::kNonFinite;
  if (!box.centre_m.allFinite() || !box.size_m.allFinite() || !box.orientation.coeffs().allFinite()) return r;
  r.reason = BoxReason::kBadOrientation;
  if (std::abs(box.orientation.squaredNorm() - 1.0) > 1e-6) return r;
  r.reason = BoxReason::kInverted;
  if ((box.size_m.array() < 0.0).any()) return r;
  r.reason = BoxReason::kEmpty;
  if ((box.size_m.array() < kMinEdge).any()) return r;
  const Mat3 R = box.orientation.normalized().toRotationMatrix();
  for (int c = 0; c < 8; ++c) {
    const Vec3 s((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5, (c & 4) ? 0.5 : -0.5);
    const Vec3 corner = box.centre_m + R * s.cwiseProduct(box.size_m);
    if (!inside(corner, config_.workspace_min_m, config_.workspace_max_m)) {
      r.status = Status::kOutOfRange;
      r.reason = BoxReason::kOutOfWorkspace;
      return r;
    }
  }

  // Points per axis for the spacing: the grid spans the box including its faces, step <= spacing.
  double spacing = config_.grid_spacing_m;
  std::array<int, 3> n{};
  for (int it = 0; it < kMaxGridRefinements; ++it) {
    double count = 1.0;
    for (int k = 0; k < 3; ++k) {
      const double cells = std::ceil(box.size_m(k) / spacing - 1e-9);
      n[static_cast<std::size_t>(k)] =
          static_cast<int>(cells < 1.0 ? 1.0 : (cells > 8191.0 ? 8191.0 : cells)) + 1;
      count *= n[static_cast<std::size_t>(k)];
    }
    if (count <= static_cast<double>(config_.max_grid_attractors)) break;
    const double grow = std::cbrt(count / static_cast<double>(config_.max_grid_attractors));
    spacing *= (grow > 1.02 ? grow : 1.02);
  }
  // Whatever the loop gave, never lay more than max_grid_attractors (drop the last axis layers).
  while (static_cast<std::uint64_t>(n[0]) * static_cast<std::uint64_t>(n[1]) *
             static_cast<std::uint64_t>(n[2]) >
         config_.max_grid_attractors) {
    const std::size_t big = n[0] >= n[1] && n[0] >= n[2] ? 0 : (n[1] >= n[2] ? 1 : 2);
    --n[big];
  }

  clear();
  const int total = n[0] * n[1] * n[2];
  const double q = config_.grid_total_charge / total;
  for (int i = 0; i < n[0]; ++i) {
    for (int j = 0; j < n[1]; ++j) {
      for (int k = 0; k < n[2]; ++k) {
        const int idx[3] = {i, j, k};
        Vec3 local;
        for (int a = 0; a < 3; ++a) {
          const int na = n[static_cast<std::size_t>(a)];
          local(a) = na > 1 ? box.size_m(a) * (static_cast<double>(idx[a]) / (na - 1) - 0.5) : 0.0;
        }
        (void)push(att_, box.centre_m + R * local, q, SourceKind::kGridAttractor);
      }
    }
  }
  (void)start();
  r.status = Status::kOk;
  r.reason = BoxReason::kOk;
  r.attractors = static_cast<std::uint32_t>(att_.n);
  r.points_per_axis = n;
  r.spacing_m = spacing;
  return r;
}

bool PotentialField::push(SourceArrays& a, const Vec3& p, double charge, SourceKind kind) {
  if (!room()) {
    counters_.sources_rejected.inc();
    return false;
  }
  const std::size_t i = a.n++;
  a.x[i] = static_cast<float>(p.x());
  a.y[i] = static_cast<float>(p.y());
  a.z[i] = static_cast<float>(p.z());
  a.q[i] = static_cast<float>(charge);
  a.kind[i] = kind;
  return true;
}

void PotentialField::remove(SourceArrays& a, std::size_t i) {
  if (i >= a.n) return;
  const std::size_t last = a.n - 1;
  a.x[i] = a.x[last];
  a.y[i] = a.y[last];
  a.z[i] = a.z[last];
  a.q[i] = a.q[last];
  a.kind[i] = a.kind[last];
  a.x[last] = a.y[last] = a.z[last] = kFar;
  a.q[last] = 0.0f;
  a.n = last;
}

Status PotentialField::add_source(const Vec3& position_m, double charge, SourceKind kind) {
  if (!position_m.allFinite() || !finite_positive(charge)) return Status::kInvalid;
  SourceArrays& a = is_attractive(kind) ? att_ : rep_;
  if (!push(a, position_m, charge, kind)) return Status::kFull;
  if (mode_ == FieldMode::kExhausted && is_attractive(kind)) mode_ = FieldMode::kExplore;
  return Status::kOk;
}

std::uint16_t PotentialField::remove_attractors_of_kind(SourceKind kind) {
  std::uint16_t removed = 0;
  for (std::size_t i = att_.n; i-- > 0;) {
    if (att_.kind[i] == kind) {
      remove(att_, i);
      ++removed;
    }
  }
  return removed;
}

Status PotentialField::set_host_attractors(const Vec3* points, std::size_t count) {
  if (points == nullptr && count > 0) return Status::kInvalid;
  if (!configured_) return Status::kInvalid;
  (void)remove_attractors_of_kind(SourceKind::kHostAttractor);
  counters_.host_updates.inc();
  Status s = Status::kOk;
  const std::size_t bounded = count < kPfMaxSources ? count : kPfMaxSources;
  for (std::size_t i = 0; i < bounded; ++i) {
    const Vec3& p = points[i];
    if (!p.allFinite() || !inside(p, config_.workspace_min_m, config_.workspace_max_m)) {
      counters_.host_attractors_rejected.inc();
      continue;
    }
    if (!push(att_, p, config_.host_charge, SourceKind::kHostAttractor)) s = Status::kFull;
  }
  if (mode_ == FieldMode::kExhausted && att_.n > 0) mode_ = FieldMode::kExplore;
  return s;
}

void PotentialField::set_home(const std::array<Vec3, kRcpCount>& positions) {
  home_ = positions;
  home_set_ = true;
}

// The inner loop: whole blocks of kPfLanes floats; padding has q = 0 at kFar and contributes nothing.
void PotentialField::block_sum(const SourceArrays& a, const float p[3], float out[3], float* min_r2) const {
  const float eps2 = static_cast<float>(config_.softening_m * config_.softening_m);
  Lane sx = Lane::Zero(), sy = Lane::Zero(), sz = Lane::Zero();
  Lane mn = Lane::Constant(kHuge);
  const std::size_t nb = blocks(a.n);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t o = b * kPfLanes;
    const Lane dx = p[0] - LaneMap(a.x.data() + o);
    const Lane dy = p[1] - LaneMap(a.y.data() + o);
    const Lane dz = p[2] - LaneMap(a.z.data() + o);
    const Lane r2 = dx.square() + dy.square() + dz.square();
    const Lane s = r2 + eps2;
    const Lane f = LaneMap(a.q.data() + o) / (s * s.sqrt());
    sx += f * dx;
    sy += f * dy;
    sz += f * dz;
    mn = mn.min(r2);
  }
  out[0] = sx.sum();
  out[1] = sy.sum();
  out[2] = sz.sum();
  *min_r2 = a.n == 0 ? kHuge : mn.minCoeff();  // padding sits at kFar: never the minimum
}

Vec3 PotentialField::descent_fast(const Vec3& x) const {
  const float p[3] = {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())};
  float a[3], r[3], ma = 0.0f, mr = 0.0f;
  block_sum(att_, p, a, &ma);
  block_sum(rep_, p, r, &mr);
  const double sa = mode_ == FieldMode::kSmallReconfiguration ? 1.0 : -1.0;
  const auto d = [](float v) { return static_cast<double>(v); };
  return Vec3(d(r[0]) + sa * d(a[0]), d(r[1]) + sa * d(a[1]), d(r[2]) + sa * d(a[2]));
}

double PotentialField::potential(const Vec3& x) const {
  const double eps2 = config_.softening_m * config_.softening_m;
  const double sa = mode_ == FieldMode::kSmallReconfiguration ? 1.0 : -1.0;
  double phi = 0.0;
  for (const SourceArrays* a : {&att_, &rep_}) {
    const double sign = a == &att_ ? sa : 1.0;
    for (std::size_t i = 0; i < a->n; ++i) {
      const Vec3 d = x - Vec3(a->x[i], a->y[i], a->z[i]);
      phi += sign * static_cast<double>(a->q[i]) / std::sqrt(d.squaredNorm() + eps2);
    }
  }
  return phi;
}

Vec3 PotentialField::gradient(const Vec3& x) const {
  const double eps2 = config_.softening_m * config_.softening_m;
  const double sa = mode_ == FieldMode::kSmallReconfiguration ? 1.0 : -1.0;
  Vec3 g = Vec3::Zero();
  for (const SourceArrays* a : {&att_, &rep_}) {
    const double sign = a == &att_ ? sa : 1.0;
    for (std::size_t i = 0; i < a->n; ++i) {
      const Vec3 d = x - Vec3(a->x[i], a->y[i], a->z[i]);
      const double s = d.squaredNorm() + eps2;
      g -= sign * static_cast<double>(a->q[i]) * d / (s * std::sqrt(s));
    }
  }
  return g;
}

SourceView PotentialField::source(std::size_t i) const {
  SourceView v;
  const bool attr = i < att_.n;
  const SourceArrays& a = attr ? att_ : rep_;
  const std::size_t j = attr ? i : i - att_.n;
  if (j >= a.n) return v;
  v.position_m = Vec3(a.x[j], a.y[j], a.z[j]);
  const double sa = mode_ == FieldMode::kSmallReconfiguration ? 1.0 : -1.0;
  v.weight = (attr ? sa : 1.0) * static_cast<double>(a.q[j]);
  v.kind = a.kind[j];
  return v;
}

Vec3 PotentialField::contact(std::size_t i) const {
  if (i >= m_) return Vec3::Zero();
  return Vec3(cx_[i], cy_[i], cz_[i]);
}

std::uint16_t PotentialField::remove_attractors_near(const Vec3& x, double radius_m) {
  return remove_attractors_in(x, radius_m, nullptr, 0.0);
}

std::uint16_t PotentialField::remove_attractors_in(const Vec3& x, double radius_m, const Vec3* normal,
                                                   double depth_m) {
  if (!(radius_m > 0.0) || att_.n == 0) return 0;
  const float px = static_cast<float>(x.x()), py = static_cast<float>(x.y()), pz = static_cast<float>(x.z());
  const float rr = static_cast<float>(radius_m * radius_m);
  const bool column = normal != nullptr && depth_m > 0.0;
  const float nx = column ? static_cast<float>(normal->x()) : 0.0f;
  const float ny = column ? static_cast<float>(normal->y()) : 0.0f;
  const float nz = column ? static_cast<float>(normal->z()) : 0.0f;
  const float depth = static_cast<float>(depth_m);
  // Inside the ball of radius r, or (column) inside the cylinder of radius r from the point down to
  // depth along -normal. d = source - x.
  const auto hit = [&](float dx, float dy, float dz) {
    const float r2 = dx * dx + dy * dy + dz * dz;
    if (r2 < rr) return true;
    if (!column) return false;
    const float along = dx * nx + dy * ny + dz * nz;
    return along <= 0.0f && along >= -depth && r2 - along * along < rr;
  };
  std::uint16_t removed = 0;
  // Backwards over blocks: swap-remove brings in elements from the tail, which are already checked.
  for (std::size_t b = blocks(att_.n); b-- > 0;) {
    const std::size_t o = b * kPfLanes;
    const Lane dx = LaneMap(att_.x.data() + o) - px;
    const Lane dy = LaneMap(att_.y.data() + o) - py;
    const Lane dz = LaneMap(att_.z.data() + o) - pz;
    const Lane r2 = dx.square() + dy.square() + dz.square();
    bool any = (r2 < rr).any();
    if (!any && column) {
      const Lane along = dx * nx + dy * ny + dz * nz;
      any = ((along <= 0.0f) && (along >= -depth) && (r2 - along.square() < rr)).any();
    }
    if (!any) continue;
    const std::size_t end = o + kPfLanes < att_.n ? o + kPfLanes : att_.n;
    for (std::size_t i = end; i-- > o;) {
      if (hit(att_.x[i] - px, att_.y[i] - py, att_.z[i] - pz)) {
        remove(att_, i);
        ++removed;
      }
    }
  }
  return removed;
}

float PotentialField::nearest_contact_r2(const Vec3& x) const {
  const float px = static_cast<float>(x.x()), py = static_cast<float>(x.y()), pz = static_cast<float>(x.z());
  Lane mn = Lane::Constant(kHuge);
  const std::size_t nb = blocks(m_);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t o = b * kPfLanes;
    const Lane dx = px - LaneMap(cx_.data() + o);
    const Lane dy = py - LaneMap(cy_.data() + o);
    const Lane dz = pz - LaneMap(cz_.data() + o);
    mn = mn.min(dx.square() + dy.square() + dz.square());
  }
  return mn.minCoeff();  // padding sits at kFar: never the minimum for a point in the workspace
}

bool PotentialField::insert_contact(const Vec3& point, const Vec3& normal, PotentialFieldOutputs* out) {
  const float nearest = nearest_contact_r2(point);
  const double spacing2 = config_.min_contact_spacing_m * config_.min_contact_spacing_m;
  if (m_ > 0 && static_cast<double>(nearest) < spacing2) {
    counters_.contacts_merged.inc();
    return false;
  }
  if (m_ >= kPfMaxContacts || !room()) {
    counters_.contacts_rejected.inc();
    if (!room()) counters_.sources_rejected.inc();
    return false;
  }
  cx_[m_] = static_cast<float>(point.x());
  cy_[m_] = static_cast<float>(point.y());
  cz_[m_] = static_cast<float>(point.z());
  ++m_;
  (void)push(rep_, point, config_.contact_charge, SourceKind::kContactRepulsor);
  counters_.contacts_inserted.inc();
  ++out->contacts_inserted;

  const std::uint16_t cleared =
      remove_attractors_in(point, config_.contact_clear_radius_m, &normal, config_.contact_clear_depth_m);
  if (cleared > 0) {
    counters_.attractors_cleared.inc(cleared);
    out->attractors_consumed = static_cast<std::uint16_t>(out->attractors_consumed + cleared);
  }

  const double iso2 = config_.isolation_radius_m * config_.isolation_radius_m;
  const bool isolated = m_ == 1 || static_cast<double>(nearest) >= iso2;
  if (isolated && config_.cube_half_edge_m > 0.0) {
    const double h = config_.cube_half_edge_m;
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner = point + Vec3((c & 1) ? h : -h, (c & 2) ? h : -h, (c & 4) ? h : -h);
      (void)push(att_, corner, config_.cubic_charge, SourceKind::kCubicAttractor);
    }
    counters_.cubic_sets.inc();
    ++out->cubic_sets;
  }
  return true;
}

PotentialFieldOutputs PotentialField::step(const Tick& tick, const PotentialFieldInputs& in) {
  PotentialFieldOutputs out;
  out.mode = mode_;
  if (!configured_ || mode_ == FieldMode::kIdle) return out;
  const double dt = tick.period_ns > 0 ? tick.dt_s() : 0.0;

  // Inputs.
  std::array<bool, kRcpCount> valid{};
  std::array<bool, kRcpCount> touching{};
  std::array<Vec3, kRcpCount> x = zero_array<Vec3, kRcpCount>();
  std::array<Vec3, kRcpCount> normal = zero_array<Vec3, kRcpCount>();
  bool all_valid = true;
  for (int k = 0; k < kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const RcpInput& r = in.rcp[ks];
    bool ok = r.valid && r.position_m.allFinite();
    if (ok && r.contact) {
      const double nn = r.contact_normal.allFinite() ? r.contact_normal.norm() : 0.0;
      ok = r.contact_point_m.allFinite() && nn > 0.5 && nn < 2.0;
      if (ok) normal[ks] = r.contact_normal / nn;
    }
    if (!ok) {
      ++out.invalid_inputs;
      counters_.invalid_inputs.inc();
    }
    valid[ks] = ok;
    touching[ks] = ok && r.contact;
    x[ks] = ok ? r.position_m : Vec3::Zero();
    all_valid = all_valid && ok;
  }
  if (!home_set_ && all_valid) set_home(x);

  // Measured speeds.
  double tcp_speed = 0.0, tip_speed = 0.0;
  int tips = 0;
  if (have_prev_ && dt > 0.0) {
    for (int k = 0; k < kRcpCount; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      if (!valid[ks]) continue;
      const double s = (x[ks] - prev_[ks]).norm() / dt;
      if (k == kRcpTcp) {
        tcp_speed = s;
      } else {
        tip_speed += s;
        ++tips;
      }
    }
  }
  if (tips > 0) tip_speed /= tips;
  if (config_.speed_window_s > 0.0) {
    // Displacement over the window: the speeds hold between window ends.
    if (!have_prev_) {
      anchor_ = x;
      window_s_ = 0.0;
    } else {
      window_s_ += dt;
      if (window_s_ >= config_.speed_window_s) {
        double tcp = 0.0, tip = 0.0;
        int n = 0;
        for (int k = 0; k < kRcpCount; ++k) {
          const auto ks = static_cast<std::size_t>(k);
          const double sp = valid[ks] ? (x[ks] - anchor_[ks]).norm() / window_s_ : 0.0;
          if (k == kRcpTcp) {
            tcp = sp;
          } else if (valid[ks]) {
            tip += sp;
            ++n;
          }
        }
        window_tcp_speed_ = tcp;
        window_tip_speed_ = n > 0 ? tip / n : 0.0;
        anchor_ = x;
        window_s_ = 0.0;
      }
    }
    tcp_speed = window_tcp_speed_;
    tip_speed = window_tip_speed_;
  }
  for (int k = 0; k < kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (valid[ks]) prev_[ks] = x[ks];
  }
  have_prev_ = true;

  // 1. Contacts.
  int insertions = 0;
  for (int k = 0; k < kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (!touching[ks] || !config_.senses_contact[ks]) continue;
    if (insertions >= config_.max_contact_insertions_per_tick) break;
    if (insert_contact(in.rcp[ks].contact_point_m, normal[ks], &out)) ++insertions;
  }

  // 2. Field sums (float block loop), per RCP.
  std::array<Vec3, kRcpCount> attr = zero_array<Vec3, kRcpCount>();
  std::array<Vec3, kRcpCount> repel = zero_array<Vec3, kRcpCount>();
  std::array<float, kRcpCount> nearest_attr{};
  for (int k = 0; k < kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    nearest_attr[ks] = kHuge;
    if (!valid[ks]) continue;
    const float p[3] = {static_cast<float>(x[ks].x()), static_cast<float>(x[ks].y()),
                        static_cast<float>(x[ks].z())};
    float a[3], r[3], mr = 0.0f;
    block_sum(att_, p, a, &nearest_attr[ks]);
    block_sum(rep_, p, r, &mr);
    attr[ks] = Vec3(a[0], a[1], a[2]);
    repel[ks] = Vec3(r[0], r[1], r[2]);
  }

  // Fingertips repel each other (they are separate bodies: keeps them from piling up on one spot).
  std::array<Vec3, kRcpCount> mutual = zero_array<Vec3, kRcpCount>();
  if (config_.fingertip_repulsion_charge > 0.0) {
    const double eps2 = config_.softening_m * config_.softening_m;
    for (int a = 0; a < kRcpFingertips; ++a) {
      for (int b = a + 1; b < kRcpFingertips; ++b) {
        const auto as = static_cast<std::size_t>(a), bs = static_cast<std::size_t>(b);
        if (!valid[as] || !valid[bs]) continue;
        const Vec3 d = x[as] - x[bs];
        const double s = d.squaredNorm() + eps2;
        const Vec3 f = config_.fingertip_repulsion_charge * d / (s * std::sqrt(s));
        mutual[as] += f;
        mutual[bs] -= f;
      }
    }
  }

  // 3. Consumption: attractors reached without contact (explore mode only).
  if (mode_ == FieldMode::kExplore) {
    const double cr2 = config_.consume_radius_m * config_.consume_radius_m;
    for (int k = 0; k < kRcpCount; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      if (!valid[ks] || touching[ks] || !config_.senses_contact[ks]) continue;
      if (static_cast<double>(nearest_attr[ks]) >= cr2) continue;
      const std::uint16_t c = remove_attractors_near(x[ks], config_.consume_radius_m);
      counters_.attractors_consumed.inc(c);
      out.attractors_consumed = static_cast<std::uint16_t>(out.attractors_consumed + c);
    }
  }

  // 4. Reconfiguration observer and mode.
  ReconfigurationInputs ri;
  ri.tcp_speed_m_s = tcp_speed;
  ri.mean_rcp_speed_m_s = tip_speed;
  ri.progress = out.contacts_inserted > 0 || out.attractors_consumed > 0;
  ri.enabled = att_.n > 0;
  if (observer_.mode() == ReconfigurationMode::kLarge) {
    bool back = home_set_;
    for (int k = 0; k < kRcpCount && back; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      back = valid[ks] && (x[ks] - home_[ks]).norm() <= config_.large_tolerance_m;
    }
    ri.large_done = back;
  }
  out.event = observer_.step(dt, ri);
  if (out.event == ReconfigurationEvent::kLargeStarted && config_.unreachable_radius_m > 0.0) {
    for (int k = 0; k < kRcpCount; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      if (!valid[ks] || !config_.senses_contact[ks]) continue;
      const std::uint16_t c = remove_attractors_near(x[ks], config_.unreachable_radius_m);
      counters_.attractors_pruned.inc(c);
    }
  }
  switch (observer_.mode()) {
    case ReconfigurationMode::kSmall:
      mode_ = FieldMode::kSmallReconfiguration;
      break;
    case ReconfigurationMode::kLarge:
      mode_ = FieldMode::kLargeReconfiguration;
      break;
    case ReconfigurationMode::kNone:
      mode_ = att_.n > 0 ? FieldMode::kExplore : FieldMode::kExhausted;
      break;
  }
  out.mode = mode_;

  // 5. Velocities (the fingertips first: the TCP follows their mean).
  const std::uint32_t dither_base = observer_.small_index() * static_cast<std::uint32_t>(kRcpCount);
  Vec3 tip_mean = Vec3::Zero();
  int tip_n = 0;
  for (int k = 0; k < kRcpCount; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    Vec3 v = Vec3::Zero();
    if (!valid[ks]) {
      out.velocity_m_s[ks] = v;
      continue;
    }
    const bool is_tcp = k == kRcpTcp;
    const double rs = is_tcp ? config_.tcp_repulsion_scale : 1.0;
    switch (mode_) {
      case FieldMode::kExplore:
        v = config_.gain[ks] * (rs * repel[ks] - attr[ks] + mutual[ks]);
        break;
      case FieldMode::kSmallReconfiguration:
        v = config_.gain[ks] * (rs * repel[ks] + attr[ks]) +
            config_.dither_speed_m_s * spiral_direction(dither_base + static_cast<std::uint32_t>(k));
        break;
      case FieldMode::kLargeReconfiguration:
        v = home_set_ ? Vec3(config_.large_gain_per_s * (home_[ks] - x[ks])) : Vec3::Zero();
        break;
      case FieldMode::kIdle:
      case FieldMode::kExhausted:
        break;
    }
    if (is_tcp && tip_n > 0 && (mode_ == FieldMode::kExplore || mode_ == FieldMode::kSmallReconfiguration)) {
      v += config_.tcp_follow * tip_mean / tip_n;
    }
    if (touching[ks]) {
      const double vn = v.dot(normal[ks]);
      if (vn < 0.0) v -= vn * normal[ks];
    }
    if (is_tcp && config_.tcp_tangential_to_tips) {  // the arm never presses a touching tip into the surface
      for (int f = 0; f < kRcpFingertips; ++f) {
        const auto fs = static_cast<std::size_t>(f);
        if (!touching[fs]) continue;
        const double vn = v.dot(normal[fs]);
        if (vn < 0.0) v -= vn * normal[fs];
      }
    }
    const double floor = is_tcp ? tcp_floor_z_ : tip_floor_z_;
    const double above = x[ks].z() - floor;
    if (above <= 0.0) {
      v.z() = std::fmax(v.z(), -config_.floor_gain_per_s * above);
    } else if (v.z() < 0.0) {
      v.z() = std::fmax(v.z(), -config_.floor_gain_per_s * above);
    }
    out.velocity_m_s[ks] = clamp_speed(v, config_.max_speed_m_s[ks]);
    if (!is_tcp) {
      tip_mean += out.velocity_m_s[ks];
      ++tip_n;
    }
  }
  return out;
}

}  // namespace gk::fw
