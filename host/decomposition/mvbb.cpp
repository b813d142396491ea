// Minimum-volume bounding box: coreset -> qhull -> candidate directions solved by rotating calipers
// -> local optimisation of the rotation -> exact extents from all points.
#include "host/decomposition/mvbb.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "host/decomposition/hull2d.hpp"

#include <libqhull_r/geom_r.h>
#include <libqhull_r/libqhull_r.h>

namespace gk::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Frame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // rows are the axes
  double volume = std::numeric_limits<double>::infinity();
};

struct Hull {
  std::vector<Eigen::Index> vertices;
  std::vector<std::pair<double, Eigen::Vector3d>> facets;  // (area, unit outward normal)
};

// Right-handed orthonormal rows with the given third axis.
Eigen::Matrix3d frame_with_axis(const Eigen::Vector3d& d) {
  const Eigen::Vector3d z = d.normalized();
  const Eigen::Vector3d helper = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = (helper - helper.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = z.cross(x).transpose();
  R.row(2) = z.transpose();
  return R;
}

Eigen::Matrix3d orthonormalise(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d out;
  const Eigen::Vector3d a0 = R.row(0).transpose().normalized();
  Eigen::Vector3d a1 = R.row(1).transpose();
  a1 = (a1 - a1.dot(a0) * a0).normalized();
  out.row(0) = a0.transpose();
  out.row(1) = a1.transpose();
  out.row(2) = a0.cross(a1).transpose();
  return out;
}

using PointsRef = Eigen::Ref<const Eigen::Matrix3Xd>;

// Scratch buffers of one minimum_volume_box call (reused: no allocation in the search loops).
struct Workspace {
  Points2 planar;
  Points2 hull;
  std::vector<double> ax, ay, az;  // active set, structure of arrays (vectorises)
  int evaluations = 0;
  int candidates = 0;
};

void extent_in(const PointsRef& H, const Eigen::Matrix3d& R, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo.setConstant(INFINITY);
  hi.setConstant(-INFINITY);
  for (Eigen::Index i = 0; i < H.cols(); ++i) {
    const Eigen::Vector3d q = R * H.col(i);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
}

double volume_in(const PointsRef& H, const Eigen::Matrix3d& R, Workspace& ws) {
  ++ws.evaluations;
  Eigen::Vector3d lo, hi;
  extent_in(H, R, lo, hi);
  return (hi - lo).prod();
}

// Best box having `d` as one axis: exact 2D minimum-area rectangle of the projection along d.
Frame solve_direction(const PointsRef& H, const Eigen::Vector3d& d, Workspace& ws) {
  ++ws.candidates;
  const Eigen::Matrix3d B = frame_with_axis(d);
  const Eigen::Index m = H.cols();
  ws.planar.resize(static_cast<std::size_t>(m));
  double dlo = INFINITY, dhi = -INFINITY;
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector3d q = B * H.col(i);
    ws.planar[static_cast<std::size_t>(i)] = q.head<2>();
    dlo = std::min(dlo, q.z());
    dhi = std::max(dhi, q.z());
  }
  convex_hull_2d_inplace(ws.planar, ws.hull);
  const Rectangle2 rect = min_area_rectangle(ws.hull);
  const Eigen::Vector3d a0 = rect.u.x() * B.row(0).transpose() + rect.u.y() * B.row(1).transpose();
  const Eigen::Vector3d a2 = B.row(2).transpose();
  Frame f;
  f.R.row(0) = a0.normalized().transpose();
  f.R.row(1) = a2.cross(a0).normalized().transpose();
  f.R.row(2) = a2.transpose();
  f.volume = rect.area() * (dhi - dlo);
  return f;
}

FILE* quiet_stream() {
  static FILE* f = std::fopen("/dev/null", "w");
  return f;
}

Hull qhull_3d(const Eigen::Matrix3Xd& pts, bool want_facets) {
  Hull out;
  const Eigen::Index n = pts.cols();
  if (n < 4 || n > std::numeric_limits<int>::max()) return out;
  std::vector<coordT> coords(static_cast<std::size_t>(3 * n));
  std::copy(pts.data(), pts.data() + 3 * n, coords.begin());
  for (const char* options : {"qhull", "qhull QJ"}) {
    qhT qh_storage;
    qhT* qh = &qh_storage;
    qh_zero(qh, quiet_stream());
    char cmd[32];
    std::snprintf(cmd, sizeof cmd, "%s", options);
    const int exitcode =
        qh_new_qhull(qh, 3, static_cast<int>(n), coords.data(), False, cmd, nullptr, quiet_stream());
    if (exitcode == 0) {
      vertexT* vertex;
      FORALLvertices {
        out.vertices.push_back(static_cast<Eigen::Index>(qh_pointid(qh, vertex->point)));
      }
      if (want_facets) {
        qh_getarea(qh, qh->facet_list);
        facetT* facet;
        FORALLfacets {
          Eigen::Vector3d nrm(facet->normal[0], facet->normal[1], facet->normal[2]);
          out.facets.emplace_back(facet->f.area, nrm.normalized());
        }
      }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (exitcode == 0) break;
    out = Hull();
  }
  std::sort(out.vertices.begin(), out.vertices.end());
  out.vertices.erase(std::unique(out.vertices.begin(), out.vertices.end()), out.vertices.end());
  return out;
}

// Extreme points of grid columns along each PCA axis: for axis k, the (k+1, k+2) plane of the PCA
// frame is cut into grid x grid columns and each column keeps its lowest and highest point along k.
// q = pca * (p - mean) is computed on the fly (no copy of the cloud).
std::vector<Eigen::Index> coreset(const Eigen::Matrix3Xd& points, const Eigen::Vector3d& mean,
                                  const Eigen::Matrix3d& pca, const Eigen::Vector3d& lo,
                                  const Eigen::Vector3d& range, int grid) {
  const Eigen::Index n = points.cols();
  const auto G = static_cast<std::size_t>(grid);
  Eigen::Vector3d inv;
  for (int k = 0; k < 3; ++k) inv(k) = range(k) > 0 ? grid / range(k) : 0.0;
  std::vector<Eigen::Index> cmin(3 * G * G, -1), cmax(3 * G * G, -1);
  std::vector<double> vmin(3 * G * G, INFINITY), vmax(3 * G * G, -INFINITY);
  const double* p = points.data();
  for (Eigen::Index i = 0; i < n; ++i, p += 3) {
    const Eigen::Vector3d d(p[0] - mean(0), p[1] - mean(1), p[2] - mean(2));
    const Eigen::Vector3d q = pca * d;
    std::size_t cell[3];
    for (int k = 0; k < 3; ++k)
      cell[k] = std::min(static_cast<std::size_t>(std::max(0.0, (q(k) - lo(k)) * inv(k))), G - 1);
    for (int k = 0; k < 3; ++k) {
      const std::size_t c = static_cast<std::size_t>(k) * G * G + cell[(k + 1) % 3] * G + cell[(k + 2) % 3];
      if (q(k) < vmin[c]) {
        vmin[c] = q(k);
        cmin[c] = i;
      }
      if (q(k) > vmax[c]) {
        vmax[c] = q(k);
        cmax[c] = i;
      }
    }
  }
  std::vector<Eigen::Index> out;
  out.reserve(cmin.size() * 2);
  for (std::size_t c = 0; c < cmin.size(); ++c) {
    if (cmin[c] >= 0) out.push_back(cmin[c]);
    if (cmax[c] >= 0) out.push_back(cmax[c]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool same_frame(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const Eigen::Matrix3d C = (A * B.transpose()).cwiseAbs();
  for (int k = 0; k < 3; ++k) {
    if (C.row(k).maxCoeff() < 0.996) return false;  // within about 5 degrees: the same basin
  }
  return true;
}

Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

// Points of H that can be extreme for any frame within `angle` of R (H is centred, |h| <= radius):
// a point farther than 2 * angle * radius inside every face cannot reach a face. Stored in ws.a*.
void active_set(const PointsRef& H, const Eigen::Matrix3d& R, double angle, double radius, Workspace& ws) {
  Eigen::Vector3d lo, hi;
  extent_in(H, R, lo, hi);
  const double band = 2.0 * angle * radius * (1.0 + 1e-9) + 1e-15 * radius;
  ws.ax.clear();
  ws.ay.clear();
  ws.az.clear();
  for (Eigen::Index i = 0; i < H.cols(); ++i) {
    const Eigen::Vector3d q = R * H.col(i);
    if (((q - lo).array() <= band).any() || ((hi - q).array() <= band).any()) {
      ws.ax.push_back(H(0, i));
      ws.ay.push_back(H(1, i));
      ws.az.push_back(H(2, i));
    }
  }
}

// Box volume of the active set in frame R.
double active_volume(const Eigen::Matrix3d& R, Workspace& ws) {
  ++ws.evaluations;
  const std::size_t n = ws.ax.size();
  const double* x = ws.ax.data();
  const double* y = ws.ay.data();
  const double* z = ws.az.data();
  double ext = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double r0 = R(k, 0), r1 = R(k, 1), r2 = R(k, 2);
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      const double q = r0 * x[i] + r1 * y[i] + r2 * z[i];
      lo = q < lo ? q : lo;
      hi = q > hi ? q : hi;
    }
    ext *= hi - lo;
  }
  return ext;
}

// Local optimisation: exact rotations about each box axis (2D calipers) alternating with a
// pattern search over small tilts about the box axes and fixed oblique axes. Each pattern step
// evaluates its 14 trial rotations on the active set only (exact for rotations of that size).
Frame refine(const PointsRef& H, Frame cur, double radius, double first_step, Workspace& ws) {
  static const Eigen::Vector3d kOblique[4] = {
      Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(1, -1, 1).normalized(),
      Eigen::Vector3d(-1, 1, 1).normalized(), Eigen::Vector3d(1, 1, -1).normalized()};
  double step = first_step;
  for (int round = 0; round < 12; ++round) {
    bool improved = false;
    for (int k = 0; k < 3; ++k) {
      const Frame f = solve_direction(H, cur.R.row(k).transpose(), ws);
      if (f.volume < cur.volume * (1.0 - 1e-12)) {
        cur = f;
        improved = true;
      }
    }
    // The active set is taken for a wider angle than the step and reused while the frame stays
    // within that angle of where it was taken (it is then exact for every trial rotation).
    Eigen::Matrix3d set_frame = cur.R;
    double set_angle = 0.0;
    for (int it = 0; step > 2e-6 && it < 400; ++it) {
      const double moved =
          std::acos(std::clamp(((cur.R * set_frame.transpose()).trace() - 1.0) / 2.0, -1.0, 1.0));
      if (set_angle == 0.0 || moved + step > set_angle || step < set_angle / 16) {
        set_frame = cur.R;
        set_angle = 3.0 * step;
        active_set(H, cur.R, set_angle, radius, ws);
      }
      Frame best = cur;
      for (int a = 0; a < 7; ++a) {
        const Eigen::Vector3d local = a < 3 ? Eigen::Vector3d::Unit(a) : kOblique[a - 3];
        const Eigen::Vector3d axis = cur.R.transpose() * local;
        for (double s : {step, -step}) {
          Frame f;
          f.R = cur.R * rotation_about(axis, s).transpose();
          f.volume = active_volume(f.R, ws);
          if (f.volume < best.volume) best = f;
        }
      }
      if (best.volume < cur.volume * (1.0 - 1e-13)) {
        cur.R = orthonormalise(best.R);
        cur.volume = best.volume;
        improved = true;
        step *= 1.5;
      } else {
        step *= 0.5;
      }
    }
    cur.volume = volume_in(H, cur.R, ws);
    if (!improved) break;
    step = std::min(first_step, 0.01);
  }
  return cur;
}

OrientedBox planar_box(const Eigen::Matrix3Xd& points, const Eigen::Matrix3d& pca) {
  // pca rows: the plane is spanned by rows 0 and 1, normal row 2.
  Points2 pts(static_cast<std::size_t>(points.cols()));
  const Eigen::Matrix<double, 2, Eigen::Dynamic> q = pca.topRows<2>() * points;
  for (Eigen::Index i = 0; i < points.cols(); ++i) pts[static_cast<std::size_t>(i)] = q.col(i);
  const Rectangle2 rect = min_area_rectangle(convex_hull_2d(std::move(pts)));
  const Eigen::Vector3d a0 = (rect.u.x() * pca.row(0) + rect.u.y() * pca.row(1)).transpose().normalized();
  const Eigen::Vector3d a2 = pca.row(2).transpose();
  Eigen::Matrix3d R;
  R.row(0) = a0.transpose();
  R.row(1) = a2.cross(a0).transpose();
  R.row(2) = a2.transpose();
  return box_with_axes(points, R);
}

}  // namespace

OrientedBox box_with_axes(const Eigen::Matrix3Xd& points, const Eigen::Matrix3d& axes) {
  OrientedBox box;
  box.axes = axes;
  const Eigen::Index n = points.cols();
  if (n == 0) return box;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  const double* p = points.data();
  for (Eigen::Index i = 0; i < n; ++i, p += 3) {
    const Eigen::Vector3d q = axes * Eigen::Vector3d(p[0], p[1], p[2]);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  box.extents = hi - lo;
  box.center = axes.transpose() * (0.5 * (lo + hi));
  // Verify containment in the form used by contains() and grow by any rounding excess.
  const Eigen::Vector3d half = 0.5 * box.extents;
  double excess = 0.0;
  p = points.data();
  for (Eigen::Index i = 0; i < n; ++i, p += 3) {
    const Eigen::Vector3d d = (axes * (Eigen::Vector3d(p[0], p[1], p[2]) - box.center)).cwiseAbs() - half;
    excess = std::max(excess, d.maxCoeff());
  }
  if (excess > 0.0)
    box.extents.array() += 2.0 * excess + 4.0 * std::numeric_limits<double>::epsilon() * box.extents.array();
  return box;
}

std::vector<Eigen::Index> convex_hull_vertices(const Eigen::Matrix3Xd& points) {
  if (points.cols() == 0) return {};
  const Eigen::Vector3d mean = points.rowwise().mean();
  return qhull_3d(points.colwise() - mean, false).vertices;
}

OrientedBox minimum_volume_box(const Eigen::Matrix3Xd& points, const MvbbOptions& options, MvbbStats* stats) {
  const Eigen::Index n = points.cols();
  if (n == 0) throw std::invalid_argument("minimum_volume_box: no points");
  if (!points.allFinite()) throw std::invalid_argument("minimum_volume_box: non-finite point");
  using Clock = std::chrono::steady_clock;
  auto t_mark = Clock::now();
  auto lap = [&t_mark]() {
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - t_mark).count();
    t_mark = now;
    return s;
  };
  MvbbStats local_stats;
  MvbbStats& st = stats ? *stats : local_stats;
  st = MvbbStats();
  st.input_points = static_cast<std::size_t>(n);

  // One pass for the moments (shifted by the first point for accuracy), one for the PCA ranges.
  const Eigen::Vector3d shift = points.col(0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
  const double* pp = points.data();
  for (Eigen::Index i = 0; i < n; ++i, pp += 3) {
    const Eigen::Vector3d d(pp[0] - shift(0), pp[1] - shift(1), pp[2] - shift(2));
    sum += d;
    sum2.noalias() += d * d.transpose();
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  const Eigen::Vector3d mean = shift + sum * inv_n;
  const Eigen::Matrix3d cov = sum2 * inv_n - (sum * inv_n) * (sum * inv_n).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Matrix3d pca;
  pca.row(0) = es.eigenvectors().col(2).transpose();
  pca.row(1) = es.eigenvectors().col(1).transpose();
  pca.row(2) = es.eigenvectors().col(0).transpose();
  pca = orthonormalise(pca);
  Eigen::Vector3d qlo = Eigen::Vector3d::Constant(INFINITY), qhi = Eigen::Vector3d::Constant(-INFINITY);
  pp = points.data();
  for (Eigen::Index i = 0; i < n; ++i, pp += 3) {
    const Eigen::Vector3d q = pca * Eigen::Vector3d(pp[0] - mean(0), pp[1] - mean(1), pp[2] - mean(2));
    qlo = qlo.cwiseMin(q);
    qhi = qhi.cwiseMax(q);
  }
  const Eigen::Vector3d range = qhi - qlo;
  const double scale = range.maxCoeff();
  const double coord_scale = std::max(scale, mean.cwiseAbs().maxCoeff());

  // Degenerate sets: a point, a segment, a planar patch.
  if (!(scale > 1e-14 * std::max(coord_scale, 1e-300))) {
    st.degenerate = true;
    return box_with_axes(points, Eigen::Matrix3d::Identity());
  }
  if (range(1) <= 1e-9 * scale && range(2) <= 1e-9 * scale) {
    st.degenerate = true;
    return box_with_axes(points, pca);
  }
  if (range(2) <= 1e-9 * scale) {
    st.degenerate = true;
    return planar_box(points, pca);
  }

  // Points the rotation search works on.
  Eigen::Matrix3Xd subset;
  const bool use_coreset =
      options.coreset_grid > 0 && static_cast<std::size_t>(n) > options.coreset_min_points;
  if (use_coreset) {
    const auto idx = coreset(points, mean, pca, qlo, range, options.coreset_grid);
    subset.resize(3, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k)
      subset.col(static_cast<Eigen::Index>(k)) = points.col(idx[k]) - mean;
  } else {
    subset = points.colwise() - mean;
  }
  st.coreset_points = static_cast<std::size_t>(subset.cols());
  st.seconds_prepare = lap();
  const Hull hull = qhull_3d(subset, true);
  Eigen::Matrix3Xd H;
  if (hull.vertices.size() >= 4) {
    H.resize(3, static_cast<Eigen::Index>(hull.vertices.size()));
    for (std::size_t k = 0; k < hull.vertices.size(); ++k)
      H.col(static_cast<Eigen::Index>(k)) = subset.col(hull.vertices[k]);
  } else if (range(2) <= 1e-6 * scale) {
    st.degenerate = true;  // too flat for qhull
    return planar_box(points, pca);
  } else {
    H = subset;
  }
  st.hull_vertices = static_cast<std::size_t>(H.cols());
  st.seconds_hull = lap();

  Workspace ws;
  std::vector<Frame> candidates;
  Frame pca_frame;
  pca_frame.R = pca;
  pca_frame.volume = volume_in(H, pca, ws);
  candidates.push_back(pca_frame);
  for (int k = 0; k < 3; ++k) candidates.push_back(solve_direction(H, pca.row(k).transpose(), ws));
  // Hemisphere grid (Fibonacci spiral) in the PCA frame.
  const int N = std::max(options.grid_directions, 0);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  // The seed turns the spiral about the PCA axis (a different, equally spaced grid).
  const double phi0 =
      2.0 * kPi * static_cast<double>((options.seed * 0x9E3779B97F4A7C15ULL) >> 11) * 0x1.0p-53;
  for (int i = 0; i < N; ++i) {
    const double z = (i + 0.5) / N;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = phi0 + golden * i;
    const Eigen::Vector3d local(r * std::cos(phi), r * std::sin(phi), z);
    candidates.push_back(solve_direction(H, pca.transpose() * local, ws));
  }
  // Normals of the largest hull facets (a face of the optimum is often flush with a facet).
  std::vector<std::pair<double, Eigen::Vector3d>> facets = hull.facets;
  std::stable_sort(facets.begin(), facets.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Eigen::Vector3d> used;
  for (const auto& [area, normal] : facets) {
    if (static_cast<int>(used.size()) >= options.facet_directions) break;
    if (!(area > 0) || !normal.allFinite()) continue;
    bool dup = false;
    for (const auto& u : used) dup = dup || std::abs(u.dot(normal)) > 0.9999;
    if (dup) continue;
    used.push_back(normal);
    candidates.push_back(solve_direction(H, normal, ws));
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Frame& a, const Frame& b) { return a.volume < b.volume; });

  std::vector<Frame> starts;
  for (const Frame& c : candidates) {
    if (static_cast<int>(starts.size()) >= std::max(options.refine_starts, 1)) break;
    bool dup = false;
    for (const Frame& s : starts) dup = dup || same_frame(s.R, c.R);
    if (!dup) starts.push_back(c);
  }
  // Polish each start; the winner's extents are then taken exactly over all points.
  const double radius = std::sqrt(H.colwise().squaredNorm().maxCoeff());
  Frame best = pca_frame;
  for (const Frame& s : starts) {
    const Frame f = refine(H, s, radius, 0.05, ws);
    if (f.volume < best.volume) best = f;
  }
  // A coreset taken in the frame found is nearly exact for rotations close to it (a column extreme
  // misses the true support point only by cell * sin(angle to the column axis)); polish on it.
  if (use_coreset && options.polish) {
    best.R = orthonormalise(best.R);
    Eigen::Vector3d lo, hi;
    extent_in(H, best.R, lo, hi);
    const auto idx = coreset(points, mean, best.R, lo, hi - lo, options.coreset_grid);
    Eigen::Matrix3Xd C(3, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k)
      C.col(static_cast<Eigen::Index>(k)) = points.col(idx[k]) - mean;
    // Only points that can touch a face within 0.03 rad of the frame matter to the polish (0.01 rad
    // when that is still a large set, e.g. a cylinder's mantle).
    const double radius_all = std::sqrt(C.colwise().squaredNorm().maxCoeff());
    active_set(C, best.R, 0.03, radius_all, ws);
    if (ws.ax.size() > 3000) active_set(C, best.R, 0.01, radius_all, ws);
    C.resize(3, static_cast<Eigen::Index>(ws.ax.size()));
    for (std::size_t k = 0; k < ws.ax.size(); ++k)
      C.col(static_cast<Eigen::Index>(k)) << ws.ax[k], ws.ay[k], ws.az[k];
    st.polish_points = static_cast<std::size_t>(C.cols());
    Frame start = best;
    start.volume = volume_in(C, start.R, ws);
    const double radius_c = std::sqrt(C.colwise().squaredNorm().maxCoeff());
    const Frame polished = refine(C, start, radius_c, 0.004, ws);
    if (polished.volume < start.volume) best = polished;
  }
  st.seconds_search = lap();
  const OrientedBox result = box_with_axes(points, orthonormalise(best.R));
  st.seconds_extents = lap();
  st.candidates = ws.candidates;
  st.evaluations = ws.evaluations;
  return result;
}

}  // namespace gk::host
