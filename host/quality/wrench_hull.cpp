// 6D convex hull and origin inner radius via reentrant qhull. See wrench_hull.hpp.
#include "host/quality/wrench_hull.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace gk::host::quality {
namespace {

constexpr int kDim = 6;
constexpr double kSixFactorial = 720.0;

// Captures qhull's messages in memory instead of printing them.
class MessageSink {
 public:
  MessageSink() : file_(open_memstream(&buffer_, &size_)) {}
  ~MessageSink() {
    if (file_ != nullptr) std::fclose(file_);
    std::free(buffer_);
  }
  MessageSink(const MessageSink&) = delete;
  MessageSink& operator=(const MessageSink&) = delete;
  FILE* file() const { return file_; }
  std::string first_line() {
    if (file_ == nullptr) return {};
    std::fflush(file_);
    if (buffer_ == nullptr) return {};
    std::string text(buffer_, size_);
    const auto start = text.find_first_not_of(" \n");
    if (start == std::string::npos) return {};
    const auto end = text.find('\n', start);
    return text.substr(start, end == std::string::npos ? std::string::npos : end - start);
  }

 private:
  char* buffer_ = nullptr;
  size_t size_ = 0;
  FILE* file_ = nullptr;
};

// One qhull instance (qhT is large: keep it on the heap). Frees qhull's memory on destruction.
class QhullSession {
 public:
  QhullSession() : qh_(std::make_unique<qhT>()) { qh_zero(qh_.get(), sink_.file()); }
  ~QhullSession() {
    qh_freeqhull(qh_.get(), !qh_ALL);
    int curlong = 0;
    int totlong = 0;
    qh_memfreeshort(qh_.get(), &curlong, &totlong);
  }
  QhullSession(const QhullSession&) = delete;
  QhullSession& operator=(const QhullSession&) = delete;
  qhT* get() { return qh_.get(); }
  // Builds the hull of `count` points stored row-major in `coords` (which must outlive the session).
  // Returns an empty string on success, else qhull's first message line.
  std::string build(double* coords, int count, const std::string& flags) {
    std::string command = "qhull " + flags;
    const int exitcode =
        qh_new_qhull(qh_.get(), kDim, count, coords, False, command.data(), nullptr, sink_.file());
    if (exitcode == 0) return {};
    std::string message = sink_.first_line();
    return message.empty() ? "qhull exit code " + std::to_string(exitcode) : message;
  }
  std::string message() { return sink_.first_line(); }

 private:
  MessageSink sink_;  // destroyed after qh_ (declared first)
  std::unique_ptr<qhT> qh_;
};

struct RankInfo {
  int rank = 0;
  Wrench centroid = Wrench::Zero();
  double scale = 0.0;  // max |point|
};

RankInfo affine_rank(const std::vector<Wrench>& points, double tolerance) {
  RankInfo info;
  if (points.empty()) return info;
  for (const auto& p : points) {
    info.centroid += p;
    info.scale = std::max(info.scale, p.norm());
  }
  info.centroid /= static_cast<double>(points.size());
  Eigen::Matrix<double, kDim, kDim> scatter = Eigen::Matrix<double, kDim, kDim>::Zero();
  for (const auto& p : points) {
    const Wrench d = p - info.centroid;
    scatter.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kDim, kDim>> eig(scatter, Eigen::EigenvaluesOnly);
  const auto& ev = eig.eigenvalues();  // ascending; singular values are their square roots
  const double smax = std::sqrt(std::max(ev[kDim - 1], 0.0));
  for (int i = 0; i < kDim; ++i) {
    const double s = std::sqrt(std::max(ev[i], 0.0));
    if (s > tolerance * smax && s > std::numeric_limits<double>::min()) ++info.rank;
  }
  return info;
}

std::vector<double> row_major(const std::vector<Wrench>& points) {
  std::vector<double> coords(points.size() * kDim);
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < kDim; ++k) coords[i * kDim + static_cast<size_t>(k)] = points[i][k];
  return coords;
}

struct FullRun {
  bool ok = false;
  std::vector<HullFacet> facets;
  double volume = 0.0;
  std::string message;
};

FullRun run_full(const std::vector<Wrench>& points, const std::string& flags, const Wrench& interior) {
  FullRun run;
  std::vector<double> coords = row_major(points);
  QhullSession session;
  run.message = session.build(coords.data(), static_cast<int>(points.size()), flags);
  if (!run.message.empty()) return run;
  qhT* qh = session.get();
  if (!qh->hasTriangulation && flags != "Q0" && flags != "QJ") qh_triangulate(qh);
  Eigen::Matrix<double, kDim, kDim> simplex;
  for (facetT* facet = qh->facet_list; facet != nullptr && facet->next != nullptr; facet = facet->next) {
    if (facet->visible) continue;
    if (facet->normal != nullptr) {
      HullFacet hf;
      for (int i = 0; i < kDim; ++i) hf.normal[i] = facet->normal[i];
      hf.offset = facet->offset;
      if (hf.normal.allFinite() && std::isfinite(hf.offset)) run.facets.push_back(hf);
    }
    if (facet->vertices != nullptr && qh_setsize(qh, facet->vertices) == kDim) {
      for (int v = 0; v < kDim; ++v) {
        const auto* vertex = static_cast<const vertexT*>(facet->vertices->e[v].p);
        for (int i = 0; i < kDim; ++i) simplex(i, v) = vertex->point[i] - interior[i];
      }
      const double det = simplex.partialPivLu().determinant();
      if (std::isfinite(det)) run.volume += std::abs(det) / kSixFactorial;
    }
  }
  run.ok = !run.facets.empty();
  if (!run.ok) run.message = "qhull returned no facets";
  return run;
}

std::vector<std::string> method_sequence(HullMethod method) {
  switch (method) {
    case HullMethod::kUnmerged:
      return {"Q0"};
    case HullMethod::kTriangulated:
      return {"Qt"};
    case HullMethod::kJoggled:
      return {"QJ"};
    case HullMethod::kAuto:
      break;
  }
  return {"Q0", "Qt", "QJ"};
}

// Nearest-facet refinement on an existing qhull hull. Only trivially destructible locals: qhull reports
// errors by longjmp to qh->errexit. Returns 0 on success (radius/inside set), non-zero on a qhull error.
int refine_nearest_facet(qhT* qh, double* all, int count, double tol, double* radius, int* inside,
                         int* added) {
  *radius = 0.0;
  *inside = 0;
  if (setjmp(qh->errexit)) {
    qh->NOerrexit = True;
    return 1;
  }
  qh->NOerrexit = False;
  for (int iteration = 0; iteration <= count; ++iteration) {
    facetT* nearest = nullptr;
    double nearest_distance = std::numeric_limits<double>::infinity();
    facetT* beyond = nullptr;
    double beyond_offset = -std::numeric_limits<double>::infinity();
    for (facetT* f = qh->facet_list; f != nullptr && f->next != nullptr; f = f->next) {
      if (f->visible || f->normal == nullptr) continue;
      if (f->offset > beyond_offset) {
        beyond_offset = f->offset;
        beyond = f;
      }
      if (-f->offset < nearest_distance) {
        nearest_distance = -f->offset;
        nearest = f;
      }
    }
    if (nearest == nullptr) break;
    const bool origin_outside = beyond_offset >= -tol;
    facetT* facet = origin_outside ? beyond : nearest;
    int best = -1;
    double support = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < count; ++i) {
      const double* p = all + static_cast<ptrdiff_t>(i) * kDim;
      double s = 0.0;
      for (int k = 0; k < kDim; ++k) s += facet->normal[k] * p[k];
      if (s > support) {
        support = s;
        best = i;
      }
    }
    if (support + facet->offset <= tol) {  // the facet supports the whole set
      qh->NOerrexit = True;
      *inside = origin_outside ? 0 : 1;
      *radius = origin_outside ? 0.0 : nearest_distance;
      return 0;
    }
    ++*added;
    if (!qh_addpoint(qh, all + static_cast<ptrdiff_t>(best) * kDim, facet, False)) break;
  }
  qh->NOerrexit = True;
  return 2;
}

}  // namespace

WrenchHull compute_wrench_hull(const std::vector<Wrench>& points, const HullOptions& options) {
  WrenchHull hull;
  const int n = static_cast<int>(points.size());
  for (const auto& p : points) {
    if (!p.allFinite()) {
      hull.diagnosis = "non-finite wrench";
      return hull;
    }
  }
  if (n == 0) {
    hull.diagnosis = "no wrenches";
    return hull;
  }
  const RankInfo info = affine_rank(points, options.flatness_tolerance);
  hull.affine_rank = info.rank;
  if (n < kDim + 1 || info.rank < kDim) {
    hull.diagnosis = n < kDim + 1 ? "fewer than 7 wrenches" : "wrenches span fewer than 6 dimensions";
    return hull;
  }
  FullRun run;
  std::string errors;
  for (const auto& flags : method_sequence(options.method)) {
    run = run_full(points, flags, info.centroid);
    if (run.ok) {
      hull.method_used = flags;
      break;
    }
    errors += (errors.empty() ? "" : "; ") + flags + ": " + run.message;
  }
  if (!run.ok) {
    hull.diagnosis = "qhull failed: " + errors;
    return hull;
  }
  hull.full_dimensional = run.volume > 0.0;
  hull.volume = run.volume;
  hull.facets = std::move(run.facets);
  if (!hull.full_dimensional) {
    hull.facets.clear();
    hull.diagnosis = "hull has zero volume";
  }
  return hull;
}

InnerRadius origin_inner_radius(const std::vector<Wrench>& points, const HullOptions& options) {
  InnerRadius result;
  const int n = static_cast<int>(points.size());
  for (const auto& p : points) {
    if (!p.allFinite()) {
      result.diagnosis = "non-finite wrench";
      return result;
    }
  }
  const RankInfo info = affine_rank(points, options.flatness_tolerance);
  result.affine_rank = info.rank;
  if (n < kDim + 1 || info.rank < kDim) {
    result.diagnosis = n == 0         ? "no wrenches"
                       : n < kDim + 1 ? "fewer than 7 wrenches"
                                      : "wrenches span fewer than 6 dimensions";
    return result;
  }
  auto fallback = [&] {
    const WrenchHull hull = compute_wrench_hull(points, options);
    result.radius = inner_ball_radius(hull);
    result.origin_inside = result.radius > 0.0;
    result.points_in_hull = n;
    result.used_full_hull = true;
    result.method_used = hull.method_used;
    result.diagnosis = hull.diagnosis;
    if (result.diagnosis.empty() && !result.origin_inside)
      result.diagnosis = "origin not strictly inside the hull";
    return result;
  };
  if (options.method == HullMethod::kJoggled) return fallback();

  // Seed: the points extreme along +-each coordinate axis.
  std::vector<int> seed;
  for (int k = 0; k < kDim; ++k) {
    int lo = 0;
    int hi = 0;
    for (int i = 1; i < n; ++i) {
      if (points[static_cast<size_t>(i)][k] < points[static_cast<size_t>(lo)][k]) lo = i;
      if (points[static_cast<size_t>(i)][k] > points[static_cast<size_t>(hi)][k]) hi = i;
    }
    seed.push_back(lo);
    seed.push_back(hi);
  }
  std::sort(seed.begin(), seed.end());
  seed.erase(std::unique(seed.begin(), seed.end()), seed.end());
  // Make the seed span 6 dimensions: Gram-Schmidt on the seed, then add the points farthest from its
  // affine hull until it is full-dimensional (symmetric sets have many ties among the extremes).
  const Wrench origin = points[static_cast<size_t>(seed.front())];
  std::vector<Wrench> basis;
  auto residual = [&](const Wrench& p) {
    Wrench r = p - origin;
    for (const auto& b : basis) r -= b.dot(r) * b;
    return r;
  };
  const double span_tol = 1e-7 * std::max(info.scale, 1e-300);
  auto absorb = [&](int i) {
    const Wrench r = residual(points[static_cast<size_t>(i)]);
    if (r.norm() > span_tol && static_cast<int>(basis.size()) < kDim) basis.push_back(r.normalized());
  };
  for (int i : seed) absorb(i);
  while (static_cast<int>(basis.size()) < kDim) {
    int best = -1;
    double best_norm = span_tol;
    for (int i = 0; i < n; ++i) {
      const double d = residual(points[static_cast<size_t>(i)]).norm();
      if (d > best_norm) {
        best_norm = d;
        best = i;
      }
    }
    if (best < 0) break;
    absorb(best);
    seed.push_back(best);
  }
  std::sort(seed.begin(), seed.end());
  seed.erase(std::unique(seed.begin(), seed.end()), seed.end());
  std::vector<Wrench> seed_points;
  for (int i : seed) seed_points.push_back(points[static_cast<size_t>(i)]);
  std::vector<double> seed_coords = row_major(seed_points);
  std::vector<double> all_coords = row_major(points);
  const std::string flags = options.method == HullMethod::kTriangulated ? "" : "Q0";
  double radius = 0.0;
  int inside = 0;
  int added = 0;
  int status = 0;
  {
    QhullSession session;
    if (!session.build(seed_coords.data(), static_cast<int>(seed_points.size()), flags).empty()) {
      status = -1;
    } else {
      const double tol = 1e-10 * std::max(info.scale, 1e-300);
      status = refine_nearest_facet(session.get(), all_coords.data(), n, tol, &radius, &inside, &added);
    }
  }
  if (status != 0) return fallback();  // degenerate seed hull or a qhull error
  result.radius = inside != 0 ? radius : 0.0;
  result.origin_inside = inside != 0 && radius > 0.0;
  result.points_in_hull = static_cast<int>(seed_points.size()) + added;
  result.method_used = flags.empty() ? "incremental" : "incremental " + flags;
  if (!result.origin_inside) result.diagnosis = "origin not strictly inside the hull";
  return result;
}

double inner_ball_radius(const WrenchHull& hull, const Wrench& point) {
  if (!hull.full_dimensional || hull.facets.empty()) return 0.0;
  double radius = std::numeric_limits<double>::infinity();
  for (const auto& f : hull.facets) radius = std::min(radius, -(f.normal.dot(point) + f.offset));
  return (std::isfinite(radius) && radius > 0.0) ? radius : 0.0;
}

}  // namespace gk::host::quality
