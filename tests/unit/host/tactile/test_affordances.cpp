// Grasp affordances: a box's contact set gives a valid pair (score >= 4) with finger targets and an
// approach from above; a sphere gives fewer and worse; each filter rejects its own case and its bonus is
// linear; finger targets off the face are not used.
#include <gtest/gtest.h>

#include <cmath>

#include "host/tactile/affordances.hpp"
#include "tests/unit/host/tactile/fixtures.hpp"

namespace gk::host {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kCentre(0.5, 0.0, 0.15);
const Eigen::Vector3d kHalf(0.03, 0.05, 0.04);

int valid_pairs(const AffordanceResult& r) {
  int n = 0;
  for (const auto& p : r.pairs) n += p.valid ? 1 : 0;
  return n;
}

TEST(Affordances, BoxGivesAValidParallelPairGraspedFromAbove) {
  const auto pts = testing::box_points(kCentre, kHalf, 0.005);
  const AffordanceResult r = find_affordances(pts);
  ASSERT_EQ(r.labels.size(), pts.size());
  // Five large faces (the bottom is on the table), axis-aligned; the rest are slivers along the edges,
  // where the smoothed normals blend two faces.
  int large = 0;
  for (const Face& f : r.faces) {
    if (f.area_m2 < AffordanceConfig{}.min_face_area_m2) continue;
    ++large;
    EXPECT_NEAR(f.normal.cwiseAbs().maxCoeff(), 1.0, 1e-6);
  }
  EXPECT_EQ(large, 5);
  EXPECT_EQ(valid_pairs(r), 2);  // +-x and +-y
  const GraspAffordance* best = r.best();
  ASSERT_NE(best, nullptr);
  EXPECT_GE(best->score, 4.0);
  EXPECT_LE(best->score, 4.4);
  // The +-x pair: 60 mm, the preferred width, beats the 100 mm +-y pair.
  EXPECT_NEAR(best->width_m, 0.06, 1e-6);
  EXPECT_NEAR(std::abs(best->grasp_plane_normal.x()), 1.0, 1e-6);
  EXPECT_NEAR(best->scores.parallelism, 1.1, 1e-9);
  EXPECT_NEAR(best->scores.distance, 1.1, 1e-9);
  EXPECT_NEAR(best->scores.size, 1.1, 1e-9);
  EXPECT_GT(best->overlap_ratio, 0.95);
  // From above: PC1 is the box's long axis (y), n_gp x PC1 is vertical, mirrored to come from above.
  EXPECT_LT(best->approach.z(), -0.99);
  EXPECT_GT(best->tcp_position.z(), best->centre.z() + 0.09);
  EXPECT_LT((best->centre - kCentre).norm(), 0.005);
  // Fingers: thumb on the centre of the smaller face, fingers opposite it on the larger, spread along y.
  const Face& thumb = r.faces[best->thumb_face];
  const Face& fingers = r.faces[best->finger_face];
  EXPECT_LE(thumb.area_m2, fingers.area_m2);
  EXPECT_LT((best->fingers[3].position - thumb.hull_centre).norm(), 1e-12);
  EXPECT_EQ(best->fingers_used, 3);
  for (int k = 0; k < 3; ++k) {
    const auto& t = best->fingers[static_cast<std::size_t>(k)];
    EXPECT_TRUE(t.used);
    EXPECT_NEAR((t.position - fingers.centroid).dot(fingers.normal), 0.0, 1e-9);  // on the larger face
  }
  EXPECT_NEAR(std::abs(best->fingers[0].position.y() - best->fingers[2].position.y()), 2 * 0.0435, 1e-6);
  // The tool frame: z along the approach, x from the finger face to the thumb face, index at +y.
  const Eigen::Matrix3d R = best->tcp_orientation.toRotationMatrix();
  EXPECT_LT((R.col(2) - best->approach).norm(), 1e-9);
  EXPECT_LT((R.col(0) + best->grasp_plane_normal).norm(), 1e-9);
  EXPECT_GT((best->fingers[0].position - best->fingers[1].position).dot(R.col(1)), 0.04);

  const hal::GraspCommand g = to_grasp_command(*best, 7);
  EXPECT_EQ(g.id, 7u);
  EXPECT_EQ(g.type, hal::GraspType::kPinch);
  EXPECT_NEAR(g.opening_m, 0.06 + 0.04, 1e-9);
  EXPECT_NEAR(g.pre_grasp.position_m[2], g.grasp.position_m[2] + 0.05, 1e-9);
  EXPECT_NEAR(g.approach[2], best->approach.z(), 1e-12);
}

TEST(Affordances, NoisyBoxNormalsAreSmoothedAndStillGiveThePair) {
  auto pts = testing::box_points(kCentre, kHalf, 0.005);
  std::uint64_t s = 12345;
  auto uni = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5;
  };
  for (auto& p : pts) p.normal = (p.normal + 0.3 * Eigen::Vector3d(uni(), uni(), uni())).normalized();
  const AffordanceResult r = find_affordances(pts);
  const GraspAffordance* best = r.best();
  ASSERT_NE(best, nullptr);
  EXPECT_NEAR(best->width_m, 0.06, 0.003);
  EXPECT_GE(best->score, 4.0);
  // Smoothing: away from the edges (where it blends faces by design), the deviation from the true face
  // normal drops well below the raw noise.
  double raw = 0.0, smooth = 0.0;
  const auto clean = testing::box_points(kCentre, kHalf, 0.005);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d d = (clean[i].position - kCentre).cwiseAbs();
    const Eigen::Vector3d margin = kHalf - d;
    int near_edge = 0;
    for (int k = 0; k < 3; ++k) near_edge += margin(k) < 0.011 ? 1 : 0;
    if (near_edge > 1) continue;  // within the smoothing radius of a second face
    raw += std::acos(std::clamp(pts[i].normal.dot(clean[i].normal), -1.0, 1.0));
    smooth += std::acos(std::clamp(r.normals[i].dot(clean[i].normal), -1.0, 1.0));
  }
  EXPECT_LT(smooth, 0.6 * raw);
}

TEST(Affordances, SphereGivesFewerAndWorsePairsThanABox) {
  const AffordanceResult box = find_affordances(testing::box_points(kCentre, kHalf, 0.005));
  const AffordanceResult sphere = find_affordances(testing::sphere_points(kCentre, 0.05, 900, 0.105));
  EXPECT_EQ(valid_pairs(box), 2);
  EXPECT_EQ(valid_pairs(sphere), 0);
  EXPECT_EQ(sphere.best(), nullptr);
  // Region growing does cut the sphere into patches, but curved ones stay below the minimum face size.
  EXPECT_GT(sphere.faces.size(), 10u);
  for (const Face& f : sphere.faces) EXPECT_LT(f.area_m2, AffordanceConfig{}.min_face_area_m2);
  // With a looser region growing the patches grow and antipodal ones pass (a sphere can be pinched),
  // still scoring below the box's best pair.
  AffordanceConfig loose;
  loose.grow_angle_rad = 0.3;
  const AffordanceResult sphere_loose =
      find_affordances(testing::sphere_points(kCentre, 0.05, 900, 0.105), loose);
  double best_sphere = 0.0;
  for (const auto& p : sphere_loose.pairs)
    if (p.valid) best_sphere = std::max(best_sphere, p.score);
  EXPECT_LT(best_sphere, box.best()->score);
}

// Two facing square patches 60 mm apart along x (A at x = 0 facing -x, B at x = 0.06 facing +x).
struct PairFixture {
  Face a, b;
  PairFixture(double b_tilt_rad = 0.0, double b_size = 0.04, double b_shift_y = 0.0, double width = 0.06) {
    a = testing::face_of(testing::patch(Eigen::Vector3d(0, 0, 0), -Eigen::Vector3d::UnitX(),
                                        Eigen::Vector3d::UnitY(), 0.04, 0.04, 0.004));
    const Eigen::Vector3d nb(std::cos(b_tilt_rad), std::sin(b_tilt_rad), 0.0);
    const Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(nb);
    b = testing::face_of(
        testing::patch(Eigen::Vector3d(width, b_shift_y, 0), nb, e1, b_size, b_size, b_size / 10));
  }
};

TEST(AffordanceFilters, ParallelismRejectsTiltedFacesAndIsLinearBelowPhiMax) {
  const AffordanceConfig c;
  EXPECT_NEAR(parallelism_score(PairFixture().a, PairFixture().b, c), 1.1, 1e-9);
  const PairFixture half(c.phi_max_rad / 2);
  double angle = 0.0;
  EXPECT_NEAR(parallelism_score(half.a, half.b, c, &angle), 1.05, 1e-6);
  EXPECT_NEAR(angle, c.phi_max_rad / 2, 1e-6);
  const PairFixture tilted(30.0 * kPi / 180.0);
  EXPECT_EQ(parallelism_score(tilted.a, tilted.b, c), 0.0);
  EXPECT_GE(face_size_score(tilted.a, tilted.b, c), 1.0);  // the other filters accept: only this one rejects
  EXPECT_GE(distance_score(tilted.a, tilted.b, c), 1.0);
}

TEST(AffordanceFilters, MinimumFaceSizeRejectsASmallFace) {
  const AffordanceConfig c;
  const PairFixture small(0.0, 0.012);  // 12 x 12 mm < 17 x 17 mm
  EXPECT_EQ(face_size_score(small.a, small.b, c), 0.0);
  EXPECT_GE(parallelism_score(small.a, small.b, c), 1.0);
  EXPECT_GE(visibility_score(small.a, small.b, c), 1.0);
  // 40 x 40 mm (1.6e-3 m^2): bonus (1.6e-3 - 3e-4) / (2e-3 - 3e-4) = 0.765.
  const PairFixture big;
  EXPECT_NEAR(face_size_score(big.a, big.b, c), 1.0 + 0.1 * (big.a.area_m2 - 3e-4) / (2e-3 - 3e-4), 1e-9);
  EXPECT_NEAR(big.a.area_m2, 0.0016, 1e-9);
}

TEST(AffordanceFilters, MutualVisibilityRejectsFacesThatDoNotOverlap) {
  const AffordanceConfig c;
  const PairFixture apart(0.0, 0.04, 0.05);  // shifted 50 mm sideways: no overlap
  double overlap = 1.0, ratio = 1.0;
  EXPECT_EQ(visibility_score(apart.a, apart.b, c, &overlap, &ratio), 0.0);
  EXPECT_EQ(overlap, 0.0);
  EXPECT_GE(parallelism_score(apart.a, apart.b, c), 1.0);
  EXPECT_GE(distance_score(apart.a, apart.b, c), 1.0);
  // Half overlap: ratio 0.5, bonus (0.5 - 0.3) / 0.7.
  const PairFixture half(0.0, 0.04, 0.02);
  EXPECT_NEAR(visibility_score(half.a, half.b, c, &overlap, &ratio), 1.0 + 0.1 * 0.2 / 0.7, 1e-9);
  EXPECT_NEAR(ratio, 0.5, 1e-9);
  EXPECT_NEAR(overlap, 0.0008, 1e-9);
  const PairFixture full;
  EXPECT_NEAR(visibility_score(full.a, full.b, c), 1.1, 1e-9);
}

TEST(AffordanceFilters, FaceDistanceRejectsPairsOutsideTheHandsSpan) {
  const AffordanceConfig c;
  const PairFixture wide(0.0, 0.04, 0.0, 0.2);
  double w = 0.0;
  EXPECT_EQ(distance_score(wide.a, wide.b, c, &w), 0.0);
  EXPECT_NEAR(w, 0.2, 1e-9);
  EXPECT_GE(parallelism_score(wide.a, wide.b, c), 1.0);
  EXPECT_GE(visibility_score(wide.a, wide.b, c), 1.0);
  const PairFixture thin(0.0, 0.04, 0.0, 0.005);
  EXPECT_EQ(distance_score(thin.a, thin.b, c), 0.0);
  EXPECT_NEAR(distance_score(PairFixture().a, PairFixture().b, c), 1.1, 1e-9);  // preferred width
  const PairFixture w10(0.0, 0.04, 0.0, 0.10);  // 40 mm off the preferred width, half range 80 mm
  EXPECT_NEAR(distance_score(w10.a, w10.b, c), 1.05, 1e-9);
  // A pair with one rejecting filter is not valid however good the others are.
  const AffordanceResult r = find_affordances([&] {
    auto p = testing::patch(Eigen::Vector3d(0, 0, 0), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                            0.04, 0.04, 0.004);
    auto q = testing::patch(Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                            0.04, 0.04, 0.004);
    p.insert(p.end(), q.begin(), q.end());
    return p;
  }());
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_FALSE(r.pairs[0].valid);
  EXPECT_LT(r.pairs[0].score, 4.0);
  EXPECT_EQ(r.best(), nullptr);
}

TEST(Affordances, FingerTargetsOffTheLargerFaceAreNotUsed) {
  // Thumb face 20 x 20 mm at x = -0.03; finger face a 20 mm wide (y), 60 mm tall (z) strip at x = +0.03;
  // a long top strip makes y the first principal component, so the approach is vertical and the fingers
  // spread along y: only the middle finger fits on the strip.
  auto pts = testing::patch(Eigen::Vector3d(-0.03, 0, 0), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                            0.02, 0.02, 0.002);
  auto strip = testing::patch(Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                              0.02, 0.06, 0.002);
  auto top = testing::patch(Eigen::Vector3d(0.0, 0, 0.06), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                            0.3, 0.02, 0.003);
  pts.insert(pts.end(), strip.begin(), strip.end());
  pts.insert(pts.end(), top.begin(), top.end());
  const AffordanceResult r = find_affordances(pts);
  const GraspAffordance* best = r.best();
  ASSERT_NE(best, nullptr);
  EXPECT_LT(best->approach.z(), -0.99);
  EXPECT_TRUE(best->fingers[1].used);
  EXPECT_FALSE(best->fingers[0].used);
  EXPECT_FALSE(best->fingers[2].used);
  EXPECT_EQ(best->fingers_used, 1);
  EXPECT_TRUE(best->executable);
}

TEST(AffordanceGeometry, ConvexOverlapOfSquares) {
  const std::vector<Eigen::Vector2d> a{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<Eigen::Vector2d> b{{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}};
  EXPECT_NEAR(convex_overlap_area(a, b), 0.25, 1e-12);
  EXPECT_NEAR(convex_overlap_area(a, a), 1.0, 1e-12);
  const std::vector<Eigen::Vector2d> far{{5, 5}, {6, 5}, {6, 6}};
  EXPECT_EQ(convex_overlap_area(a, far), 0.0);
}

TEST(Affordances, TopBottomPairPutsTheThumbOnTop) {
  // A handle: a larger top face (z = 0.06, 80 x 30 mm) over a smaller bottom face (z = 0.03, 60 x 25 mm).
  // By area the thumb would take the bottom and the fingers would point up (wrist under the hand): swapped.
  auto pts = testing::patch(Eigen::Vector3d(0, 0, 0.06), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
                            0.08, 0.03, 0.003);
  auto bottom = testing::patch(Eigen::Vector3d(0, 0, 0.03), -Eigen::Vector3d::UnitZ(),
                               Eigen::Vector3d::UnitX(), 0.06, 0.025, 0.003);
  pts.insert(pts.end(), bottom.begin(), bottom.end());
  const AffordanceResult r = find_affordances(pts);
  const GraspAffordance* best = r.best();
  ASSERT_NE(best, nullptr);
  EXPECT_TRUE(best->swapped);
  EXPECT_GT(r.faces[best->thumb_face].area_m2, r.faces[best->finger_face].area_m2);
  EXPECT_NEAR(best->fingers[3].position.z(), 0.06, 1e-6);  // thumb on top
  for (int k = 0; k < 3; ++k) {
    const auto& t = best->fingers[static_cast<std::size_t>(k)];
    if (t.used) {
      EXPECT_NEAR(t.position.z(), 0.03, 1e-6);
    }
  }
  EXPECT_LT(best->grasp_plane_normal.z(), -0.99);  // thumb face -> finger face: down
  EXPECT_LT(std::abs(best->approach.z()), 0.1);    // from the side
}

TEST(FingerSpread, FitsTheChordOfTheLargerFace) {
  const AffordanceConfig c;
  // A long chord: index, middle, ring at the Allegro spacing, centred opposite the thumb.
  const FingerSpread wide = spread_fingers({true, -0.05, 0.05}, c);
  EXPECT_EQ(wide.count, 3);
  EXPECT_NEAR(wide.offset_m[0], 0.0435, 1e-12);
  EXPECT_NEAR(wide.offset_m[1], 0.0, 1e-12);
  EXPECT_NEAR(wide.offset_m[2], -0.0435, 1e-12);
  // 57 mm, off centre (a partial face hull): three fingers 28.5 mm apart, shifted into the chord.
  const FingerSpread part = spread_fingers({true, -0.0375, 0.0195}, c);
  EXPECT_EQ(part.count, 3);
  EXPECT_NEAR(part.offset_m[0] - part.offset_m[1], 0.0285, 1e-12);
  EXPECT_NEAR(part.offset_m[1] - part.offset_m[2], 0.0285, 1e-12);
  EXPECT_NEAR(part.offset_m[0], 0.0195, 1e-12);
  EXPECT_NEAR(part.offset_m[2], -0.0375, 1e-12);
  // 40 mm: index and middle 40 mm apart, centred on the thumb.
  const FingerSpread two = spread_fingers({true, -0.02, 0.02}, c);
  EXPECT_EQ(two.count, 2);
  EXPECT_TRUE(two.used[0] && two.used[1] && !two.used[2]);
  EXPECT_NEAR(two.offset_m[0], 0.02, 1e-12);
  EXPECT_NEAR(two.offset_m[1], -0.02, 1e-12);
  // Wider than one spacing but the chord lies beside the thumb: shifted, both inside.
  const FingerSpread side = spread_fingers({true, 0.005, 0.06}, c);
  EXPECT_EQ(side.count, 2);
  EXPECT_GE(side.offset_m[1], 0.005 - 1e-12);
  EXPECT_LE(side.offset_m[0], 0.06 + 1e-12);
  // Too short for two: the middle alone, as near the thumb as the chord allows.
  const FingerSpread one = spread_fingers({true, 0.004, 0.02}, c);
  EXPECT_EQ(one.count, 1);
  EXPECT_TRUE(one.used[1] && !one.used[0] && !one.used[2]);
  EXPECT_NEAR(one.offset_m[1], 0.004, 1e-12);
  EXPECT_EQ(spread_fingers({}, c).count, 0);
}

TEST(FingerSpread, ChordOfASquareFaceAndTheSmallBoxUsesTwoFingers) {
  const PairFixture pf;  // 40 x 40 mm patches
  const FaceChord ch = face_chord(pf.a, pf.a.centroid, Eigen::Vector3d::UnitY(), 0.003);
  ASSERT_TRUE(ch.valid);
  const double half = 0.5 * (ch.hi_m - ch.lo_m);
  EXPECT_GT(half, 0.012);  // the patch is 40 mm wide (points spaced 4 mm: the hull is a little smaller)
  EXPECT_LT(half, 0.0175);
  EXPECT_FALSE(
      face_chord(pf.a, pf.a.centroid + Eigen::Vector3d(0.0, 0.0, 0.05), Eigen::Vector3d::UnitY(), 0.003)
          .valid);
  // A 60 x 40 x 40 mm box seen by the pipeline: the larger face's chord along y (~34 mm) takes two fingers
  // (the fixed 43.5 mm spread took the middle alone), both on the face.
  const auto pts = testing::box_points(kCentre, Eigen::Vector3d(0.03, 0.02, 0.02), 0.004);
  const AffordanceResult r = find_affordances(pts);
  const GraspAffordance* best = r.best();
  ASSERT_NE(best, nullptr);
  EXPECT_EQ(best->fingers_used, 2);
  const Face& ff = r.faces[best->finger_face];
  for (int k = 0; k < 3; ++k) {
    const auto& t = best->fingers[static_cast<std::size_t>(k)];
    if (t.used) {
      EXPECT_TRUE(inside_face(ff, t.position, 0.0));
    }
  }
}

}  // namespace
}  // namespace gk::host
