// Exploration supervisor: qhull faces (sorted, outward), the ExploreCommand at the largest face centres,
// the interval, degenerate input.
#include <gtest/gtest.h>

#include <cmath>

#include "host/tactile/exploration_supervisor.hpp"
#include "tests/unit/host/tactile/fixtures.hpp"

namespace gk::host {
namespace {

TEST(ConvexHullFaces, CubeCornersGiveTwelveOutwardTriangles) {
  std::vector<Eigen::Vector3d> pts;
  for (int c = 0; c < 8; ++c) pts.emplace_back(c & 1 ? 0.1 : 0.0, c & 2 ? 0.1 : 0.0, c & 4 ? 0.1 : 0.0);
  pts.emplace_back(0.05, 0.05, 0.05);  // interior: not on the hull
  std::vector<HullFace> faces;
  ASSERT_EQ(convex_hull_faces(pts, &faces), Status::kOk);
  ASSERT_EQ(faces.size(), 12u);
  const Eigen::Vector3d centre(0.05, 0.05, 0.05);
  double total = 0.0;
  for (const auto& f : faces) {
    EXPECT_NEAR(f.area_m2, 0.005, 1e-9);
    EXPECT_GT((f.centroid - centre).dot(f.normal), 0.049);
    total += f.area_m2;
  }
  EXPECT_NEAR(total, 0.06, 1e-9);
}

TEST(ConvexHullFaces, DegenerateInputIsRejectedOrJoggled) {
  std::vector<HullFace> faces;
  std::vector<Eigen::Vector3d> pts{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                   Eigen::Vector3d::UnitY()};
  EXPECT_EQ(convex_hull_faces(pts, &faces), Status::kInvalid);
  pts.emplace_back(NAN, 0, 0);
  EXPECT_EQ(convex_hull_faces(pts, &faces), Status::kInvalid);
  pts.back() = Eigen::Vector3d(1, 1, 0);  // coplanar
  const Status s = convex_hull_faces(pts, &faces);
  EXPECT_TRUE(s == Status::kOk || s == Status::kUnsupported);
}

TEST(ExplorationSupervisor, SendsTheCentresOfTheTenLargestFacesAtItsInterval) {
  ContactSet contacts;
  // A sparse sample of a sphere's top half: large hull triangles between the samples.
  const Eigen::Vector3d c(0.5, 0.0, 0.15);
  for (const auto& p : testing::sphere_points(c, 0.05, 40, 0.15)) {
    TactileContact t;
    t.position = p.position;
    t.normal = p.normal;
    ASSERT_NE(contacts.add(t), AddOutcome::kInvalid);
  }
  ExplorationSupervisorConfig cfg;
  cfg.interval_ns = 1'000'000'000;
  ExplorationSupervisor sup(cfg);
  const auto cmd = sup.update(0, contacts);
  ASSERT_TRUE(cmd.has_value());
  EXPECT_EQ(cmd->count, 10);
  EXPECT_EQ(cmd->id, cfg.first_id);
  ASSERT_EQ(sup.last_selected().size(), 10u);
  for (std::size_t i = 0; i < cmd->count; ++i) {
    const Eigen::Vector3d a(cmd->attractors_m[i][0], cmd->attractors_m[i][1], cmd->attractors_m[i][2]);
    EXPECT_LT((a - sup.last_selected()[i].centroid).norm(), 1e-12);
    EXPECT_LT((a - c).norm(), 0.05);  // inside the (convex) object
    if (i > 0) {
      EXPECT_LE(sup.last_selected()[i].area_m2, sup.last_selected()[i - 1].area_m2);
    }
  }
  // The selection is the largest faces that are away from contacts.
  EXPECT_GE(sup.last_selected()[0].area_m2, sup.last_hull()[0].area_m2 * 0.999);
  // Not again before the interval, nor without new contacts after it.
  EXPECT_FALSE(sup.update(500'000'000, contacts).has_value());
  EXPECT_FALSE(sup.update(1'500'000'000, contacts).has_value());
  TactileContact t;
  t.position = c + Eigen::Vector3d(0.0, 0.0, 0.05) + Eigen::Vector3d(0.03, 0.0, -0.01);
  t.normal = Eigen::Vector3d::UnitZ();
  ASSERT_NE(contacts.add(t), AddOutcome::kInvalid);
  const auto again = sup.update(1'600'000'000, contacts);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->id, cfg.first_id + 1);
  EXPECT_EQ(sup.counters().commands, 2u);
}

TEST(ExplorationSupervisor, NoCommandWithoutEnoughPoints) {
  ContactSet contacts;
  for (int i = 0; i < 5; ++i) {
    TactileContact t;
    t.position = Eigen::Vector3d(0.01 * i, 0.02 * (i % 2), 0.03 * (i % 3));
    (void)contacts.add(t);
  }
  ExplorationSupervisor sup;
  EXPECT_FALSE(sup.update(0, contacts).has_value());
  EXPECT_EQ(sup.counters().updates, 0u);
}

}  // namespace
}  // namespace gk::host
