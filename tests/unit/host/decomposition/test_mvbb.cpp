// 2D hulls and rectangles; MVBB containment, near-optimality, degenerate input and determinism.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "host/decomposition/hull2d.hpp"
#include "host/decomposition/mvbb.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/random.hpp"
#include "host/perception/synthetic.hpp"

namespace gk::host {
namespace {

void expect_contains_all(const OrientedBox& box, const Eigen::Matrix3Xd& pts) {
  ASSERT_TRUE(box.center.allFinite());
  ASSERT_TRUE(box.axes.allFinite());
  ASSERT_TRUE(box.extents.allFinite());
  EXPECT_GE(box.extents.minCoeff(), 0.0);
  EXPECT_NEAR((box.axes * box.axes.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(box.axes.determinant(), 1.0, 1e-9);
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    ASSERT_TRUE(box.contains(pts.col(i), 0.0)) << "point " << i << " outside";
  }
}

Eigen::Isometry3d random_pose(std::uint64_t seed) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = synthetic::random_rotation(seed);
  p.translation() = Eigen::Vector3d(0.3, -1.2, 0.8);
  return p;
}

TEST(Hull2d, MonotoneChainDropsInteriorAndCollinearPoints) {
  Points2 pts;
  for (int i = 0; i <= 10; ++i) {
    pts.emplace_back(i, 0);
    pts.emplace_back(i, 5);
    pts.emplace_back(0, i * 0.5);
    pts.emplace_back(10, i * 0.5);
  }
  Rng rng(1);
  for (int i = 0; i < 200; ++i) pts.emplace_back(rng.uniform(0.1, 9.9), rng.uniform(0.1, 4.9));
  const Points2 hull = convex_hull_2d(pts);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_DOUBLE_EQ(polygon_area(hull), 50.0);
  EXPECT_EQ(convex_hull_2d({{1, 1}, {1, 1}}).size(), 1u);
  EXPECT_EQ(convex_hull_2d({{0, 0}, {1, 1}, {2, 2}}).size(), 2u);
  EXPECT_TRUE(convex_hull_2d({}).empty());
}

TEST(Hull2d, MinAreaRectangleOfARotatedRectangle) {
  const double a = 0.3;
  const Eigen::Rotation2Dd R(a);
  Points2 pts;
  Rng rng(2);
  for (int i = 0; i < 500; ++i)
    pts.push_back(R * Eigen::Vector2d(rng.uniform(-2, 2), rng.uniform(-0.5, 0.5)));
  for (double sx : {-2.0, 2.0})
    for (double sy : {-0.5, 0.5}) pts.push_back(R * Eigen::Vector2d(sx, sy));
  const Rectangle2 r = min_area_rectangle(convex_hull_2d(pts));
  EXPECT_NEAR(r.area(), 4.0 * 1.0, 1e-9);
  EXPECT_NEAR(
      std::abs(r.u.dot(R * Eigen::Vector2d::UnitX())) + std::abs(r.u.dot(R * Eigen::Vector2d::UnitY())), 1.0,
      1e-9);
}

TEST(Mvbb, RandomRotatedBoxesAreRecoveredWithinOnePercent) {
  for (std::uint64_t s = 1; s <= 12; ++s) {
    Rng rng(100 + s);
    const Eigen::Vector3d e(rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.3), rng.uniform(0.01, 0.3));
    const Eigen::Isometry3d pose = random_pose(s);
    // Volume samples plus the corners: the optimum is the box itself.
    Eigen::Matrix3Xd pts(3, 5008);
    pts.leftCols(5000) = synthetic::box_volume_points(e, 5000, s, pose);
    for (int c = 0; c < 8; ++c) {
      pts.col(5000 + c) = pose * Eigen::Vector3d((c & 1 ? 0.5 : -0.5) * e.x(), (c & 2 ? 0.5 : -0.5) * e.y(),
                                                 (c & 4 ? 0.5 : -0.5) * e.z());
    }
    const OrientedBox box = minimum_volume_box(pts);
    expect_contains_all(box, pts);
    EXPECT_LE(box.volume(), e.prod() * 1.01) << "seed " << s;
    EXPECT_GE(box.volume(), e.prod() * (1 - 1e-9)) << "seed " << s;
  }
}

TEST(Mvbb, LargeSurfaceCloudsUseTheCoresetAndStayTight) {
  const Eigen::Isometry3d pose = random_pose(9);
  const Eigen::Matrix3Xd pts = pose * sample_surface(synthetic::box({0.2, 0.1, 0.05}), 60000, 3);
  MvbbStats st;
  const OrientedBox box = minimum_volume_box(pts, {}, &st);
  expect_contains_all(box, pts);
  EXPECT_LT(st.coreset_points, 20000u);
  EXPECT_LE(box.volume(), 0.2 * 0.1 * 0.05 * 1.005);
  // The box beats the PCA and axis-aligned boxes of an elongated diagonal cloud.
  EXPECT_LT(box.volume(), box_with_axes(pts, Eigen::Matrix3d::Identity()).volume());
}

TEST(Mvbb, DegenerateInputs) {
  // Planar: a rotated rectangle of points.
  const Eigen::Isometry3d pose = random_pose(4);
  Eigen::Matrix3Xd plane = synthetic::box_volume_points({0.2, 0.1, 0.0}, 500, 3, pose);
  OrientedBox b = minimum_volume_box(plane);
  expect_contains_all(b, plane);
  EXPECT_LT(b.extents.minCoeff(), 1e-12);
  EXPECT_NEAR(b.extents.maxCoeff(), 0.2, 0.01);
  // Collinear.
  Eigen::Matrix3Xd line(3, 50);
  for (int i = 0; i < 50; ++i)
    line.col(i) = Eigen::Vector3d(1, 2, 3) + i * 0.01 * Eigen::Vector3d(1, -1, 2).normalized();
  b = minimum_volume_box(line);
  expect_contains_all(b, line);
  EXPECT_NEAR(b.extents.maxCoeff(), 0.49, 1e-9);
  EXPECT_LT(b.volume(), 1e-20);
  // Duplicates and a single point.
  const Eigen::Matrix3Xd same = Eigen::Vector3d(0.5, 0.5, 0.5).replicate(1, 20);
  b = minimum_volume_box(same);
  expect_contains_all(b, same);
  EXPECT_EQ(b.extents, Eigen::Vector3d::Zero());
  EXPECT_EQ(minimum_volume_box(same.leftCols(1)).center, Eigen::Vector3d(0.5, 0.5, 0.5));
  // Two, three and four points; a tiny (micrometre) cloud far from the origin.
  for (int n : {2, 3, 4, 7}) {
    const Eigen::Matrix3Xd few =
        synthetic::box_volume_points({1, 0.5, 0.2}, static_cast<std::size_t>(n), 10 + n, pose);
    b = minimum_volume_box(few);
    expect_contains_all(b, few);
  }
  Eigen::Isometry3d far = pose;
  far.translation() = Eigen::Vector3d(1000, -2000, 500);
  const Eigen::Matrix3Xd tiny = synthetic::box_volume_points({2e-6, 1e-6, 5e-7}, 200, 5, far);
  b = minimum_volume_box(tiny);
  expect_contains_all(b, tiny);
  EXPECT_LT(b.volume(), 2e-6 * 1e-6 * 5e-7 * 1.5);
  EXPECT_THROW(minimum_volume_box(Eigen::Matrix3Xd(3, 0)), std::invalid_argument);
  Eigen::Matrix3Xd bad = same;
  bad(0, 3) = NAN;
  EXPECT_THROW(minimum_volume_box(bad), std::invalid_argument);
}

TEST(Mvbb, DeterministicForAGivenInputAndSeed) {
  const Eigen::Matrix3Xd pts = random_pose(5) * sample_surface(synthetic::mug(), 8000, 2);
  const OrientedBox a = minimum_volume_box(pts), b = minimum_volume_box(pts);
  EXPECT_EQ(a.center, b.center);
  EXPECT_EQ(a.axes, b.axes);
  EXPECT_EQ(a.extents, b.extents);
  MvbbOptions other;
  other.seed = 2;
  const OrientedBox c = minimum_volume_box(pts, other);
  expect_contains_all(c, pts);
  EXPECT_NEAR(c.volume(), a.volume(), 0.01 * a.volume());
}

TEST(Mvbb, ConvexHullVertices) {
  Eigen::Matrix3Xd pts(3, 9);
  int k = 0;
  for (int c = 0; c < 8; ++c) pts.col(k++) = Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1);
  pts.col(k) = Eigen::Vector3d::Constant(0.5);
  auto v = convex_hull_vertices(pts);
  EXPECT_EQ(v.size(), 8u);
  EXPECT_TRUE(convex_hull_vertices(pts.leftCols(3)).empty());
}

}  // namespace
}  // namespace gk::host
