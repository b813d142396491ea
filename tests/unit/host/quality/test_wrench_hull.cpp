// 6D hull: analytic polytopes, degenerate sets, both qhull methods.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "host/quality/wrench_hull.hpp"

namespace q = gk::host::quality;

namespace {

std::vector<q::Wrench> hypercube(double half, const q::Wrench& shift = q::Wrench::Zero()) {
  std::vector<q::Wrench> pts;
  for (int mask = 0; mask < 64; ++mask) {
    q::Wrench w;
    for (int k = 0; k < 6; ++k) w[k] = ((mask >> k) & 1) ? half : -half;
    pts.push_back(w + shift);
  }
  return pts;
}

std::vector<q::Wrench> cross_polytope() {
  std::vector<q::Wrench> pts;
  for (int k = 0; k < 6; ++k) {
    pts.push_back(q::Wrench::Unit(k));
    pts.push_back(-q::Wrench::Unit(k));
  }
  return pts;
}

}  // namespace

TEST(WrenchHull, HypercubeVolumeAndInradius) {
  for (auto method : {q::HullMethod::kTriangulated, q::HullMethod::kJoggled, q::HullMethod::kAuto}) {
    q::HullOptions opt;
    opt.method = method;
    const auto hull = q::compute_wrench_hull(hypercube(1.0), opt);
    ASSERT_TRUE(hull.full_dimensional) << hull.diagnosis;
    EXPECT_EQ(hull.affine_rank, 6);
    EXPECT_NEAR(hull.volume, 64.0, 1e-6);
    EXPECT_NEAR(q::inner_ball_radius(hull), 1.0, 1e-6);
    // Off-centre point: distance to the nearest facet.
    q::Wrench p = q::Wrench::Zero();
    p[2] = 0.75;
    EXPECT_NEAR(q::inner_ball_radius(hull, p), 0.25, 1e-6);
  }
}

TEST(WrenchHull, CrossPolytopeVolumeAndInradius) {
  const auto hull = q::compute_wrench_hull(cross_polytope());
  ASSERT_TRUE(hull.full_dimensional) << hull.diagnosis;
  EXPECT_NEAR(hull.volume, 64.0 / 720.0, 1e-9);  // 2^n / n!
  EXPECT_NEAR(q::inner_ball_radius(hull), 1.0 / std::sqrt(6.0), 1e-9);
  EXPECT_EQ(hull.facets.size(), 64u);  // 2^6 simplicial facets
}

TEST(WrenchHull, OriginOutsideGivesZeroRadius) {
  q::Wrench shift = q::Wrench::Zero();
  shift[0] = 1.5;
  const auto hull = q::compute_wrench_hull(hypercube(1.0, shift));
  ASSERT_TRUE(hull.full_dimensional);
  EXPECT_NEAR(hull.volume, 64.0, 1e-6);
  EXPECT_EQ(q::inner_ball_radius(hull), 0.0);
  shift[0] = 1.0;  // origin on the boundary
  EXPECT_EQ(q::inner_ball_radius(q::compute_wrench_hull(hypercube(1.0, shift))), 0.0);
}

TEST(WrenchHull, DegenerateSetsAreFlatNotErrors) {
  // Empty, too few, flat (last coordinate zero), a single repeated point, non-finite.
  std::vector<std::vector<q::Wrench>> cases;
  cases.push_back({});
  cases.push_back({q::Wrench::Unit(0), q::Wrench::Unit(1), q::Wrench::Unit(2)});
  auto flat = hypercube(1.0);
  for (auto& w : flat) w[5] = 0.0;
  cases.push_back(flat);
  cases.push_back(std::vector<q::Wrench>(20, q::Wrench::Constant(0.3)));
  auto bad = hypercube(1.0);
  bad[3][2] = std::nan("");
  cases.push_back(bad);
  for (const auto& pts : cases) {
    const auto hull = q::compute_wrench_hull(pts);
    EXPECT_FALSE(hull.full_dimensional);
    EXPECT_EQ(hull.volume, 0.0);
    EXPECT_TRUE(hull.facets.empty());
    EXPECT_FALSE(hull.diagnosis.empty());
    EXPECT_EQ(q::inner_ball_radius(hull), 0.0);
  }
  auto flat_hull = q::compute_wrench_hull(flat);
  EXPECT_EQ(flat_hull.affine_rank, 5);
}

TEST(WrenchHull, DuplicatedPointsDoNotChangeTheHull) {
  auto pts = cross_polytope();
  const auto once = q::compute_wrench_hull(pts);
  auto twice = pts;
  twice.insert(twice.end(), pts.begin(), pts.end());
  twice.push_back(q::Wrench::Zero());  // an interior point too
  const auto dup = q::compute_wrench_hull(twice);
  ASSERT_TRUE(dup.full_dimensional) << dup.diagnosis;
  EXPECT_NEAR(dup.volume, once.volume, 1e-9);
  EXPECT_NEAR(q::inner_ball_radius(dup), q::inner_ball_radius(once), 1e-9);
}

TEST(WrenchHull, IncrementalInnerRadiusMatchesFullHull) {
  // Random point clouds around (and sometimes away from) the origin.
  std::srand(11);
  auto rnd = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  int inside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<q::Wrench> pts;
    const int n = 10 + trial;
    q::Wrench shift = q::Wrench::Zero();
    shift[trial % 6] = (trial % 3 == 0) ? 0.8 : 0.0;
    for (int i = 0; i < n; ++i) {
      q::Wrench w;
      for (int k = 0; k < 6; ++k) w[k] = rnd();
      pts.push_back(w + shift);
    }
    const auto full = q::compute_wrench_hull(pts);
    ASSERT_TRUE(full.full_dimensional);
    const double expected = q::inner_ball_radius(full);
    for (auto method : {q::HullMethod::kAuto, q::HullMethod::kTriangulated}) {
      q::HullOptions opt;
      opt.method = method;
      const auto inc = q::origin_inner_radius(pts, opt);
      EXPECT_NEAR(inc.radius, expected, 1e-9) << "trial " << trial;
      EXPECT_EQ(inc.origin_inside, expected > 0.0);
      EXPECT_LE(inc.points_in_hull, n);
    }
    inside += expected > 0.0 ? 1 : 0;
  }
  EXPECT_GT(inside, 5);  // both outcomes are exercised
  EXPECT_LT(inside, 40);
}

TEST(WrenchHull, IncrementalInnerRadiusOnPolytopesAndDegenerateSets) {
  EXPECT_NEAR(q::origin_inner_radius(hypercube(1.0)).radius, 1.0, 1e-9);
  EXPECT_NEAR(q::origin_inner_radius(cross_polytope()).radius, 1.0 / std::sqrt(6.0), 1e-9);
  auto flat = hypercube(1.0);
  for (auto& w : flat) w[5] = 0.0;
  const auto r = q::origin_inner_radius(flat);
  EXPECT_EQ(r.radius, 0.0);
  EXPECT_EQ(r.affine_rank, 5);
  EXPECT_EQ(q::origin_inner_radius({}).radius, 0.0);
}
