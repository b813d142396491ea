// Fit-and-split: per box, the best cut over its three face projections, then MVBBs of both halves
// and the volume-gain test, breadth first.
#include "host/decomposition/fit_and_split.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "host/decomposition/hull2d.hpp"
#include "host/decomposition/split_gain.hpp"

namespace gk::host {
namespace {

inline double side_of(const Eigen::Vector2d& a, const Eigen::Vector2d& d, const Eigen::Vector2d& p) {
  return d.x() * (p.y() - a.y()) - d.y() * (p.x() - a.x());
}

bool lex_less(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
}

// A face projection reduced for the cut search. The projection is rasterised; `points` are, for each
// boundary cell (occupied, with an empty 4-neighbour or on the raster border), its extreme point
// towards each empty neighbour, sorted lexicographically. `occupied` is the raster itself.
struct Silhouette {
  Points2 points;
  std::vector<std::uint8_t> occupied;
  double lo_x = 0, lo_y = 0, cell = 0;
  int nx = 0, ny = 0;

  bool occ(int x, int y) const {
    return x >= 0 && y >= 0 && x < nx && y < ny &&
           occupied[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x)];
  }
  bool occ_at(const Eigen::Vector2d& p) const {
    return occ(static_cast<int>(std::floor((p.x() - lo_x) / cell)),
               static_cast<int>(std::floor((p.y() - lo_y) / cell)));
  }
};

Silhouette silhouette(const Points2& pts, double lo_x, double lo_y, double size_x, double size_y, int grid) {
  Silhouette out;
  const double side = std::max(size_x, size_y);
  if (!(side > 0.0)) return out;
  out.lo_x = lo_x;
  out.lo_y = lo_y;
  out.cell = side / grid;
  out.nx = std::max(1, static_cast<int>(std::ceil(size_x / out.cell)));
  out.ny = std::max(1, static_cast<int>(std::ceil(size_y / out.cell)));
  const int nx = out.nx, ny = out.ny;
  const std::size_t ncell = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  std::vector<int> ext(ncell * 4, -1);  // indices of the min x, max x, min y, max y point per cell
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int cx = std::clamp(static_cast<int>((pts[i].x() - lo_x) / out.cell), 0, nx - 1);
    const int cy = std::clamp(static_cast<int>((pts[i].y() - lo_y) / out.cell), 0, ny - 1);
    int* e = &ext[4 * (static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx) +
                       static_cast<std::size_t>(cx))];
    const int ii = static_cast<int>(i);
    if (e[0] < 0) {
      e[0] = e[1] = e[2] = e[3] = ii;
      continue;
    }
    if (pts[i].x() < pts[static_cast<std::size_t>(e[0])].x()) e[0] = ii;
    if (pts[i].x() > pts[static_cast<std::size_t>(e[1])].x()) e[1] = ii;
    if (pts[i].y() < pts[static_cast<std::size_t>(e[2])].y()) e[2] = ii;
    if (pts[i].y() > pts[static_cast<std::size_t>(e[3])].y()) e[3] = ii;
  }
  out.occupied.resize(ncell);
  for (std::size_t c = 0; c < ncell; ++c) out.occupied[c] = ext[4 * c] >= 0;
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      if (!out.occ(x, y)) continue;
      const bool open[4] = {!out.occ(x - 1, y), !out.occ(x + 1, y), !out.occ(x, y - 1), !out.occ(x, y + 1)};
      const int* e = &ext[4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) +
                               static_cast<std::size_t>(x))];
      for (int k = 0; k < 4; ++k) {
        if (!open[k]) continue;
        bool dup = false;
        for (int m = 0; m < k; ++m) dup = dup || (open[m] && e[m] == e[k]);
        if (!dup) out.points.push_back(pts[static_cast<std::size_t>(e[k])]);
      }
    }
  }
  std::sort(out.points.begin(), out.points.end(), lex_less);
  return out;
}

struct FaceCut {
  double ratio = 1.0;
  Eigen::Vector2d a, b;
  bool valid = false;
  int tried = 0;
};

// Hull areas of the two sides of a cut line, without copying points: one forward pass builds both
// lower chains, one backward pass both upper chains (monotone chain); the shoelace sums of the chains
// give the areas. The region's extent along the cut line on each side (first and last occupied
// raster cell next to the line) is added to that side, so a half's hull reaches the line wherever the
// region does; without it, long cuts would lose a sliver of about one cell along the line.
struct HalfAreas {
  std::vector<std::uint8_t> side;
  std::vector<int> stack[2];
  std::vector<Eigen::Vector2d> merged;

  static double cross3(const Eigen::Vector2d& o, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return (p.x() - o.x()) * (q.y() - o.y()) - (p.y() - o.y()) * (q.x() - o.x());
  }

  // Returns false when a side is empty.
  bool compute(const Silhouette& sil, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double& area0,
               double& area1) {
    const Points2& pts = sil.points;
    const Eigen::Vector2d d = b - a;
    // Points within half a cell of the line are left to the line extents below (a cut along a flush
    // boundary would otherwise hand a few boundary points to the wrong side).
    const double band = 0.5 * sil.cell * d.norm();  // in side_of units
    std::size_t count0 = 0, count1 = 0;
    for (const auto& p : pts) {
      const double sd = side_of(a, d, p);
      count0 += sd >= 0;
      count1 += sd < 0;
    }
    if (count0 == 0 || count1 == 0) return false;
    // Occupied extent along the line, per side: sampled every half cell, half a cell off the line
    // towards that side (a line running along the region's boundary then reaches only the side that
    // is really there).
    const int steps = std::max(2, static_cast<int>(std::ceil(2.0 * d.norm() / sil.cell)));
    const Eigen::Vector2d off =
        Eigen::Vector2d(-d.y(), d.x()).normalized() * (0.5 * sil.cell);  // towards side 0
    Eigen::Vector2d extra[4];
    std::uint8_t extra_side[4];
    int n_extra = 0;
    for (int sd = 0; sd < 2; ++sd) {
      const Eigen::Vector2d shift = sd == 0 ? off : Eigen::Vector2d(-off);
      int first = -1, last = -1;
      for (int k = 0; k <= steps; ++k) {
        if (sil.occ_at(a + d * (static_cast<double>(k) / steps) + shift)) {
          if (first < 0) first = k;
          last = k;
        }
      }
      if (first < 0) continue;
      extra[n_extra] = a + d * (static_cast<double>(first) / steps);
      extra_side[n_extra++] = static_cast<std::uint8_t>(sd);
      if (last != first) {
        extra[n_extra] = a + d * (static_cast<double>(last) / steps);
        extra_side[n_extra++] = static_cast<std::uint8_t>(sd);
      }
    }
    // Merge the line points into the sorted sequence (insertion sort of at most 4).
    for (int i = 1; i < n_extra; ++i) {
      for (int j = i; j > 0 && lex_less(extra[j], extra[j - 1]); --j) {
        std::swap(extra[j], extra[j - 1]);
        std::swap(extra_side[j], extra_side[j - 1]);
      }
    }
    merged.clear();
    side.clear();
    int e = 0;
    for (const auto& p : pts) {
      while (e < n_extra && lex_less(extra[e], p)) {
        merged.push_back(extra[e]);
        side.push_back(extra_side[e++]);
      }
      const double sd = side_of(a, d, p);
      if (std::abs(sd) <= band) continue;
      merged.push_back(p);
      side.push_back(sd > 0 ? 0 : 1);
    }
    while (e < n_extra) {
      merged.push_back(extra[e]);
      side.push_back(extra_side[e++]);
    }
    const std::size_t n = merged.size();
    double area[2] = {0.0, 0.0};
    auto push = [&](std::vector<int>& h, std::size_t i) {
      while (h.size() >= 2 && cross3(merged[static_cast<std::size_t>(h[h.size() - 2])],
                                     merged[static_cast<std::size_t>(h.back())], merged[i]) <= 0) {
        h.pop_back();
      }
      h.push_back(static_cast<int>(i));
    };
    for (int pass = 0; pass < 2; ++pass) {
      stack[0].clear();
      stack[1].clear();
      for (std::size_t t = 0; t < n; ++t) {
        const std::size_t i = pass == 0 ? t : n - 1 - t;
        push(stack[side[i]], i);
      }
      for (int sd = 0; sd < 2; ++sd) {
        const std::vector<int>& h = stack[sd];
        for (std::size_t k = 0; k + 1 < h.size(); ++k) {
          const Eigen::Vector2d& p = merged[static_cast<std::size_t>(h[k])];
          const Eigen::Vector2d& q = merged[static_cast<std::size_t>(h[k + 1])];
          area[sd] += p.x() * q.y() - q.x() * p.y();
        }
      }
    }
    area0 = 0.5 * area[0];
    area1 = 0.5 * area[1];
    return true;
  }
};

// Steps 2-5 of the cut search (fit_and_split.hpp) on one projection.
FaceCut best_cut_2d(const Silhouette& sil, double larger_side, const DecomposeOptions& opt) {
  FaceCut best;
  Points2 hull;
  convex_hull_2d_sorted(sil.points.data(), sil.points.size(), hull);
  const double area = polygon_area(hull);
  if (hull.size() < 3 || !(area > 0.0)) return best;
  // Long hull segments and their samples (ends included).
  const int n = std::max(opt.samples_per_segment, 2);
  const double min_len = opt.min_segment_fraction * larger_side;
  std::vector<std::vector<Eigen::Vector2d>> samples;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d p = hull[i], q = hull[(i + 1) % hull.size()];
    if ((q - p).norm() < min_len) continue;
    std::vector<Eigen::Vector2d> s;
    for (int k = 0; k < n; ++k) s.push_back(p + (q - p) * (static_cast<double>(k) / (n - 1)));
    samples.push_back(std::move(s));
  }
  const double eps = 1e-9 * larger_side;
  HalfAreas halves;
  for (std::size_t s0 = 0; s0 < samples.size(); ++s0) {
    for (std::size_t s1 = s0 + 1; s1 < samples.size(); ++s1) {
      for (const auto& a : samples[s0]) {
        for (const auto& b : samples[s1]) {
          if ((b - a).norm() < eps) continue;
          ++best.tried;
          double a0 = 0, a1 = 0;
          if (!halves.compute(sil, a, b, a0, a1)) continue;
          const double ratio = (a0 + a1) / area;
          if (ratio < best.ratio) {
            best.ratio = ratio;
            best.a = a;
            best.b = b;
            best.valid = true;
          }
        }
      }
    }
  }
  return best;
}

Box make_box(const OrientedBox& ob) {
  Box b;
  b.center = ob.center;
  b.axes = ob.axes;
  b.extents = ob.extents;
  finish_box_geometry(b);
  return b;
}

OrientedBox fit(const Eigen::Matrix3Xd& cloud, const std::vector<std::uint32_t>& idx, const MvbbOptions& opt,
                Eigen::Matrix3Xd& scratch) {
  scratch.resize(3, static_cast<Eigen::Index>(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) scratch.col(static_cast<Eigen::Index>(k)) = cloud.col(idx[k]);
  return minimum_volume_box(scratch, opt);
}

}  // namespace

BoxCut best_cut(const Eigen::Matrix3Xd& cloud, const std::vector<std::uint32_t>& indices,
                const Eigen::Vector3d& center, const Eigen::Matrix3d& axes, const Eigen::Vector3d& extents,
                const DecomposeOptions& options, std::array<BoxCut, 3>* per_projection) {
  BoxCut out;
  if (per_projection) per_projection->fill(BoxCut());
  if (indices.size() < 2) return out;
  Points2 proj(indices.size());
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const Eigen::RowVector3d ri = axes.row(i), rj = axes.row(j);
    for (std::size_t m = 0; m < indices.size(); ++m) {
      const Eigen::Vector3d d = cloud.col(indices[m]) - center;
      proj[m] = Eigen::Vector2d(ri * d, rj * d);
    }
    const double ei = extents(i), ej = extents(j);
    const Silhouette sil =
        silhouette(proj, -0.5 * ei, -0.5 * ej, ei, ej, std::max(options.projection_grid, 4));
    const FaceCut fc = best_cut_2d(sil, std::max(ei, ej), options);
    out.cuts_tried += fc.tried;
    if (!fc.valid) continue;
    BoxCut c;
    c.valid = true;
    c.area_ratio = fc.ratio;
    c.projection_axis = k;
    c.a = fc.a;
    c.b = fc.b;
    // side_of(a, d, p) = d.x (p.y - a.y) - d.y (p.x - a.x) >= 0, with p = (ri . (x - c), rj . (x - c)).
    const Eigen::Vector2d dd = fc.b - fc.a;
    const Eigen::Vector3d nrm = dd.x() * axes.row(j).transpose() - dd.y() * axes.row(i).transpose();
    const double off = -nrm.dot(center) - (dd.x() * fc.a.y() - dd.y() * fc.a.x());
    const double len = nrm.norm();
    c.plane_normal = nrm / len;
    c.plane_offset = off / len;
    c.cuts_tried = fc.tried;
    c.cell = sil.cell;
    if (per_projection) (*per_projection)[static_cast<std::size_t>(k)] = c;
    if (c.area_ratio < out.area_ratio) {
      const int tried = out.cuts_tried;
      out = c;
      out.cuts_tried = tried;
    }
  }
  return out;
}

void snap_cut(const Eigen::Matrix3Xd& cloud, const std::vector<std::uint32_t>& indices,
              const Eigen::Matrix3d& axes, BoxCut& cut) {
  if (!cut.valid || !(cut.cell > 0.0) || indices.size() < 4) return;
  const double w = cut.cell;
  // Points farther than the window from the plane stay where they are; their boxes are fixed.
  Eigen::Vector3d lo[2], hi[2];
  for (int s = 0; s < 2; ++s) {
    lo[s].setConstant(INFINITY);
    hi[s].setConstant(-INFINITY);
  }
  std::vector<std::pair<double, Eigen::Vector3d>> window;
  for (std::uint32_t i : indices) {
    const Eigen::Vector3d p = cloud.col(i);
    const double d = cut.plane_normal.dot(p) + cut.plane_offset;
    const Eigen::Vector3d q = axes * p;
    if (d > w) {
      lo[0] = lo[0].cwiseMin(q);
      hi[0] = hi[0].cwiseMax(q);
    } else if (d < -w) {
      lo[1] = lo[1].cwiseMin(q);
      hi[1] = hi[1].cwiseMax(q);
    } else {
      window.emplace_back(d, q);
    }
  }
  if (window.empty()) return;
  std::sort(window.begin(), window.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t m = window.size();
  // Split position k: window[0..k) go to side 1 (negative), window[k..m) to side 0.
  std::vector<Eigen::Vector3d> slo(m + 1), shi(m + 1);  // suffix boxes of side 0
  slo[m] = lo[0];
  shi[m] = hi[0];
  for (std::size_t k = m; k-- > 0;) {
    slo[k] = slo[k + 1].cwiseMin(window[k].second);
    shi[k] = shi[k + 1].cwiseMax(window[k].second);
  }
  auto vol = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (b - a).minCoeff() < 0 ? 0.0 : (b - a).prod();
  };
  Eigen::Vector3d plo = lo[1], phi = hi[1];
  // Candidate positions: the current one first so that ties keep the cut where it was.
  std::size_t current = 0;
  while (current < m && window[current].first < 0) ++current;
  std::size_t best_k = current;
  double best = INFINITY;
  for (std::size_t k = 0; k <= m; ++k) {
    const double v = vol(plo, phi) + vol(slo[k], shi[k]);
    const bool both = (k > 0 || lo[1].x() <= hi[1].x()) && (k < m || lo[0].x() <= hi[0].x());
    if (both && (v < best * (1.0 - 1e-9) || (k == current && v <= best))) {
      best = v;
      best_k = k;
    }
    if (k < m) {
      plo = plo.cwiseMin(window[k].second);
      phi = phi.cwiseMax(window[k].second);
    }
  }
  if (best_k == current) return;
  // Put the plane midway between the neighbouring window points of the chosen position.
  const double before = best_k > 0 ? window[best_k - 1].first : -w;
  const double after = best_k < m ? window[best_k].first : w;
  cut.plane_offset -= 0.5 * (before + after);
}

BoxTree decompose(const Eigen::Matrix3Xd& cloud, const DecomposeOptions& options) {
  if (cloud.cols() == 0) throw std::invalid_argument("decompose: empty cloud");
  if (!cloud.allFinite()) throw std::invalid_argument("decompose: non-finite point");
  if (!(options.gain > 0.0 && options.gain <= 1.0))
    throw std::invalid_argument("decompose: gain must be in (0, 1]");
  if (!(options.min_thickness_m >= 0.0) || !std::isfinite(options.min_thickness_m))
    throw std::invalid_argument("decompose: min_thickness_m must be finite and >= 0");
  if (cloud.cols() > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("decompose: cloud too large");
  BoxTree tree;
  tree.points = cloud;
  tree.build_gain = options.gain;
  tree.min_points = options.min_points;

  Box root = make_box(minimum_volume_box(cloud, options.mvbb));
  root.id = 0;
  root.num_points = static_cast<std::size_t>(cloud.cols());
  root.point_indices.resize(root.num_points);
  for (std::size_t i = 0; i < root.num_points; ++i) root.point_indices[i] = static_cast<std::uint32_t>(i);
  tree.boxes.push_back(std::move(root));
  tree.root_id = 0;

  Eigen::Matrix3Xd scratch;
  double frontier = tree.boxes[0].volume;
  std::deque<BoxId> queue{0};
  while (!queue.empty()) {
    const BoxId id = queue.front();
    queue.pop_front();
    Box& p = tree.box(id);
    p.leaf = true;
    if (p.level >= options.max_depth || p.num_points <= std::max<std::size_t>(options.min_points, 1))
      continue;
    std::array<BoxCut, 3> per{};
    const BoxCut cut = best_cut(cloud, p.point_indices, p.center, p.axes, p.extents, options, &per);
    if (!cut.valid) continue;
    std::vector<BoxCut> tries{cut};
    if (options.projections_fitted > 1) {
      std::vector<BoxCut> ranked;
      for (const BoxCut& c : per) {
        if (c.valid && c.projection_axis != cut.projection_axis) ranked.push_back(c);
      }
      std::stable_sort(ranked.begin(), ranked.end(),
                       [](const BoxCut& x, const BoxCut& y) { return x.area_ratio < y.area_ratio; });
      for (const BoxCut& c : ranked) {
        if (static_cast<int>(tries.size()) < options.projections_fitted) tries.push_back(c);
      }
    }
    // Fit both halves of each tried cut; keep the smallest V(C1) + V(C2) (ties: the first).
    std::size_t dropped = 0;
    std::vector<Box> kids;
    double split_volume = std::numeric_limits<double>::infinity();
    for (BoxCut& c : tries) {
      snap_cut(cloud, p.point_indices, p.axes, c);
      std::vector<std::uint32_t> half[2];
      for (std::uint32_t i : p.point_indices) {
        half[c.plane_normal.dot(cloud.col(i)) + c.plane_offset >= 0 ? 0 : 1].push_back(i);
      }
      if (half[0].empty() || half[1].empty()) continue;
      std::size_t try_dropped = 0;
      std::vector<Box> try_kids;
      double try_volume = 0.0;
      bool too_thin = false;
      for (auto& h : half) {
        if (h.size() < options.min_points) {
          try_dropped += h.size();
          continue;
        }
        Box b = make_box(fit(cloud, h, options.mvbb, scratch));
        too_thin = too_thin || b.extents.minCoeff() < options.min_thickness_m;
        b.num_points = h.size();
        b.point_indices = std::move(h);
        try_volume += b.volume;
        try_kids.push_back(std::move(b));
      }
      if (too_thin || try_kids.empty() || !(try_volume < split_volume)) continue;
      split_volume = try_volume;
      kids = std::move(try_kids);
      dropped = try_dropped;
    }
    if (kids.empty()) continue;
    Box& parent = tree.box(id);
    parent.split_volume = split_volume;
    parent.split_gain = split_gain(parent.volume, split_volume, frontier - parent.volume);
    if (!(parent.split_gain < options.gain)) continue;
    frontier += split_volume - parent.volume;
    parent.leaf = false;
    parent.dropped_points = dropped;
    const int level = parent.level + 1;
    std::vector<BoxId> child_ids;
    for (Box& c : kids) {
      c.id = static_cast<BoxId>(tree.boxes.size()) + static_cast<BoxId>(child_ids.size());
      c.parent = id;
      c.level = level;
      child_ids.push_back(c.id);
    }
    tree.box(id).children = child_ids;
    for (Box& c : kids) {
      queue.push_back(c.id);
      tree.boxes.push_back(std::move(c));
    }
  }
  annotate_faces(tree, options.faces);
  return tree;
}

BoxTree prune(const BoxTree& tree, double t, const FaceAnnotationOptions& faces) {
  BoxTree out;
  out.points = tree.points;
  out.build_gain = std::min(t, tree.build_gain);
  out.min_points = tree.min_points;
  if (tree.empty()) return out;
  t = out.build_gain;
  // Replays the build (as BoxTree::leaves_at does), recording each visited box's gain at t; ids follow
  // the breadth-first visiting order, which is the order a build at t would create them in.
  std::vector<BoxId> new_id(tree.boxes.size(), kNoBox);
  double frontier = tree.root().volume;
  std::deque<BoxId> queue{tree.root_id};
  while (!queue.empty()) {
    const BoxId id = queue.front();
    queue.pop_front();
    const Box& src = tree.box(id);
    Box b = src;
    new_id[static_cast<std::size_t>(id)] = static_cast<BoxId>(out.boxes.size());
    b.id = new_id[static_cast<std::size_t>(id)];
    b.parent = src.parent == kNoBox ? kNoBox : new_id[static_cast<std::size_t>(src.parent)];
    if (std::isfinite(src.split_volume))
      b.split_gain = split_gain(src.volume, src.split_volume, frontier - src.volume);
    const bool expand = !src.children.empty() && b.split_gain < t;
    b.leaf = !expand;
    if (expand) {
      frontier += src.split_volume - src.volume;
      for (BoxId c : src.children) queue.push_back(c);
    } else {
      b.children.clear();
      b.dropped_points = 0;
    }
    out.boxes.push_back(std::move(b));
  }
  for (Box& b : out.boxes) {
    for (BoxId& c : b.children) c = new_id[static_cast<std::size_t>(c)];
  }
  out.root_id = 0;
  annotate_faces(out, faces);
  return out;
}

}  // namespace gk::host
