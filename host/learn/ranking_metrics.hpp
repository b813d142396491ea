#pragma once
// How well a ranker picks grasps: success of the top-1 and the top fraction of each planner run's
// candidates, ROC and precision-recall of its scores, with 95 % intervals. Not real-time code.

#include <cstdint>
#include <string>
#include <vector>

#include "host/dataset/trial_stats.hpp"
#include "host/learn/grasp_examples.hpp"

namespace gk::host::learn {

// Which hypotheses of a planner run a ranker orders.
enum class Candidates {
  kValid,  // those that passed the planner's filters (what the planner chooses among)
  kAll,    // every hypothesis, filtered or not
};

// The baseline scores (higher = better): the planner's order (its rank; unranked ones after, in planner
// order) and the analytic epsilon of the jaw contacts on the box model (unscored ones last).
std::vector<double> heuristic_scores(const std::vector<GraspExample>& examples);
std::vector<double> analytic_eps_scores(const std::vector<GraspExample>& examples);

using Rate = dataset::Proportion;  // with its 95 % Wilson score interval

// Per planner run (object and seed): the candidates sorted by score, best first (ties: the planner's
// order); the top-1 and the best ceil(fraction * n) pooled over the runs.
struct TopResult {
  int runs = 0;  // planner runs with at least one candidate
  Rate top1;
  Rate top_fraction;
};
TopResult top_success(const std::vector<GraspExample>& examples, const std::vector<double>& scores,
                      Candidates candidates, double fraction);

// The gain in pooled top-fraction success of `ours` over `baseline` with a 95 % interval from a paired
// bootstrap over objects (`resamples` draws of the objects with replacement, seeded).
struct Gain {
  double gain = 0.0;  // ours - baseline, in success-rate units
  double low = 0.0, high = 0.0;
};
Gain top_fraction_gain(const std::vector<GraspExample>& examples, const std::vector<double>& ours,
                       const std::vector<double>& baseline, Candidates candidates, double fraction,
                       int resamples = 2000, std::uint64_t seed = 1);

// ROC (false-positive rate, true-positive rate) and precision-recall points of `scores` against
// `labels`, thresholds from high to low, with the area under the ROC and the average precision.
struct Curves {
  std::vector<double> fpr, tpr;  // ROC, from (0, 0) to (1, 1)
  std::vector<double> recall, precision;
  double roc_auc = 0.0;            // NaN without both classes
  double average_precision = 0.0;  // NaN without positives
  int positives = 0, negatives = 0;
};
Curves score_curves(const std::vector<double>& scores, const std::vector<bool>& labels);

// Indices of the examples that are candidates.
std::vector<std::size_t> candidate_indices(const std::vector<GraspExample>& examples, Candidates candidates);

}  // namespace gk::host::learn
