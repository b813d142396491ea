#include "sim/plant/ellipsoid_nearest.hpp"

#include <algorithm>
#include <cmath>

namespace gk::sim {

// The nearest point x satisfies x_i = a_i^2 p_i / (a_i^2 + t) for the Lagrange parameter t with
// F(t) = sum (a_i p_i / (a_i^2 + t))^2 - 1 = 0. On t > -min a_i^2, F falls strictly from +inf to -1,
// so the root there is unique; it is the nearest point both for outside (t > 0) and inside (t < 0) points.
EllipsoidNearest nearest_point_on_ellipsoid(const Eigen::Vector3d& semi_axes, const Eigen::Vector3d& p) {
  const Eigen::Vector3d a = semi_axes;
  const Eigen::Vector3d a2 = a.cwiseProduct(a);
  EllipsoidNearest out;
  out.inside = p.cwiseQuotient(a).squaredNorm() < 1.0;

  // Work with |p|; a point on a symmetry plane of the smallest axis is moved off it by a negligible
  // amount, so F has its pole and the root stays bracketed (the medial case picks the + side).
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (a(i) < a(k)) k = i;
  Eigen::Vector3d q = p.cwiseAbs();
  q(k) = std::max(q(k), 1e-12 * a(k));

  auto f = [&](double t, double& slope) {
    double sum = 0;
    slope = 0;
    for (int i = 0; i < 3; ++i) {
      const double d = a2(i) + t, r = a(i) * q(i) / d;
      sum += r * r;
      slope -= 2 * r * r / d;
    }
    return sum - 1.0;
  };
  // Bracket: F(lo) >= 0 (term k alone is 1 there), F(hi) <= 0 (every term <= (q_i/|q|)^2).
  double lo = -a2(k) + a(k) * q(k);
  double hi = a.maxCoeff() * q.norm();
  double t = lo;
  for (int it = 0; it < kEllipsoidNearestMaxIterations; ++it) {
    double slope = 0;
    const double value = f(t, slope);
    if (value > 0)
      lo = t;
    else
      hi = t;
    if (value == 0 || hi - lo <= 1e-15 * (std::abs(lo) + std::abs(hi)) + 1e-300) break;
    double next = slope < 0 ? t - value / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    const bool converged = std::abs(next - t) <= 1e-15 * (std::abs(t) + a2.maxCoeff());
    t = next;
    if (converged) break;
  }
  Eigen::Vector3d x;
  for (int i = 0; i < 3; ++i) x(i) = a2(i) * q(i) / (a2(i) + t);
  // Deep inside, a2(k) + t is tiny and x(k) ill-conditioned: take it from the surface equation instead.
  double rest = 0;
  for (int i = 0; i < 3; ++i)
    if (i != k) rest += (x(i) / a(i)) * (x(i) / a(i));
  if (std::abs(rest + (x(k) / a(k)) * (x(k) / a(k)) - 1.0) > 1e-9)
    x(k) = a(k) * std::sqrt(std::max(0.0, 1.0 - rest));
  for (int i = 0; i < 3; ++i) x(i) = std::copysign(x(i), p(i));  // p(i) = +-0 keeps the + side
  out.point = x;
  const Eigen::Vector3d grad = x.cwiseQuotient(a2);
  const double len = grad.norm();
  out.normal = len > 0 ? Eigen::Vector3d(grad / len) : Eigen::Vector3d::UnitZ();
  return out;
}

}  // namespace gk::sim
