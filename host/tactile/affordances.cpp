#include "host/tactile/affordances.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>

#include "host/decomposition/hull2d.hpp"
#include "host/tactile/point_grid.hpp"

namespace gk::host {
namespace {

double clamp01(double v) {
  return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
}

double accept(double bonus) {
  return 1.0 + 0.1 * clamp01(bonus);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Unit vector perpendicular to n.
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& n) {
  Eigen::Index k = 0;
  n.cwiseAbs().minCoeff(&k);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  e(k) = 1.0;
  return n.cross(e).normalized();
}

// Basis (e1, e2) of the plane with normal n.
void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  *e1 = any_perpendicular(n);
  *e2 = n.cross(*e1);
}

// The face's hull vertices in 3D.
std::vector<Eigen::Vector3d> hull_3d(const Face& f) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(f.hull.size());
  for (const auto& h : f.hull) out.push_back(f.centroid + h.x() * f.u + h.y() * f.v);
  return out;
}

// Projected convex polygon (CCW) of a face on the plane (origin o, basis e1, e2).
Points2 project_hull(const Face& f, const Eigen::Vector3d& o, const Eigen::Vector3d& e1,
                     const Eigen::Vector3d& e2) {
  Points2 pts;
  for (const auto& p : hull_3d(f)) pts.emplace_back((p - o).dot(e1), (p - o).dot(e2));
  return convex_hull_2d(pts);
}

// Area centroid of a CCW polygon (falls back to the vertex mean for degenerate ones).
Eigen::Vector2d polygon_centroid(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& x = p[i];
    const Eigen::Vector2d& y = p[(i + 1) % p.size()];
    const double w = cross2(x, y);
    a += w;
    c += w * (x + y);
  }
  if (std::abs(a) < 1e-14) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& x : p) m += x;
    return p.empty() ? m : Eigen::Vector2d(m / static_cast<double>(p.size()));
  }
  return c / (3.0 * a);
}

}  // namespace

const GraspAffordance* AffordanceResult::best() const {
  for (const auto& p : pairs)
    if (p.executable) return &p;
  return nullptr;
}

std::vector<Eigen::Vector3d> smooth_normals(const std::vector<OrientedPoint>& points, double radius_m) {
  std::vector<Eigen::Vector3d> out(points.size());
  PointGrid grid(radius_m);
  for (std::size_t i = 0; i < points.size(); ++i)
    grid.insert(static_cast<std::uint32_t>(i), points[i].position);
  const double r2 = radius_m * radius_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    grid.for_each_near(points[i].position, [&](std::uint32_t j) {
      if ((points[j].position - points[i].position).squaredNorm() <= r2) sum += points[j].normal;
    });
    const double n = sum.norm();
    out[i] = n > 1e-9 ? Eigen::Vector3d(sum / n) : points[i].normal.normalized();
  }
  return out;
}

void fit_face(const std::vector<OrientedPoint>& points, const std::vector<Eigen::Vector3d>& normals,
              Face* f) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  for (std::uint32_t i : f->points) {
    c += points[i].position;
    n += normals[i];
  }
  const double count = static_cast<double>(f->points.size());
  f->centroid = count > 0 ? Eigen::Vector3d(c / count) : c;
  f->normal = n.norm() > 1e-12 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
  // The plane: least-squares fit (smallest principal direction), oriented by the mean normal; the mean
  // normal itself when the points are (nearly) collinear.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::uint32_t i : f->points) {
    const Eigen::Vector3d d = points[i].position - f->centroid;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (f->points.size() >= 3 && ev(1) > 1e-12 && ev(0) < 0.1 * ev(1)) {
    Eigen::Vector3d pn = es.eigenvectors().col(0);
    if (pn.dot(f->normal) < 0.0) pn = -pn;
    if (pn.dot(f->normal) > 0.9) f->normal = pn;  // keep the mean when the fit disagrees (curved patch)
  }
  plane_basis(f->normal, &f->u, &f->v);
  Points2 local;
  local.reserve(f->points.size());
  for (std::uint32_t i : f->points) {
    const Eigen::Vector3d d = points[i].position - f->centroid;
    local.emplace_back(d.dot(f->u), d.dot(f->v));
  }
  f->hull = convex_hull_2d(local);
  f->area_m2 = f->hull.size() >= 3 ? std::abs(polygon_area(f->hull)) : 0.0;
  const Eigen::Vector2d hc = f->hull.empty() ? Eigen::Vector2d::Zero() : polygon_centroid(f->hull);
  f->hull_centre = f->centroid + hc.x() * f->u + hc.y() * f->v;
}

std::vector<Face> grow_faces(const std::vector<OrientedPoint>& points,
                             const std::vector<Eigen::Vector3d>& normals, const AffordanceConfig& c,
                             std::vector<int>* labels_out) {
  const std::size_t n = points.size();
  std::vector<std::vector<std::uint32_t>> nb(n);
  PointGrid grid(c.grow_radius_m);
  for (std::size_t i = 0; i < n; ++i) grid.insert(static_cast<std::uint32_t>(i), points[i].position);
  const double r2 = c.grow_radius_m * c.grow_radius_m;
  for (std::size_t i = 0; i < n; ++i) {
    grid.for_each_near(points[i].position, [&](std::uint32_t j) {
      if (j != i && (points[j].position - points[i].position).squaredNorm() <= r2) nb[i].push_back(j);
    });
    std::sort(nb[i].begin(), nb[i].end());
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return nb[a].size() > nb[b].size(); });

  std::vector<int> label(n, -1);
  std::vector<bool> failed_seed(n, false);
  const double cos_max = std::cos(c.grow_angle_rad);
  std::vector<Face> faces;
  std::deque<std::uint32_t> queue;
  for (std::uint32_t seed : order) {
    if (label[seed] >= 0 || failed_seed[seed]) continue;
    const int id = static_cast<int>(faces.size());
    Face f;
    f.points.push_back(seed);
    label[seed] = id;
    Eigen::Vector3d sum_n = normals[seed], sum_p = points[seed].position;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const std::uint32_t i = queue.front();
      queue.pop_front();
      for (std::uint32_t j : nb[i]) {
        if (label[j] >= 0) continue;
        const Eigen::Vector3d mn = sum_n.normalized();
        const Eigen::Vector3d mp = sum_p / static_cast<double>(f.points.size());
        if (normals[j].dot(mn) < cos_max) continue;
        if (std::abs((points[j].position - mp).dot(mn)) > c.plane_tolerance_m) continue;
        label[j] = id;
        f.points.push_back(j);
        sum_n += normals[j];
        sum_p += points[j].position;
        queue.push_back(j);
      }
    }
    if (f.points.size() < c.min_face_points) {
      for (std::uint32_t i : f.points) label[i] = -1;
      failed_seed[seed] = true;
      continue;
    }
    std::sort(f.points.begin(), f.points.end());
    fit_face(points, normals, &f);
    faces.push_back(std::move(f));
  }
  // Absorb pass: smoothing blends the normals near a face's border with the next face's, so the grown
  // regions stop short of the edges (and thin slivers of blended normals form along them). Points next
  // to a face, unlabelled or in a sliver (area below min_face_area_m2), whose own (raw) normal agrees
  // with the face and that lie on its plane join it; larger faces go first. Then every face is rebuilt
  // from the labels and refitted; those left with too few points are dropped.
  std::vector<std::size_t> by_area(faces.size());
  std::iota(by_area.begin(), by_area.end(), 0u);
  std::stable_sort(by_area.begin(), by_area.end(),
                   [&](std::size_t a, std::size_t b) { return faces[a].area_m2 > faces[b].area_m2; });
  std::vector<bool> sliver(faces.size());
  for (std::size_t id = 0; id < faces.size(); ++id) sliver[id] = faces[id].area_m2 < c.min_face_area_m2;
  for (std::size_t id : by_area) {
    if (sliver[id]) continue;
    const Face& f = faces[id];
    queue.assign(f.points.begin(), f.points.end());
    while (!queue.empty()) {
      const std::uint32_t i = queue.front();
      queue.pop_front();
      for (std::uint32_t j : nb[i]) {
        if (label[j] >= 0 && !sliver[static_cast<std::size_t>(label[j])]) continue;
        if (points[j].normal.dot(f.normal) < cos_max) continue;
        if (std::abs((points[j].position - f.centroid).dot(f.normal)) > c.plane_tolerance_m) continue;
        label[j] = static_cast<int>(id);
        queue.push_back(j);
      }
    }
  }
  for (Face& f : faces) f.points.clear();
  for (std::uint32_t i = 0; i < n; ++i)
    if (label[i] >= 0) faces[static_cast<std::size_t>(label[i])].points.push_back(i);
  {
    std::vector<Face> kept;
    std::vector<int> keep_id(faces.size(), -1);
    for (std::size_t id = 0; id < faces.size(); ++id) {
      if (faces[id].points.size() < c.min_face_points) continue;
      keep_id[id] = static_cast<int>(kept.size());
      fit_face(points, normals, &faces[id]);
      kept.push_back(std::move(faces[id]));
    }
    for (int& l : label)
      if (l >= 0) l = keep_id[static_cast<std::size_t>(l)];
    faces = std::move(kept);
  }
  // Largest first, labels renumbered.
  std::vector<std::size_t> idx(faces.size());
  std::iota(idx.begin(), idx.end(), 0u);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return faces[a].area_m2 > faces[b].area_m2; });
  std::vector<Face> sorted;
  sorted.reserve(faces.size());
  std::vector<int> rename(faces.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    rename[idx[k]] = static_cast<int>(k);
    sorted.push_back(std::move(faces[idx[k]]));
  }
  for (int& l : label)
    if (l >= 0) l = rename[static_cast<std::size_t>(l)];
  if (labels_out) *labels_out = std::move(label);
  return sorted;
}

Eigen::Vector3d grasp_plane_normal(const Face& a, const Face& b) {
  const Eigen::Vector3d d = b.normal - a.normal;
  return d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d(-a.normal);
}

double parallelism_score(const Face& a, const Face& b, const AffordanceConfig& c, double* angle_rad) {
  const double cosang = std::clamp(-a.normal.dot(b.normal), -1.0, 1.0);
  const double angle = std::acos(cosang);
  if (angle_rad) *angle_rad = angle;
  if (!(angle <= c.phi_max_rad)) return 0.0;
  return accept(c.phi_max_rad > 0.0 ? 1.0 - angle / c.phi_max_rad : 1.0);
}

double face_size_score(const Face& a, const Face& b, const AffordanceConfig& c) {
  const double s = std::min(a.area_m2, b.area_m2);
  if (!(s >= c.min_face_area_m2) || s <= 0.0) return 0.0;
  const double span = c.size_bonus_area_m2 - c.min_face_area_m2;
  return accept(span > 0.0 ? (s - c.min_face_area_m2) / span : 1.0);
}

double convex_overlap_area(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& q) {
  if (p.size() < 3 || q.size() < 3) return 0.0;
  std::vector<Eigen::Vector2d> out = p, in;
  for (std::size_t e = 0; e < q.size() && !out.empty(); ++e) {
    const Eigen::Vector2d a = q[e], b = q[(e + 1) % q.size()];
    const auto side = [&](const Eigen::Vector2d& x) { return cross2(b - a, x - a); };
    in.swap(out);
    out.clear();
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Eigen::Vector2d cur = in[i], prev = in[(i + in.size() - 1) % in.size()];
      const double sc = side(cur), sp = side(prev);
      if (sc >= 0.0) {
        if (sp < 0.0) out.push_back(prev + (cur - prev) * (sp / (sp - sc)));
        out.push_back(cur);
      } else if (sp >= 0.0) {
        out.push_back(prev + (cur - prev) * (sp / (sp - sc)));
      }
    }
  }
  return out.size() >= 3 ? std::abs(polygon_area(out)) : 0.0;
}

double visibility_score(const Face& a, const Face& b, const AffordanceConfig& c, double* overlap_m2,
                        double* ratio) {
  const Eigen::Vector3d ngp = grasp_plane_normal(a, b);
  const Eigen::Vector3d mid = 0.5 * (a.centroid + b.centroid);
  Eigen::Vector3d e1, e2;
  plane_basis(ngp, &e1, &e2);
  const Points2 pa = project_hull(a, mid, e1, e2), pb = project_hull(b, mid, e1, e2);
  const double aa = pa.size() >= 3 ? std::abs(polygon_area(pa)) : 0.0;
  const double ab = pb.size() >= 3 ? std::abs(polygon_area(pb)) : 0.0;
  const double overlap = convex_overlap_area(pa, pb);
  const double denom = std::min(aa, ab);
  const double rho = denom > 0.0 ? overlap / denom : 0.0;
  if (overlap_m2) *overlap_m2 = overlap;
  if (ratio) *ratio = rho;
  if (!(rho >= c.min_overlap_ratio) || overlap <= 0.0) return 0.0;
  return accept(c.min_overlap_ratio < 1.0 ? (rho - c.min_overlap_ratio) / (1.0 - c.min_overlap_ratio) : 1.0);
}

double distance_score(const Face& a, const Face& b, const AffordanceConfig& c, double* width_m) {
  const double w = std::abs((b.centroid - a.centroid).dot(grasp_plane_normal(a, b)));
  if (width_m) *width_m = w;
  if (!(w >= c.min_width_m && w <= c.max_width_m)) return 0.0;
  const double half = std::max(c.preferred_width_m - c.min_width_m, c.max_width_m - c.preferred_width_m);
  return accept(half > 0.0 ? 1.0 - std::abs(w - c.preferred_width_m) / half : 1.0);
}

bool inside_face(const Face& f, const Eigen::Vector3d& x, double margin_m) {
  if (f.hull.size() < 3) return false;
  const Eigen::Vector3d d = x - f.centroid;
  const Eigen::Vector2d p(d.dot(f.u), d.dot(f.v));
  for (std::size_t i = 0; i < f.hull.size(); ++i) {
    const Eigen::Vector2d a = f.hull[i], b = f.hull[(i + 1) % f.hull.size()];
    const double len = (b - a).norm();
    if (len <= 0.0) continue;
    if (cross2(b - a, p - a) / len < margin_m) return false;
  }
  return true;
}

FaceChord face_chord(const Face& f, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                     double margin_m, double half_range_m, double step_m) {
  FaceChord ch;
  const int n = static_cast<int>(std::ceil(half_range_m / step_m));
  for (int i = -n; i <= n; ++i) {
    const double t = step_m * i;
    if (!inside_face(f, origin + t * dir, margin_m)) continue;
    if (!ch.valid) {
      ch.lo_m = ch.hi_m = t;
      ch.valid = true;
    } else {
      ch.hi_m = t;  // the hull is convex: the inside samples form one run
    }
  }
  return ch;
}

FingerSpread spread_fingers(const FaceChord& chord, const AffordanceConfig& c) {
  FingerSpread sp;
  if (!chord.valid) return sp;
  const double len = chord.hi_m - chord.lo_m;
  // Centre the spread opposite the thumb (0), moved into the chord as far as the span needs.
  auto centred = [&](double half) {
    const double lo = chord.lo_m + half, hi = chord.hi_m - half;
    return lo > hi ? 0.5 * (chord.lo_m + chord.hi_m) : std::clamp(0.0, lo, hi);
  };
  if (len >= 2.0 * c.min_finger_spacing_m) {  // index, middle, ring
    const double a = std::min(c.finger_spacing_m, 0.5 * len);
    const double m = centred(a);
    sp.offset_m = {m + a, m, m - a};
    sp.used = {true, true, true};
    sp.count = 3;
  } else if (len >= c.min_finger_spacing_m) {  // index, middle
    const double a = std::min(c.finger_spacing_m, len);
    const double m = centred(0.5 * a);
    sp.offset_m = {m + 0.5 * a, m - 0.5 * a, 0.0};
    sp.used = {true, true, false};
    sp.count = 2;
  } else {  // middle alone
    sp.offset_m = {0.0, centred(0.0), 0.0};
    sp.used = {false, true, false};
    sp.count = 1;
  }
  return sp;
}

namespace {

// First and second principal directions of the point set.
void principal_components(const std::vector<OrientedPoint>& pts, Eigen::Vector3d* pc1, Eigen::Vector3d* pc2) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p.position;
  mean /= static_cast<double>(std::max<std::size_t>(pts.size(), 1));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.position - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  *pc1 = es.eigenvectors().col(2);
  *pc2 = es.eigenvectors().col(1);
}

void plan_execution(const Face& thumb, const Face& fingers, const Eigen::Vector3d& pc1,
                    const Eigen::Vector3d& pc2, const Eigen::Vector3d& mass_centre, const AffordanceConfig& c,
                    GraspAffordance* g) {
  const Eigen::Vector3d ngp = grasp_plane_normal(thumb, fingers);  // thumb face -> finger face
  g->grasp_plane_normal = ngp;
  Eigen::Vector3d d = ngp.cross(pc1);
  g->pc1 = pc1;
  if (d.norm() < 0.2) d = ngp.cross(pc2);
  if (d.norm() < 1e-9) d = ngp.cross(any_perpendicular(ngp));
  d.normalize();
  if (d.dot(c.up) < 0.0) d = -d;
  g->approach = -d;
  const Eigen::Vector3d z = g->approach;
  const Eigen::Vector3d x = (-ngp - (-ngp).dot(z) * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const Eigen::Vector3d s = y;  // in the face plane, perpendicular to the approach
  // Thumb: the smaller face's hull centre, moved towards the mass centre estimate along s while inside.
  Eigen::Vector3d t = thumb.hull_centre;
  const double to_mass = (mass_centre - t).dot(s);
  for (int i = 0; i < 20 && std::abs(to_mass) > 1e-4;
       ++i) {  // bisection-free: 5 % steps back from the full move
    const Eigen::Vector3d cand = t + (1.0 - 0.05 * i) * c.mass_centre_pull * to_mass * s;
    if (inside_face(thumb, cand, c.thumb_margin_m)) {
      t = cand;
      break;
    }
  }
  const Eigen::Vector3d tp = t - (t - fingers.centroid).dot(fingers.normal) * fingers.normal;
  // Fingers: spread along s over the larger face's chord through tp, centred opposite the thumb.
  const FaceChord chord = face_chord(fingers, tp, s, c.finger_margin_m);
  const FingerSpread spread = spread_fingers(chord, c);
  g->fingers_used = 0;
  Eigen::Vector3d fc = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < 3; ++k) {
    FingerTarget& f = g->fingers[k];
    f.position = tp + spread.offset_m[k] * s;
    f.used = spread.used[k] && inside_face(fingers, f.position, c.finger_margin_m - 1e-4);
    if (f.used) fc += f.position;
    g->fingers_used += f.used ? 1 : 0;
  }
  if (g->fingers_used > 0) fc /= static_cast<double>(g->fingers_used);
  g->centre = g->fingers_used > 0 ? Eigen::Vector3d(0.5 * (t + fc)) : Eigen::Vector3d(0.5 * (t + tp));
  g->tcp_position = g->centre + c.approach_offset_m * d;
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  g->tcp_orientation = Eigen::Quaterniond(R).normalized();
  g->fingers[3].position = t;
  g->fingers[3].used = true;
  g->executable = g->valid && g->fingers_used > 0;
}

}  // namespace

AffordanceResult find_affordances(const std::vector<OrientedPoint>& points, const AffordanceConfig& c) {
  AffordanceResult r;
  std::vector<OrientedPoint> clean;
  clean.reserve(points.size());
  for (const auto& p : points)
    if (p.position.allFinite() && p.normal.allFinite() && p.normal.norm() > 0.5)
      clean.push_back({p.position, p.normal.normalized()});
  r.normals = smooth_normals(clean, c.normal_radius_m);
  r.faces = grow_faces(clean, r.normals, c, &r.labels);
  if (clean.size() < 3) return r;
  Eigen::Vector3d pc1, pc2;
  principal_components(clean, &pc1, &pc2);
  Eigen::Vector3d mass_centre = Eigen::Vector3d::Zero();  // contact centroid: the mass centre estimate
  for (const auto& p : clean) mass_centre += p.position;
  mass_centre /= static_cast<double>(clean.size());
  for (std::size_t i = 0; i < r.faces.size(); ++i) {
    for (std::size_t j = i + 1; j < r.faces.size(); ++j) {
      const Face& a = r.faces[i];
      const Face& b = r.faces[j];
      GraspAffordance g;
      const bool a_thumb = a.area_m2 <= b.area_m2;
      g.thumb_face = static_cast<std::uint32_t>(a_thumb ? i : j);
      g.finger_face = static_cast<std::uint32_t>(a_thumb ? j : i);
      g.scores.parallelism = parallelism_score(a, b, c, &g.angle_rad);
      g.scores.size = face_size_score(a, b, c);
      g.scores.visibility = visibility_score(a, b, c, &g.overlap_m2, &g.overlap_ratio);
      g.scores.distance = distance_score(a, b, c, &g.width_m);
      g.score = g.scores.sum();
      g.valid = g.score >= c.accept_sum;
      if (g.valid) {
        // Thumb below the fingers (a top/bottom pair): the Allegro's opposition puts the fingers along
        // palm z from the thumb, so the hand would stand on its fingers' tips with the wrist under it.
        // Swapped, the thumb takes the upper face and the fingers hang down to the lower one.
        if (grasp_plane_normal(r.faces[g.thumb_face], r.faces[g.finger_face]).dot(c.up) >
            c.fingers_up_swap_cos) {
          std::swap(g.thumb_face, g.finger_face);
          g.swapped = true;
        }
        plan_execution(r.faces[g.thumb_face], r.faces[g.finger_face], pc1, pc2, mass_centre, c, &g);
      }
      r.pairs.push_back(g);
    }
  }
  std::stable_sort(r.pairs.begin(), r.pairs.end(), [](const GraspAffordance& x, const GraspAffordance& y) {
    if (x.executable != y.executable) return x.executable;
    return x.score > y.score;
  });
  return r;
}

hal::GraspCommand to_grasp_command(const GraspAffordance& a, std::uint32_t id, double pre_grasp_m,
                                   double clearance_m, double force_limit_n, double lift_height_m) {
  hal::GraspCommand g;
  g.id = id;
  g.type = hal::GraspType::kPinch;
  const Eigen::Vector3d pre = a.tcp_position - pre_grasp_m * a.approach;
  const Eigen::Quaterniond q = a.tcp_orientation;
  g.grasp.position_m = {a.tcp_position.x(), a.tcp_position.y(), a.tcp_position.z()};
  g.grasp.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  g.pre_grasp.position_m = {pre.x(), pre.y(), pre.z()};
  g.pre_grasp.orientation_wxyz = g.grasp.orientation_wxyz;
  g.approach = {a.approach.x(), a.approach.y(), a.approach.z()};
  g.opening_m = a.width_m + 2.0 * clearance_m;
  g.force_limit_n = force_limit_n;
  g.lift_height_m = lift_height_m;
  return g;
}

}  // namespace gk::host
