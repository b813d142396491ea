// Per-group label rates with Wilson score intervals.
#include "host/dataset/trial_stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace gk::host::dataset {
namespace {

LabelRates rates_of(const std::vector<const TrialRecord*>& trials) {
  LabelRates out;
  out.count = trials.size();
  for (std::size_t l = 0; l < kLabels.size(); ++l) {
    const auto n = static_cast<std::size_t>(std::count_if(
        trials.begin(), trials.end(), [&](const TrialRecord* r) { return label_value(*r, kLabels[l]); }));
    out.rates[l] = wilson_interval(n, trials.size());
  }
  return out;
}

}  // namespace

Proportion wilson_interval(std::size_t successes, std::size_t trials, double z) {
  Proportion p;
  p.successes = successes;
  p.trials = trials;
  if (trials == 0) return p;
  const double n = static_cast<double>(trials);
  const double phat = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (phat + z2 / (2.0 * n)) / denom;
  const double half = z / denom * std::sqrt(phat * (1.0 - phat) / n + z2 / (4.0 * n * n));
  p.rate = phat;
  p.low = std::max(0.0, centre - half);
  p.high = std::min(1.0, centre + half);
  return p;
}

const char* to_string(Label label) {
  switch (label) {
    case Label::kForceStop:
      return "force_stop";
    case Label::kLifted:
      return "lifted";
    case Label::kShakeHeld:
      return "shake_held";
    case Label::kHomeHeld:
      return "home_held";
    case Label::kForceClosure:
      return "force_closure";
  }
  return "unknown";
}

bool label_value(const TrialRecord& r, Label label) {
  switch (label) {
    case Label::kForceStop:
      return r.force_stop;
    case Label::kLifted:
      return r.lifted;
    case Label::kShakeHeld:
      return r.shake_held;
    case Label::kHomeHeld:
      return r.home_held;
    case Label::kForceClosure:
      return r.force_closure;
  }
  return false;
}

TrialStats trial_stats(const std::vector<TrialRecord>& trials) {
  using GroupKey = std::tuple<std::string, HypothesisSource, Effector>;
  std::map<GroupKey, std::vector<const TrialRecord*>> groups;
  std::vector<const TrialRecord*> all;
  for (const TrialRecord& r : trials) {
    groups[{r.object_id, r.source, r.effector}].push_back(&r);
    all.push_back(&r);
  }
  TrialStats out;
  for (const auto& [key, members] : groups)
    out.groups.push_back({std::get<0>(key), std::get<1>(key), std::get<2>(key), rates_of(members)});
  out.total = rates_of(all);
  return out;
}

}  // namespace gk::host::dataset
