#pragma once
// Grasp affordances from a tactile point set (Bierbaum et al.; docs/references.md).
//
// 1. Normals: each contact's normal (from the fingertip orientation) is replaced by the normalised mean
//    of the normals of all contacts within normal_radius_m (spherical neighbourhood, itself included).
// 2. Faces: region growing over neighbouring points (within grow_radius_m) with similar normals. Seeds in
//    order of most neighbours; a point joins a region when its normal is within grow_angle_rad of the
//    region's mean normal and it lies within plane_tolerance_m of the region's plane (mean point, mean
//    normal). Regions with fewer than min_face_points are dropped. Then an absorb pass: smoothing blends
//    normals near a face border, so regions stop short of the edges and slivers form along them; points
//    next to a face (largest first), unlabelled or in a sliver (area < min_face_area_m2), whose own raw
//    normal is within grow_angle_rad of the face normal and that lie within plane_tolerance_m of its
//    plane join it; faces left with fewer than min_face_points are dropped. A face carries its centroid, mean
//    normal, an in-plane basis and the convex hull of its points in that plane (area = hull area); its normal
//    is the least-squares plane normal (oriented by the mean normal; the mean normal if they differ by more
//    than ~25 degrees).
// 3. Face pairs pass four filters. Each returns 0 (reject) or 1 + 0.1 b with a bonus b in [0, 1] linear
//    in how well the criterion is met; a pair is valid when the sum is >= accept_sum (4: every filter
//    passed, as three perfect scores give 3.3):
//    - parallelism: angle a between n_A and -n_B. Accept a <= phi_max; b = 1 - a / phi_max.
//    - minimum face size: s = min(area_A, area_B). Accept s >= min_face_area; b = (s - min) / (ref - min)
//      clamped to [0, 1] (ref = size_bonus_area_m2, where a face holds the fingers comfortably).
//    - mutual visibility: both hulls projected on the mid grasping plane (through the midpoint of the
//      centroids, normal n_gp = normalize(n_B - n_A), from A to B); overlap ratio
//      rho = area(intersection) / min(projected areas). Accept rho >= min_overlap_ratio;
//      b = (rho - min) / (1 - min).
//    - face distance: w = |(c_B - c_A) . n_gp| within [min_width_m, max_width_m] (the hand's span);
//      b = 1 - |w - preferred_width_m| / max(preferred - min, max - preferred).
// 4. Execution of a valid pair:
//    - thumb -> the centre of the smaller face (its hull centre), moved along s towards the mass centre
//      estimate (the contact centroid; mass_centre_pull of the way, less if that leaves the hull shrunk
//      by thumb_margin_m); s is the in-plane direction perpendicular to the approach. The other
//      fingertips are spread along s on the larger face over the chord of its hull (shrunk by
//      finger_margin_m) through the thumb's projection tp (spread_fingers): chord >= 2 min_finger_spacing_m:
//      index, middle, ring at spacing min(finger_spacing_m, chord / 2); >= min_finger_spacing_m: index and
//      middle min(finger_spacing_m, chord) apart; shorter: the middle alone; the spread is centred at tp
//      (opposite the thumb), shifted only as far as the chord needs. Fingers off the face are not used;
//      a pair with no usable finger is not executable.
//    - a pair whose finger face lies above its thumb face (n_gp . up > fingers_up_swap_cos, e.g. a
//      handle's top and bottom) is swapped (swapped = true): thumb on the upper face, fingers below. The
//      Allegro's opposition puts the fingers along palm z from the thumb, so the other way round the hand
//      would point its fingers up with the wrist under it (infeasible: approach-timeout / ft-collision).
//    - approach: d = n_gp x PC1 (first principal component of the whole point set; PC2 when PC1 is within
//      ~11 degrees of n_gp), mirrored to point up (d . up >= 0). The TCP target is the grasp centre (the
//      middle of the thumb target and the used finger targets' centroid) + approach_offset_m * d; the TCP
//      moves along -d. Orientation: tool z = -d (towards the object), tool x = from the finger face to
//      the thumb face (-n_gp when A is the thumb face), y = z x x (so the index lies at +y, as on the
//      Allegro palm frame).
// Units: m, rad, m^2. Host code (allocates); deterministic for a given input order.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "hal/api/devices/host_messages.hpp"

namespace gk::host {

struct OrientedPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

struct AffordanceConfig {
  // Normals and faces.
  double normal_radius_m = 0.01;
  double grow_radius_m = 0.012;
  double grow_angle_rad = 0.20;  // ~11.5 degrees
  double plane_tolerance_m = 0.003;
  std::size_t min_face_points = 6;
  // Filters.
  double phi_max_rad = 0.26;         // ~15 degrees
  double min_face_area_m2 = 3e-4;    // about 17 x 17 mm
  double size_bonus_area_m2 = 2e-3;  // about 45 x 45 mm
  double min_overlap_ratio = 0.3;
  double min_width_m = 0.01;
  double max_width_m = 0.14;  // Allegro thumb-to-finger span
  double preferred_width_m = 0.06;
  double accept_sum = 4.0;
  // Execution.
  double finger_spacing_m = 0.0435;     // widest spacing of neighbouring fingertips (Allegro base spacing)
  double min_finger_spacing_m = 0.028;  // closest neighbouring fingertips (the 28 mm tip spheres touch)
  double finger_margin_m = 0.003;
  double thumb_margin_m = 0.005;     // the thumb target stays this far inside the smaller face's hull
  double mass_centre_pull = 1.0;     // 0: thumb at the hull centre; 1: at the mass centre's s coordinate
  double fingers_up_swap_cos = 0.5;  // finger face above the thumb face (within 60 deg of up): swap
  double approach_offset_m = 0.10;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
};

struct Face {
  std::vector<std::uint32_t> points;  // indices into the input
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // mean smoothed normal, outward
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();       // in-plane basis (u, v, normal right-handed)
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  std::vector<Eigen::Vector2d> hull;  // counter-clockwise, in (u, v) about the centroid
  double area_m2 = 0.0;
  Eigen::Vector3d hull_centre = Eigen::Vector3d::Zero();  // area centroid of the hull, 3D
};

struct FilterScores {
  double parallelism = 0.0;
  double size = 0.0;
  double visibility = 0.0;
  double distance = 0.0;
  double sum() const { return parallelism + size + visibility + distance; }
};

struct FingerTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool used = false;
};

struct GraspAffordance {
  std::uint32_t thumb_face = 0;   // the smaller face (unless swapped)
  std::uint32_t finger_face = 0;  // the larger face (unless swapped)
  FilterScores scores;
  double score = 0.0;       // scores.sum()
  bool valid = false;       // score >= accept_sum
  bool swapped = false;     // the faces were swapped to put the thumb above the fingers
  bool executable = false;  // valid and at least one finger target on the larger face
  double angle_rad = 0.0;
  double width_m = 0.0;
  double overlap_m2 = 0.0;
  double overlap_ratio = 0.0;
  Eigen::Vector3d grasp_plane_normal = Eigen::Vector3d::UnitX();  // from the thumb face to the finger face
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d pc1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();  // TCP motion direction (unit)
  Eigen::Vector3d tcp_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond tcp_orientation = Eigen::Quaterniond::Identity();
  std::array<FingerTarget, 4> fingers{};  // 0 index, 1 middle, 2 ring (larger face), 3 thumb
  int fingers_used = 0;                   // on the larger face
};

struct AffordanceResult {
  std::vector<Eigen::Vector3d> normals;  // smoothed, per input point
  std::vector<int> labels;               // face index per point, -1 for none
  std::vector<Face> faces;               // largest first
  std::vector<GraspAffordance> pairs;    // every evaluated pair, best score first
  const GraspAffordance* best() const;   // the best executable pair, or null
};

// The steps, exposed for tests and tools.
std::vector<Eigen::Vector3d> smooth_normals(const std::vector<OrientedPoint>& points, double radius_m);
std::vector<Face> grow_faces(const std::vector<OrientedPoint>& points,
                             const std::vector<Eigen::Vector3d>& normals, const AffordanceConfig& config,
                             std::vector<int>* labels);
// Fills the plane basis, hull and area of a face from its points.
void fit_face(const std::vector<OrientedPoint>& points, const std::vector<Eigen::Vector3d>& normals,
              Face* face);

double parallelism_score(const Face& a, const Face& b, const AffordanceConfig& c,
                         double* angle_rad = nullptr);
double face_size_score(const Face& a, const Face& b, const AffordanceConfig& c);
double visibility_score(const Face& a, const Face& b, const AffordanceConfig& c, double* overlap_m2 = nullptr,
                        double* ratio = nullptr);
double distance_score(const Face& a, const Face& b, const AffordanceConfig& c, double* width_m = nullptr);
// The mid grasping plane normal, from a to b.
Eigen::Vector3d grasp_plane_normal(const Face& a, const Face& b);
// Area of the intersection of two convex counter-clockwise polygons.
double convex_overlap_area(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& q);
// True when x (in the face's (u, v) frame about its centroid) lies inside the hull by at least margin.
bool inside_face(const Face& f, const Eigen::Vector3d& x, double margin_m);

// The run of the line origin + t dir (t in [-half_range_m, half_range_m], sampled every step_m) inside the
// face's hull shrunk by margin_m; t relative to origin (m). valid false when no sample is inside.
struct FaceChord {
  bool valid = false;
  double lo_m = 0.0;
  double hi_m = 0.0;
};
FaceChord face_chord(const Face& f, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                     double margin_m, double half_range_m = 0.15, double step_m = 0.0005);
// Offsets along s (m, from the thumb's projection) of index, middle, ring on a chord (see 4. above).
struct FingerSpread {
  std::array<double, 3> offset_m{};
  std::array<bool, 3> used{};
  int count = 0;
};
FingerSpread spread_fingers(const FaceChord& chord, const AffordanceConfig& config);
// The whole pipeline.
AffordanceResult find_affordances(const std::vector<OrientedPoint>& points,
                                  const AffordanceConfig& config = {});

// The best pair as a host-link GraspCommand (kPinch): grasp = the TCP target, pre-grasp offset further
// along -approach by pre_grasp_m, opening = width + 2 * clearance.
hal::GraspCommand to_grasp_command(const GraspAffordance& a, std::uint32_t id, double pre_grasp_m = 0.05,
                                   double clearance_m = 0.02, double force_limit_n = 5.0,
                                   double lift_height_m = 0.1);

}  // namespace gk::host
