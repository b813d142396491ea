#pragma once
// Label rates of a set of trials per (object, source, effector) group, each with a Wilson score interval.
// Not real-time code.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "host/dataset/trial_record.hpp"

namespace gk::host::dataset {

// Two-sided 95 % standard normal quantile.
inline constexpr double kZ95 = 1.959963984540054;

// A binomial proportion with its Wilson score interval [low, high] (both in [0, 1]). With no trials the
// rate is 0 and the interval [0, 1].
struct Proportion {
  std::size_t successes = 0;
  std::size_t trials = 0;
  double rate = 0.0;
  double low = 0.0;
  double high = 1.0;
};

Proportion wilson_interval(std::size_t successes, std::size_t trials, double z = kZ95);

// The boolean labels the statistics count, in output order.
enum class Label { kForceStop, kLifted, kShakeHeld, kHomeHeld, kForceClosure };
inline constexpr std::array<Label, 5> kLabels = {Label::kForceStop, Label::kLifted, Label::kShakeHeld,
                                                 Label::kHomeHeld, Label::kForceClosure};
// The record's field name: "force_stop", "lifted", "shake_held", "home_held", "force_closure".
const char* to_string(Label label);
bool label_value(const TrialRecord& r, Label label);

// Rates of every label over `count` trials, in kLabels order.
struct LabelRates {
  std::size_t count = 0;
  std::array<Proportion, kLabels.size()> rates{};
};

struct GroupStats {
  std::string object_id;
  HypothesisSource source = HypothesisSource::kBox;
  Effector effector = Effector::kGripper;
  LabelRates labels;
};

struct TrialStats {
  std::vector<GroupStats> groups;  // sorted by (object_id, source, effector)
  LabelRates total;                // over every trial
};

TrialStats trial_stats(const std::vector<TrialRecord>& trials);

}  // namespace gk::host::dataset
