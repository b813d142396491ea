// Monotone chain hull and rotating-calipers rectangle.
#include "host/decomposition/hull2d.hpp"

#include <algorithm>
#include <cmath>

namespace gk::host {
namespace {
inline double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

void convex_hull_2d_sorted(const Eigen::Vector2d* p, std::size_t n, Points2& h) {
  h.clear();
  if (n == 0) return;
  h.resize(2 * n + 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = n - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  // k - 1 vertices (the last equals the first); all-equal input leaves a single point.
  h.resize(k > 1 ? k - 1 : 1);
  if (h.size() == 2 && h[0] == h[1]) h.resize(1);
}

void convex_hull_2d_inplace(Points2& points, Points2& hull) {
  // Akl-Toussaint: drop points strictly inside the polygon of the 8 extremes along the axes and
  // diagonals, then sort the survivors.
  if (points.size() > 64) {
    const Eigen::Vector2d dirs[8] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    std::size_t ext[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    double best[8];
    for (int d = 0; d < 8; ++d) best[d] = dirs[d].dot(points[0]);
    for (std::size_t i = 1; i < points.size(); ++i) {
      for (int d = 0; d < 8; ++d) {
        const double v = dirs[d].dot(points[i]);
        if (v > best[d]) {
          best[d] = v;
          ext[d] = i;
        }
      }
    }
    Points2 poly;
    poly.reserve(8);
    for (int d = 0; d < 8; ++d) {
      const Eigen::Vector2d& q = points[ext[d]];
      if (poly.empty() || (q != poly.back() && q != poly.front())) poly.push_back(q);
    }
    if (poly.size() >= 3 && polygon_area(poly) > 0) {
      std::size_t w = 0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        bool inside = true;
        for (std::size_t e = 0, f = poly.size() - 1; e < poly.size() && inside; f = e++) {
          inside = cross(poly[f], poly[e], points[i]) > 0;
        }
        if (!inside) points[w++] = points[i];
      }
      points.resize(w);
      // The extremes themselves are kept (they lie on the polygon, not strictly inside).
    }
  }
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  convex_hull_2d_sorted(points.data(), points.size(), hull);
}

Points2 convex_hull_2d(Points2 points) {
  Points2 hull;
  convex_hull_2d_inplace(points, hull);
  return hull;
}

double polygon_area(const Points2& poly) {
  const std::size_t n = poly.size();
  if (n < 3) return 0.0;
  double a = 0.0;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++)
    a += poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
  return 0.5 * a;
}

Rectangle2 min_area_rectangle(const Points2& h) {
  Rectangle2 best;
  const std::size_t n = h.size();
  if (n == 0) return best;
  if (n == 1) {
    best.min = best.max = h[0];
    return best;
  }
  if (n == 2) {
    const Eigen::Vector2d d = h[1] - h[0];
    best.u = d.norm() > 0 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d::UnitX();
    const Eigen::Vector2d v(-best.u.y(), best.u.x());
    const Eigen::Vector2d a(best.u.dot(h[0]), v.dot(h[0])), b(best.u.dot(h[1]), v.dot(h[1]));
    best.min = a.cwiseMin(b);
    best.max = a.cwiseMax(b);
    return best;
  }
  double best_area = INFINITY;
  std::size_t iu = 0, iv = 0, il = 0;  // calipers: max along u, max along v, min along u
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = h[(i + 1) % n] - h[i];
    const double len = e.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector2d u = e / len;
    const Eigen::Vector2d v(-u.y(), u.x());  // inward for a counter-clockwise polygon
    if (i == 0) {
      iu = iv = il = 0;
      for (std::size_t k = 1; k < n; ++k) {
        if (u.dot(h[k]) > u.dot(h[iu])) iu = k;
        if (v.dot(h[k]) > v.dot(h[iv])) iv = k;
        if (u.dot(h[k]) < u.dot(h[il])) il = k;
      }
    } else {
      // Each caliper only moves forward; ties advance (a plateau may precede a larger value).
      for (std::size_t s = 0; s < n && u.dot(h[(iu + 1) % n]) >= u.dot(h[iu]); ++s) iu = (iu + 1) % n;
      for (std::size_t s = 0; s < n && v.dot(h[(iv + 1) % n]) >= v.dot(h[iv]); ++s) iv = (iv + 1) % n;
      for (std::size_t s = 0; s < n && u.dot(h[(il + 1) % n]) <= u.dot(h[il]); ++s) il = (il + 1) % n;
    }
    const double u0 = u.dot(h[il]), u1 = u.dot(h[iu]);
    const double v0 = v.dot(h[i]), v1 = v.dot(h[iv]);
    const double area = (u1 - u0) * (v1 - v0);
    if (area < best_area) {
      best_area = area;
      best.u = u;
      best.min = Eigen::Vector2d(u0, v0);
      best.max = Eigen::Vector2d(u1, v1);
    }
  }
  return best;
}

}  // namespace gk::host
