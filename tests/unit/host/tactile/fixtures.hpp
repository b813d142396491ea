#pragma once
// Synthetic tactile point sets and the standard kinematic exploration scenes.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "host/tactile/affordances.hpp"
#include "host/tactile/kinematic_explorer.hpp"

namespace gk::host::testing {

// Points on the faces of a box (centre, half extents, axis-aligned) every `spacing`, with the face normals.
// skip_bottom leaves out the face at -z (standing on a table).
inline std::vector<OrientedPoint> box_points(const Eigen::Vector3d& c, const Eigen::Vector3d& h,
                                             double spacing, bool skip_bottom = true) {
  std::vector<OrientedPoint> out;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      if (skip_bottom && axis == 2 && sgn < 0) continue;
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const int na = static_cast<int>(std::floor(2 * h(a) / spacing)),
                nb = static_cast<int>(std::floor(2 * h(b) / spacing));
      for (int i = 0; i <= na; ++i)
        for (int j = 0; j <= nb; ++j) {
          Eigen::Vector3d p = c;
          p(axis) += sgn * h(axis);
          p(a) += -h(a) + (2 * h(a)) * i / na;
          p(b) += -h(b) + (2 * h(b)) * j / nb;
          Eigen::Vector3d n = Eigen::Vector3d::Zero();
          n(axis) = sgn;
          out.push_back({p, n});
        }
    }
  }
  return out;
}

// n points on a sphere (Fibonacci spiral) with radial normals; points below z_min are left out.
inline std::vector<OrientedPoint> sphere_points(const Eigen::Vector3d& c, double r, int n,
                                                double z_min = -1e9) {
  std::vector<OrientedPoint> out;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double rr = std::sqrt(1.0 - z * z);
    const double a = 2.39996322972865332 * i;
    const Eigen::Vector3d d(rr * std::cos(a), rr * std::sin(a), z);
    const Eigen::Vector3d p = c + r * d;
    if (p.z() < z_min) continue;
    out.push_back({p, d});
  }
  return out;
}

// A flat square-ish patch: centre, normal, extents along two in-plane directions e1 (given) and n x e1.
inline std::vector<OrientedPoint> patch(const Eigen::Vector3d& c, const Eigen::Vector3d& n,
                                        const Eigen::Vector3d& e1, double w1, double w2, double spacing) {
  const Eigen::Vector3d u = e1.normalized(), v = n.normalized().cross(u);
  std::vector<OrientedPoint> out;
  const int n1 = static_cast<int>(std::round(w1 / spacing)), n2 = static_cast<int>(std::round(w2 / spacing));
  for (int i = 0; i <= n1; ++i)
    for (int j = 0; j <= n2; ++j)
      out.push_back({c + (-w1 / 2 + w1 * i / n1) * u + (-w2 / 2 + w2 * j / n2) * v, n.normalized()});
  return out;
}

inline Face face_of(const std::vector<OrientedPoint>& pts) {
  Face f;
  std::vector<Eigen::Vector3d> normals;
  for (std::uint32_t i = 0; i < pts.size(); ++i) {
    f.points.push_back(i);
    normals.push_back(pts[i].normal);
  }
  fit_face(pts, normals, &f);
  return f;
}

}  // namespace gk::host::testing
