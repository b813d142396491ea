// Wilson score intervals and the per-group label rates.
#include <gtest/gtest.h>

#include "host/dataset/trial_stats.hpp"
#include "tests/unit/host/dataset/trial_fixtures.hpp"

namespace gk::host::dataset {
namespace {

struct Known {
  std::size_t successes, trials;
  double low, high;
};

// Textbook 95 % Wilson score intervals (no continuity correction).
TEST(WilsonInterval, MatchesKnownValues) {
  const Known known[] = {{81, 263, 0.2553, 0.3662}, {15, 148, 0.0624, 0.1605}, {0, 20, 0.0, 0.1611},
                         {1, 29, 0.0061, 0.1718},   {5, 10, 0.2366, 0.7634},   {10, 10, 0.7225, 1.0}};
  for (const Known& k : known) {
    const Proportion p = wilson_interval(k.successes, k.trials);
    EXPECT_NEAR(p.low, k.low, 5e-5) << k.successes << "/" << k.trials;
    EXPECT_NEAR(p.high, k.high, 5e-5) << k.successes << "/" << k.trials;
    EXPECT_DOUBLE_EQ(p.rate, static_cast<double>(k.successes) / static_cast<double>(k.trials));
    EXPECT_EQ(p.successes, k.successes);
    EXPECT_EQ(p.trials, k.trials);
  }
}

TEST(WilsonInterval, NarrowsWithMoreTrialsAndHandlesNone) {
  const Proportion small = wilson_interval(4, 10);
  const Proportion large = wilson_interval(400, 1000);
  EXPECT_LT(large.high - large.low, small.high - small.low);
  EXPECT_LT(large.low, 0.4);
  EXPECT_GT(large.high, 0.4);
  const Proportion none = wilson_interval(0, 0);
  EXPECT_EQ(none.rate, 0.0);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
}

TEST(TrialStats, CountsEachGroupAndTheTotal) {
  std::vector<TrialRecord> trials;
  // mug/box: 4 gripper trials (even indices), 3 lifted; cup/random: 2 hand trials, none lifted.
  for (std::uint32_t i = 0; i < 8; i += 2) {
    TrialRecord r = testing::sample_trial("mug", HypothesisSource::kBox, 1, i);
    r.lifted = i != 0;
    r.force_closure = true;
    trials.push_back(r);
  }
  for (std::uint32_t i = 1; i < 5; i += 2) {
    TrialRecord r = testing::sample_trial("cup", HypothesisSource::kRandom, 1, i);
    r.lifted = false;
    r.force_closure = false;
    trials.push_back(r);
  }
  const TrialStats s = trial_stats(trials);
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_EQ(s.groups[0].object_id, "cup");  // sorted by object
  EXPECT_EQ(s.groups[0].effector, Effector::kHand);
  EXPECT_EQ(s.groups[0].labels.count, 2u);
  EXPECT_EQ(s.groups[1].object_id, "mug");
  EXPECT_EQ(s.groups[1].source, HypothesisSource::kBox);
  EXPECT_EQ(s.groups[1].labels.count, 4u);
  const auto at = [](Label l) { return static_cast<std::size_t>(l); };
  EXPECT_EQ(s.groups[1].labels.rates[at(Label::kLifted)].successes, 3u);
  EXPECT_DOUBLE_EQ(s.groups[1].labels.rates[at(Label::kLifted)].rate, 0.75);
  EXPECT_EQ(s.groups[0].labels.rates[at(Label::kLifted)].successes, 0u);
  EXPECT_EQ(s.groups[1].labels.rates[at(Label::kForceClosure)].successes, 4u);
  EXPECT_EQ(s.total.count, 6u);
  EXPECT_EQ(s.total.rates[at(Label::kLifted)].successes, 3u);
  EXPECT_EQ(s.total.rates[at(Label::kForceClosure)].successes, 4u);
  const Proportion expect = wilson_interval(3, 6);
  EXPECT_DOUBLE_EQ(s.total.rates[at(Label::kLifted)].low, expect.low);
  EXPECT_DOUBLE_EQ(s.total.rates[at(Label::kLifted)].high, expect.high);
  // Each label reads its own field.
  for (const Label l : kLabels) {
    std::size_t n = 0;
    for (const TrialRecord& r : trials) n += label_value(r, l) ? 1 : 0;
    EXPECT_EQ(s.total.rates[at(l)].successes, n) << to_string(l);
  }
}

TEST(TrialStats, SplitsByEffectorAndSource) {
  std::vector<TrialRecord> trials = testing::sample_run({"box"}, 1, 4);  // 3 sources x 2 effectors
  const TrialStats s = trial_stats(trials);
  EXPECT_EQ(s.groups.size(), 6u);
  for (const GroupStats& g : s.groups) EXPECT_EQ(g.labels.count, 2u);
  EXPECT_EQ(s.total.count, 12u);
}

}  // namespace
}  // namespace gk::host::dataset
