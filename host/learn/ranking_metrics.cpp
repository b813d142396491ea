#include "host/learn/ranking_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <utility>

namespace gk::host::learn {

namespace {

bool is_candidate(const GraspExample& e, Candidates c) {
  return c == Candidates::kAll || e.planner_rank >= 0;
}

// Candidate indices grouped by planner run, each group sorted best first (stable: the planner's order).
std::map<std::pair<std::string, std::uint64_t>, std::vector<std::size_t>> ranked_runs(
    const std::vector<GraspExample>& examples, const std::vector<double>& scores, Candidates candidates) {
  std::map<std::pair<std::string, std::uint64_t>, std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < examples.size(); ++i) {
    if (is_candidate(examples[i], candidates)) runs[{examples[i].object_id, examples[i].seed}].push_back(i);
  }
  for (auto& [run, idx] : runs) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  }
  return runs;
}

struct Counts {
  int top1_s = 0, top1_n = 0, frac_s = 0, frac_n = 0;
};

// Per object: successes and picks of the top-1 and top fraction over its runs.
std::map<std::string, Counts> counts_by_object(const std::vector<GraspExample>& examples,
                                               const std::vector<double>& scores, Candidates candidates,
                                               double fraction) {
  std::map<std::string, Counts> by_object;
  for (const auto& [run, idx] : ranked_runs(examples, scores, candidates)) {
    Counts& c = by_object[run.first];
    const std::size_t k = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(idx.size()) - 1e-9)));
    c.top1_n += 1;
    c.top1_s += examples[idx.front()].success ? 1 : 0;
    for (std::size_t j = 0; j < k; ++j) c.frac_s += examples[idx[j]].success ? 1 : 0;
    c.frac_n += static_cast<int>(k);
  }
  return by_object;
}

}  // namespace

std::vector<double> heuristic_scores(const std::vector<GraspExample>& examples) {
  std::vector<double> s(examples.size());
  for (std::size_t i = 0; i < examples.size(); ++i) {
    s[i] = examples[i].planner_rank >= 0 ? -static_cast<double>(examples[i].planner_rank) : -1e9;
  }
  return s;
}

std::vector<double> analytic_eps_scores(const std::vector<GraspExample>& examples) {
  std::vector<double> s(examples.size());
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const double e = examples[i].planner_eps_l1;
    s[i] = std::isfinite(e) ? e : -std::numeric_limits<double>::infinity();
  }
  return s;
}

TopResult top_success(const std::vector<GraspExample>& examples, const std::vector<double>& scores,
                      Candidates candidates, double fraction) {
  Counts total;
  for (const auto& [id, c] : counts_by_object(examples, scores, candidates, fraction)) {
    total.top1_s += c.top1_s;
    total.top1_n += c.top1_n;
    total.frac_s += c.frac_s;
    total.frac_n += c.frac_n;
  }
  TopResult out;
  out.runs = total.top1_n;
  out.top1 = dataset::wilson_interval(static_cast<std::size_t>(total.top1_s),
                                      static_cast<std::size_t>(total.top1_n));
  out.top_fraction = dataset::wilson_interval(static_cast<std::size_t>(total.frac_s),
                                              static_cast<std::size_t>(total.frac_n));
  return out;
}

Gain top_fraction_gain(const std::vector<GraspExample>& examples, const std::vector<double>& ours,
                       const std::vector<double>& baseline, Candidates candidates, double fraction,
                       int resamples, std::uint64_t seed) {
  const auto a = counts_by_object(examples, ours, candidates, fraction);
  const auto b = counts_by_object(examples, baseline, candidates, fraction);
  std::vector<std::pair<Counts, Counts>> objects;
  for (const auto& [id, c] : a) objects.emplace_back(c, b.at(id));
  auto gain_of = [](const std::vector<const std::pair<Counts, Counts>*>& pick) {
    double sa = 0, na = 0, sb = 0, nb = 0;
    for (const auto* p : pick) {
      sa += p->first.frac_s;
      na += p->first.frac_n;
      sb += p->second.frac_s;
      nb += p->second.frac_n;
    }
    return (na > 0 ? sa / na : 0.0) - (nb > 0 ? sb / nb : 0.0);
  };
  Gain g;
  std::vector<const std::pair<Counts, Counts>*> all;
  for (const auto& o : objects) all.push_back(&o);
  g.gain = gain_of(all);
  if (objects.empty()) return g;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, objects.size() - 1);
  std::vector<double> draws;
  draws.reserve(static_cast<std::size_t>(resamples));
  std::vector<const std::pair<Counts, Counts>*> sample(objects.size());
  for (int r = 0; r < resamples; ++r) {
    for (auto& s : sample) s = &objects[pick(rng)];
    draws.push_back(gain_of(sample));
  }
  std::sort(draws.begin(), draws.end());
  auto quantile = [&](double q) {
    return draws[static_cast<std::size_t>(std::floor(q * static_cast<double>(draws.size() - 1)))];
  };
  g.low = quantile(0.025);
  g.high = quantile(0.975);
  return g;
}

Curves score_curves(const std::vector<double>& scores, const std::vector<bool>& labels) {
  Curves c;
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  for (bool l : labels) (l ? c.positives : c.negatives) += 1;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.fpr.push_back(0.0);
  c.tpr.push_back(0.0);
  int tp = 0, fp = 0;
  double auc = 0.0, ap = 0.0, last_recall = 0.0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    (labels[order[i]] ? tp : fp) += 1;
    // One point per distinct threshold.
    if (i + 1 < order.size() && scores[order[i + 1]] == scores[order[i]]) continue;
    const double tpr = c.positives ? static_cast<double>(tp) / c.positives : 0.0;
    const double fpr = c.negatives ? static_cast<double>(fp) / c.negatives : 0.0;
    auc += (fpr - c.fpr.back()) * (tpr + c.tpr.back()) / 2.0;
    c.fpr.push_back(fpr);
    c.tpr.push_back(tpr);
    const double precision = static_cast<double>(tp) / (tp + fp);
    c.recall.push_back(tpr);
    c.precision.push_back(precision);
    ap += (tpr - last_recall) * precision;
    last_recall = tpr;
  }
  c.roc_auc = c.positives && c.negatives ? auc : nan;
  c.average_precision = c.positives ? ap : nan;
  return c;
}

std::vector<std::size_t> candidate_indices(const std::vector<GraspExample>& examples, Candidates candidates) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < examples.size(); ++i) {
    if (is_candidate(examples[i], candidates)) idx.push_back(i);
  }
  return idx;
}

}  // namespace gk::host::learn
