#include "sim/scenarios/explore/object_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gk::explore {
namespace {

// Box of half extents h about the origin (local frame).
double box_distance(const Eigen::Vector3d& l, const Eigen::Vector3d& h, Eigen::Vector3d* c,
                    Eigen::Vector3d* n) {
  const Eigen::Vector3d q = l.cwiseAbs() - h;
  if ((q.array() > 0.0).any()) {
    *c = l.cwiseMax(-h).cwiseMin(h);
    const Eigen::Vector3d d = l - *c;
    *n = d.normalized();
    return d.norm();
  }
  Eigen::Index k = 0;
  q.maxCoeff(&k);
  *c = l;
  (*c)(k) = l(k) >= 0.0 ? h(k) : -h(k);
  *n = Eigen::Vector3d::Zero();
  (*n)(k) = l(k) >= 0.0 ? 1.0 : -1.0;
  return q(k);
}

double ellipsoid_distance(const Eigen::Vector3d& l, const Eigen::Vector3d& a, Eigen::Vector3d* c,
                          Eigen::Vector3d* n) {
  const Eigen::Vector3d pa = l.cwiseQuotient(a);
  const Eigen::Vector3d pa2 = pa.cwiseQuotient(a);
  const double k0 = pa.norm(), k1 = pa2.norm();
  if (k1 < 1e-12) {  // the centre: the nearest point is along the shortest axis
    Eigen::Index k = 0;
    a.minCoeff(&k);
    *n = Eigen::Vector3d::Zero();
    (*n)(k) = 1.0;
    *c = a(k) * *n;
    return -a(k);
  }
  const double d = k0 * (k0 - 1.0) / k1;
  *n = pa2 / k1;
  *c = l - d * *n;
  return d;
}

double cylinder_distance(const Eigen::Vector3d& l, double r, double h, Eigen::Vector3d* c,
                         Eigen::Vector3d* n) {
  const double rho = std::hypot(l.x(), l.y());
  const Eigen::Vector2d radial =
      rho > 1e-12 ? Eigen::Vector2d(l.x() / rho, l.y() / rho) : Eigen::Vector2d(1.0, 0.0);
  const double dr = rho - r, dz = std::fabs(l.z()) - h;
  if (dr > 0.0 || dz > 0.0) {
    const double rc = std::min(rho, r), zc = std::clamp(l.z(), -h, h);
    *c = Eigen::Vector3d(radial.x() * rc, radial.y() * rc, zc);
    const Eigen::Vector3d d = l - *c;
    *n = d.normalized();
    return d.norm();
  }
  if (dr > dz) {  // nearer the side
    *c = Eigen::Vector3d(radial.x() * r, radial.y() * r, l.z());
    *n = Eigen::Vector3d(radial.x(), radial.y(), 0.0);
    return dr;
  }
  *c = Eigen::Vector3d(l.x(), l.y(), l.z() >= 0.0 ? h : -h);
  *n = Eigen::Vector3d(0.0, 0.0, l.z() >= 0.0 ? 1.0 : -1.0);
  return dz;
}

}  // namespace

ObjectSurface::ObjectSurface(const sim::ObjectConfig& object, const Eigen::Isometry3d& object_pose_world,
                             const Eigen::Isometry3d& frame_T_world) {
  bounds_.setEmpty();
  for (const sim::ShapeConfig& s : object.parts) {
    Part p{s.kind, Eigen::Vector3d::Zero(), frame_T_world * object_pose_world * s.pose};
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
    switch (s.kind) {
      case sim::ShapeKind::kBox:
        p.size = half = s.size / 2.0;
        break;
      case sim::ShapeKind::kSphere:
        p.size = s.size;
        half = Eigen::Vector3d::Constant(s.size.x());
        break;
      case sim::ShapeKind::kEllipsoid:
        p.size = half = s.size;
        break;
      case sim::ShapeKind::kCylinder:
        p.size = Eigen::Vector3d(s.size.x(), 0.0, s.size.z() / 2.0);
        half = Eigen::Vector3d(s.size.x(), s.size.x(), s.size.z() / 2.0);
        break;
      case sim::ShapeKind::kMesh: {
        Eigen::AlignedBox3d b;
        b.setEmpty();
        for (const auto& v : s.mesh.vertices) b.extend(v * s.mesh_scale);
        if (b.isEmpty()) continue;
        p.kind = sim::ShapeKind::kBox;
        p.size = half = b.sizes() / 2.0;
        p.frame_T_part = p.frame_T_part * Eigen::Translation3d(b.center());
        break;
      }
    }
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1) ? half.x() : -half.x(), (corner & 2) ? half.y() : -half.y(),
                                  (corner & 4) ? half.z() : -half.z());
      bounds_.extend(p.frame_T_part * local);
    }
    parts_.push_back(p);
  }
}

double ObjectSurface::distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest,
                               Eigen::Vector3d* normal) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Part& part : parts_) {
    const Eigen::Vector3d l = part.frame_T_part.inverse() * p;
    Eigen::Vector3d c, n;
    double d = 0.0;
    switch (part.kind) {
      case sim::ShapeKind::kSphere: {
        const double r = part.size.x(), m = l.norm();
        n = m > 1e-12 ? Eigen::Vector3d(l / m) : Eigen::Vector3d::UnitZ();
        c = r * n;
        d = m - r;
        break;
      }
      case sim::ShapeKind::kEllipsoid:
        d = ellipsoid_distance(l, part.size, &c, &n);
        break;
      case sim::ShapeKind::kCylinder:
        d = cylinder_distance(l, part.size.x(), part.size.z(), &c, &n);
        break;
      case sim::ShapeKind::kBox:
      case sim::ShapeKind::kMesh:
        d = box_distance(l, part.size, &c, &n);
        break;
    }
    if (d < best) {
      best = d;
      *closest = part.frame_T_part * c;
      *normal = part.frame_T_part.linear() * n;
    }
  }
  return best;
}

}  // namespace gk::explore
