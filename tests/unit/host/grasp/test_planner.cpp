// The planner end to end on hand-built trees: task selection, scoring, ranking, determinism.
#include <gtest/gtest.h>

#include "host/grasp/grasp_planner.hpp"
#include "host/grasp/hypothesis_generation.hpp"
#include "tests/unit/host/grasp/box_fixtures.hpp"

using namespace gk::host;
using namespace gk::host::grasp;
using Eigen::Vector3d;

namespace {

// A big box near the middle and a small box sticking out to +y.
BoxTree two_boxes() {
  return test::make_tree({test::make_box(1, Vector3d(0.5, 0.0, 0.04), Vector3d(0.06, 0.05, 0.08)),
                          test::make_box(2, Vector3d(0.5, 0.12, 0.02), Vector3d(0.03, 0.03, 0.04))});
}

}  // namespace

TEST(Planner, PickTakesTheLargestBoxWithPowerGraspsShowTheOutermostWithPinch) {
  const BoxTree tree = two_boxes();
  PlannerConfig c;
  c.table_z = 0.0;
  c.viewpoint = Vector3d(1.0, 0.0, 1.0);
  c.task = Task::kPick;
  const auto pick = plan_grasps(tree, c);
  EXPECT_EQ(pick.target_box, 1);
  ASSERT_NE(pick.best(), nullptr) << pick.rejection_summary();
  EXPECT_EQ(pick.best()->box, 1);
  EXPECT_EQ(pick.best()->type, GraspType::kPower);
  EXPECT_EQ(pick.rejected_by[static_cast<size_t>(FilterKind::kTask)], 24);
  for (const auto& h : pick.hypotheses) {
    if (h.box == 2) {
      ASSERT_TRUE(h.rejected_by(FilterKind::kTask));
      EXPECT_NE(h.rejections[0].reason.find("largest"), std::string::npos);
    }
  }
  c.task = Task::kShow;
  const auto show = plan_grasps(tree, c);
  EXPECT_EQ(show.target_box, 2);
  ASSERT_NE(show.best(), nullptr) << show.rejection_summary();
  EXPECT_EQ(show.best()->box, 2);
  EXPECT_EQ(show.best()->type, GraspType::kPinch);
  // Outermost from the robot base instead: box 2 is still farther from the base at the origin? It is
  // at (0.5, 0.12): yes; with the base behind it at +y, box 1 is outermost.
  c.outermost = OutermostReference::kRobotBase;
  c.reach.base_in_world.translation() = Vector3d(0.5, 0.8, 0.0);
  EXPECT_EQ(plan_grasps(tree, c).target_box, 1);
}

TEST(Planner, RankingIsDeterministicAndOrdered) {
  const BoxTree tree = two_boxes();
  PlannerConfig c;
  c.table_z = 0.0;
  c.enable(FilterKind::kTask, false);
  const auto a = plan_grasps(tree, c);
  const auto b = plan_grasps(tree, c);
  ASSERT_FALSE(a.ranking.empty());
  EXPECT_EQ(a.ranking, b.ranking);
  for (size_t i = 0; i < a.hypotheses.size(); ++i) {
    EXPECT_EQ(a.hypotheses[i].score.total, b.hypotheses[i].score.total);
    EXPECT_EQ(a.hypotheses[i].score.epsilon, b.hypotheses[i].score.epsilon);
  }
  for (size_t i = 1; i < a.ranking.size(); ++i) {
    const auto& p = a.hypotheses[static_cast<size_t>(a.ranking[i - 1])].score;
    const auto& q = a.hypotheses[static_cast<size_t>(a.ranking[i])].score;
    EXPECT_TRUE(p.force_closure >= q.force_closure);
    if (p.force_closure == q.force_closure) {
      EXPECT_GE(p.total, q.total);
    }
  }
  // Scores are the documented combination.
  const auto& best = *a.best();
  EXPECT_TRUE(best.score.force_closure);
  EXPECT_GT(best.score.epsilon, 0.0);
  EXPECT_GT(best.score.volume, 0.0);
  EXPECT_NEAR(best.score.total, total_score(best.score, c.weights), 1e-12);
  // Rejected hypotheses were not scored (cheap filters first).
  for (const auto& h : a.hypotheses) {
    if (h.rejected_by(FilterKind::kOcclusion)) {
      EXPECT_FALSE(h.score.evaluated);
    }
  }
}

TEST(Planner, NoValidHypothesisNamesTheFilters) {
  // A box wider than the aperture in both face directions except along its 0.2 m depth.
  const BoxTree tree =
      test::make_tree({test::make_box(0, Vector3d(0.5, 0.0, 0.05), Vector3d(0.2, 0.1, 0.1))});
  PlannerConfig c;
  const auto r = plan_grasps(tree, c);
  EXPECT_TRUE(r.ranking.empty());
  EXPECT_EQ(r.best(), nullptr);
  EXPECT_EQ(r.rejected_by[static_cast<size_t>(FilterKind::kGraspability)], 24);
  EXPECT_NE(r.rejection_summary().find("graspability: 24"), std::string::npos) << r.rejection_summary();
  EXPECT_NE(r.rejection_summary().find("visibility: off"), std::string::npos);
}

TEST(Planner, AttachesHypothesesToTheBoxes) {
  BoxTree tree = two_boxes();
  PlannerConfig c;
  c.table_z = 0.0;
  const auto r = plan_grasps(tree, c);
  attach_hypotheses(tree, r);
  EXPECT_EQ(tree.box(1).hypotheses.size(), 24u);
  EXPECT_EQ(tree.box(2).hypotheses.size(), 24u);
  EXPECT_TRUE(tree.box(0).hypotheses.empty());
  int scored = 0;
  for (const auto& rec : tree.box(1).hypotheses) {
    if (!std::isnan(rec.score)) ++scored;
    EXPECT_EQ(rec.kind, "power");
  }
  EXPECT_EQ(scored, static_cast<int>(r.ranking.size()));
}
