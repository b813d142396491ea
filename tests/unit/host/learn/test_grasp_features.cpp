// The feature row of a box-face hypothesis: the documented layout, and the same row from a planner
// hypothesis (planning) as from the trial record it becomes (training).
#include <gtest/gtest.h>

#include <cmath>

#include "host/learn/grasp_features.hpp"
#include "tests/unit/host/grasp/box_fixtures.hpp"

namespace gk::host::learn {
namespace {

dataset::GraspFace sample_face() {
  dataset::GraspFace f;
  f.has_face = true;
  for (int c = 0; c < kGridCells; ++c)
    f.projection[static_cast<std::size_t>(c)] = static_cast<float>(c) / kGridCells;
  f.face_size_m = {0.06, 0.04, 0.08};
  f.closing_axis = 1;  // +v
  return f;
}

TEST(GraspFeatures, FollowTheDocumentedLayout) {
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();
  grasp.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // approach straight down
  const FeatureRow r = grasp_features(sample_face(), grasp, 0.05);
  EXPECT_EQ(kSourceFeatureCount, 228);
  EXPECT_EQ(kFeatureCount, 232);
  EXPECT_FLOAT_EQ(r[0], 0.0f);
  EXPECT_FLOAT_EQ(r[224], 224.0f / 225.0f);
  EXPECT_FLOAT_EQ(r[225], 0.06f);
  EXPECT_FLOAT_EQ(r[226], 0.04f);
  EXPECT_FLOAT_EQ(r[227], 0.08f);
  EXPECT_FLOAT_EQ(r[228], 0.0f);  // closes along v
  EXPECT_NEAR(r[229], -1.0f, 1e-6);
  EXPECT_FLOAT_EQ(r[230], 0.05f);
  EXPECT_FLOAT_EQ(r[231], 0.04f);  // the side along v
  dataset::GraspFace along_u = sample_face();
  along_u.closing_axis = 2;  // -u
  const FeatureRow ru = grasp_features(along_u, grasp, 0.05);
  EXPECT_FLOAT_EQ(ru[228], 1.0f);
  EXPECT_FLOAT_EQ(ru[231], 0.06f);
}

TEST(GraspFeatures, PlannerHypothesisAndItsRecordGiveTheSameRow) {
  Box box = test::make_box(0, Eigen::Vector3d(0.5, 0, 0.04), Eigen::Vector3d(0.05, 0.03, 0.08));
  Face& top = box.faces[4];
  top.projection.width = top.projection.height = kGridSide;
  top.projection.max_depth = 0.08;
  for (int c = 0; c < kGridCells; ++c)
    top.projection.grid[static_cast<std::size_t>(c)] = static_cast<float>(c % 3) * 0.25f;
  grasp::GraspHypothesis h;
  h.id = 7;
  h.box = 0;
  h.face = 4;
  h.orientation = 3;
  h.grasp.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  h.opening_width = 0.04;
  h.score.evaluated = true;
  h.score.total = 0.7;
  h.score.epsilon = 0.12;
  h.score.volume = 0.003;
  h.score.force_closure = true;
  const dataset::GraspFace f = grasp_face(box, h, {3, 7, 1});
  EXPECT_TRUE(f.has_face);
  EXPECT_EQ(f.planner_rank, 1);
  EXPECT_EQ(f.closing_axis, 3);
  EXPECT_DOUBLE_EQ(f.planner_eps_l1, 0.12);
  EXPECT_DOUBLE_EQ(f.planner_score, 0.7);
  EXPECT_TRUE(f.planner_force_closure);
  EXPECT_DOUBLE_EQ(f.face_size_m[0], top.dimensions.x());
  EXPECT_DOUBLE_EQ(f.face_size_m[1], top.dimensions.y());
  EXPECT_DOUBLE_EQ(f.face_size_m[2], 0.08);
  EXPECT_EQ(f.projection, top.projection.grid);
  EXPECT_EQ(grasp_face(box, h, {3, 1}).planner_rank, -1);
  h.score.evaluated = false;
  EXPECT_TRUE(std::isnan(grasp_face(box, h, {}).planner_eps_l1));
}

}  // namespace
}  // namespace gk::host::learn
