// Ranking metrics against hand-counted answers.
#include <gtest/gtest.h>

#include <cmath>

#include "host/learn/ranking_metrics.hpp"

namespace gk::host::learn {
namespace {

GraspExample example(const std::string& object, int rank, bool success, double eps = 0.0) {
  GraspExample e;
  e.object_id = object;
  e.seed = 1;
  e.planner_rank = rank;
  e.passed_filters = rank >= 0;
  e.success = success;
  e.planner_eps_l1 = eps;
  return e;
}

// Two objects of five hypotheses; the planner ranks three of each.
std::vector<GraspExample> sample() {
  return {example("a", 0, false, 0.1), example("a", 1, true, 0.3),   example("a", 2, false, 0.2),
          example("a", -1, true, NAN), example("a", -1, false, NAN), example("b", 1, true, 0.2),
          example("b", 0, false, 0.1), example("b", 2, false, 0.0),  example("b", -1, false, NAN),
          example("b", -1, true, NAN)};
}

TEST(RankingMetrics, HeuristicFollowsThePlannerRank) {
  const auto ex = sample();
  const TopResult t = top_success(ex, heuristic_scores(ex), Candidates::kValid, 0.2);
  EXPECT_EQ(t.runs, 2);
  EXPECT_EQ(t.top1.successes, 0u);       // both planner choices fail
  EXPECT_EQ(t.top_fraction.trials, 2u);  // ceil(0.2 * 3) = 1 per run
  const TopResult half =
      top_success(ex, heuristic_scores(ex), Candidates::kValid, 0.6);  // ceil(1.8) = 2 of 3 per run
  EXPECT_EQ(half.top_fraction.trials, 4u);
  EXPECT_EQ(half.top_fraction.successes, 2u);
}

TEST(RankingMetrics, AnalyticEpsPicksTheBestScoredAndPutsUnscoredLast) {
  const auto ex = sample();
  const TopResult t = top_success(ex, analytic_eps_scores(ex), Candidates::kValid, 0.2);
  EXPECT_EQ(t.top1.successes, 2u);  // eps 0.3 in a and 0.2 in b both succeed
  const TopResult all = top_success(ex, analytic_eps_scores(ex), Candidates::kAll, 0.2);
  EXPECT_EQ(all.top_fraction.trials, 2u);  // ceil(0.2 * 5) = 1
  EXPECT_EQ(all.top_fraction.successes, 2u);
}

TEST(RankingMetrics, GainIsTheDifferenceWithABootstrapInterval) {
  const auto ex = sample();
  const Gain g =
      top_fraction_gain(ex, analytic_eps_scores(ex), heuristic_scores(ex), Candidates::kValid, 0.2);
  EXPECT_DOUBLE_EQ(g.gain, 1.0);
  EXPECT_DOUBLE_EQ(g.low, 1.0);  // every resample of the objects gains the same
  const Gain none =
      top_fraction_gain(ex, heuristic_scores(ex), heuristic_scores(ex), Candidates::kValid, 0.2);
  EXPECT_DOUBLE_EQ(none.gain, 0.0);
  EXPECT_DOUBLE_EQ(none.high, 0.0);
}

TEST(RankingMetrics, CurvesOfSeparatedAndReversedScores) {
  const std::vector<bool> labels = {true, true, false, false, false};
  const Curves perfect = score_curves({5, 4, 3, 2, 1}, labels);
  EXPECT_DOUBLE_EQ(perfect.roc_auc, 1.0);
  EXPECT_DOUBLE_EQ(perfect.average_precision, 1.0);
  EXPECT_EQ(perfect.positives, 2);
  const Curves reversed = score_curves({1, 2, 3, 4, 5}, labels);
  EXPECT_DOUBLE_EQ(reversed.roc_auc, 0.0);
  const Curves tied = score_curves({1, 1, 1, 1, 1}, labels);
  EXPECT_DOUBLE_EQ(tied.roc_auc, 0.5);  // one threshold: the diagonal
  EXPECT_NEAR(tied.average_precision, 0.4, 1e-12);
  EXPECT_TRUE(std::isnan(score_curves({1, 2}, {false, false}).roc_auc));
}

}  // namespace
}  // namespace gk::host::learn
