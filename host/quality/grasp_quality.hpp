#pragma once
// Grasp-wrench-space (GWS) quality of a set of point contacts with Coulomb friction.
//
// Model (Ferrari & Canny 1992):
// - Each contact's friction cone is linearised by `cone_edges` (m) edge forces
//     f_ik = n_i + mu_i (cos(2 pi k / m) t1_i + sin(2 pi k / m) t2_i),   k = 0..m-1,
//   with unit inward normal n_i and tangents t1_i, t2_i. The polygon is INSCRIBED in the true cone (it
//   under-estimates friction) and every edge has unit NORMAL component (f . n = 1), so the metrics bound
//   the sum (L1) or the maximum (Linf) of the contacts' normal forces. With mu = 0 only f = n is used.
//   Edge sets for m, 2m, 4m... are nested, so epsilon never decreases when m doubles or mu grows.
// - Primitive wrenches w_ik = [f_ik ; (p_i - c) x f_ik / torque_scale], c = object centre. The torque
//   scale (m) makes torques commensurate with forces; default: the object's characteristic radius
//   (max distance of its points from c), which makes epsilon invariant to the object's size.
// - L1 metric (Ferrari-Canny "Q1", the default): W_L1 = ConvexHull(union of all w_ik) -- the wrenches
// reachable with
//   sum_i (normal force_i) <= 1.
//   Linf metric ("Qinf"): W_Linf = Minkowski sum over contacts of ConvexHull({0} u {w_ik}_k) -- each
//   contact's normal force <= 1 independently. Needs (m+1)^k points; refused above `max_linf_points`.
// - epsilon = radius of the largest origin-centred ball in W = min over facets of -offset when the
//   origin is strictly inside (force closure), else 0.  volume = 6D volume of W (0 when flat).
//
// Degenerate input never throws and never yields NaN: invalid contacts (zero/non-finite normal,
// non-finite position, negative or non-finite mu) are dropped and counted; fewer than 7 wrenches or a
// flat wrench set gives epsilon = 0, volume = 0, force_closure = false and a diagnosis.
// Cost (4 contacts x 8 edges, CPU, tools/bench/bench_quality.cpp): epsilon only ~0.3-0.45 ms, epsilon
// and volume (whole hull) ~1.6-2.3 ms. Not real-time; allocates.

#include <string>
#include <vector>

#include "host/quality/contact.hpp"
#include "host/quality/wrench_hull.hpp"

namespace gk::host::quality {

enum class WrenchNorm { kL1, kLinf };

struct QualityParams {
  int cone_edges = 8;         // m >= 3 (smaller values are raised to 3)
  double torque_scale = 0.0;  // m; <= 0: use ObjectFrame::radius
  WrenchNorm norm = WrenchNorm::kL1;
  HullOptions hull;
  int max_linf_points = 20000;  // Linf refuses larger Minkowski sums (diagnosis, epsilon = 0)
  // true: build the whole hull (epsilon and volume). false: epsilon only, by nearest-facet refinement
  // (origin_inner_radius(), several times cheaper); volume is then reported as -1.
  bool compute_volume = true;
  double force_closure_tolerance = 1e-9;  // epsilon at or below this counts as not force closure
};

// Reference point of the torques and the characteristic length of the object.
struct ObjectFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m
  double radius = 0.0;                               // m, max distance of the object's points from centre
};

// Centroid of `points` and the max distance from it (radius 0 for an empty or single-point set).
ObjectFrame object_frame_from_points(const std::vector<Eigen::Vector3d>& points);

struct GraspQuality {
  double epsilon = 0.0;        // radius of the largest origin-centred ball in the GWS (0: not FC)
  double volume = 0.0;         // 6D volume of the GWS; -1 when not computed (compute_volume = false)
  bool force_closure = false;  // epsilon > force_closure_tolerance
  int contacts_used = 0;
  int contacts_dropped = 0;   // invalid contacts ignored
  int wrench_count = 0;       // points handed to the hull
  int wrench_rank = 0;        // affine rank of the wrench set (6 = full)
  double torque_scale = 0.0;  // the scale actually used, m
  std::string hull_method;    // "Qt" / "QJ" / ""
  std::string diagnosis;      // empty when the hull is full-dimensional
};

// Unit inward normal, tangents and edge forces of one contact's linearised cone (m edges, or 1 when
// mu == 0). Returns false (and no edges) for an invalid contact.
bool friction_cone_edges(const Contact& contact, int cone_edges, std::vector<Eigen::Vector3d>& edges);

// The scale used for torques: params.torque_scale if > 0, else frame.radius if > 0, else 1 m.
double effective_torque_scale(const ObjectFrame& frame, const QualityParams& params);

// Primitive wrenches of all valid contacts (per contact, m consecutive entries). `dropped` (optional)
// receives the number of invalid contacts.
std::vector<Wrench> primitive_wrenches(const std::vector<Contact>& contacts, const ObjectFrame& frame,
                                       const QualityParams& params, int* dropped = nullptr);

GraspQuality evaluate_grasp(const std::vector<Contact>& contacts, const ObjectFrame& frame,
                            const QualityParams& params = {});

}  // namespace gk::host::quality
