// One grasp trial in lockstep HIL: the real firmware, the emulated devices and the Simbody plant, started
// at the pre-grasp. Labels of a held box, a missed grasp and a slippery object; the same seed gives the
// same record; no heap in any firmware tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "sim/session/tick_alloc_counter.hpp"
#include "sim/trials/grasp_trial.hpp"
#include "sim/trials/trial_set.hpp"
#include "tests/hil/trials/trial_fixtures.hpp"

namespace {

using gk::sim::trials::TrialGrasp;
using gk::sim::trials::TrialObject;
using gk::sim::trials::TrialOptions;
using gk::sim::trials::TrialRunner;
using gk::trialtest::box;
using gk::trialtest::cell_options;
using gk::trialtest::top_down;

TEST(HilTrials, TopDownBoxGraspIsHeldThroughLiftHomeAndShake) {
  TrialOptions o = cell_options();
  gk::sim::TickAllocationCounter guard;
  o.hooks = &guard;
  TrialRunner runner(o);
  const auto r = runner.run(box(), top_down(), 1);
  EXPECT_EQ(r.outcome, static_cast<std::uint8_t>(gk::hal::GraspOutcome::kStable));
  EXPECT_TRUE(r.force_stop);
  EXPECT_NEAR(r.stop_opening_m, 0.055, 0.004);
  EXPECT_TRUE(r.lifted);
  EXPECT_GT(r.lift_height_m, 0.08);
  EXPECT_TRUE(r.home_held);
  EXPECT_TRUE(r.shake_held) << "stages held: " << int(r.shake_axes_held);
  EXPECT_LT(r.slip_m, 0.01);
  ASSERT_FALSE(r.contacts.empty());
  EXPECT_TRUE(r.force_closure);
  EXPECT_GT(r.eps_l1, 0.0);
  EXPECT_GT(r.vol_l1, 0.0);
  // Both jaws touch; contact normals are the box's side faces (+-y of the object frame).
  int jaw[2] = {0, 0};
  for (const auto& c : r.contacts) {
    ASSERT_TRUE(c.link == 0 || c.link == 1);
    ++jaw[c.link];
    EXPECT_NEAR(std::abs(c.normal[1]), 1.0, 0.05);
  }
  EXPECT_GT(jaw[0], 0);
  EXPECT_GT(jaw[1], 0);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(guard.ticks(), 1000u);
  std::printf("trial: virtual %.3f s\n", r.virtual_s);
}

// A planner's opening (object width + clearance, well below the stroke) is set by the pre-grasp step after
// the bring-up's reference run, not refused while that run is still opening the jaws.
TEST(HilTrials, APartOpeningIsSetAfterTheReferenceRun) {
  TrialRunner runner(cell_options());
  TrialGrasp g = top_down();
  g.opening_m = 0.058;
  const auto r = runner.run(box(), g, 1);
  EXPECT_DOUBLE_EQ(r.opening_m, 0.058);
  EXPECT_EQ(r.outcome, static_cast<std::uint8_t>(gk::hal::GraspOutcome::kStable))
      << "reason " << int(r.reason);
  EXPECT_TRUE(r.home_held);
}

TEST(HilTrials, ALooseGripHoldsStillButNotThroughTheShake) {
  // Object mu 0.2 against the pads' 0.5 (0.29 combined), 0.7 kg, 15 N per jaw: 8.6 N of friction carries
  // the 6.9 N weight at rest, not 0.7 kg x (g + 5 m/s^2) = 10.4 N.
  TrialObject o = box(0.2);
  o.config.mass_kg = 0.7;
  TrialGrasp g = top_down();
  g.force_n = 15.0;
  TrialRunner runner(cell_options());
  const auto r = runner.run(o, g, 1);
  EXPECT_TRUE(r.force_stop);
  EXPECT_TRUE(r.lifted);
  EXPECT_TRUE(r.home_held);
  EXPECT_FALSE(r.shake_held) << "stages held: " << int(r.shake_axes_held);
  EXPECT_NE(r.shake_axes_held, 0x3f);
  EXPECT_GT(r.slip_m, 0.01);
}

TEST(HilTrials, ATrialOverItsCostCapIsCutWithoutLabels) {
  TrialOptions o = cell_options();
  o.max_realizations = 2000;  // a held trial needs about 40000 force evaluations
  TrialRunner runner(o);
  const auto r = runner.run(box(), top_down(), 1);
  EXPECT_EQ(r.outcome, static_cast<std::uint8_t>(gk::hal::GraspOutcome::kNone));
  EXPECT_FALSE(r.home_held);
  EXPECT_FALSE(r.shake_held);
  EXPECT_LT(r.virtual_s, 2.0);
}

TEST(HilTrials, GraspBesideTheBoxClosesEmpty) {
  TrialRunner runner(cell_options());
  const auto r = runner.run(box(), top_down(0.5, 0.12), 1);
  EXPECT_EQ(r.outcome, static_cast<std::uint8_t>(gk::hal::GraspOutcome::kEmpty));
  EXPECT_FALSE(r.force_stop);
  EXPECT_FALSE(r.lifted);
  EXPECT_FALSE(r.home_held);
  EXPECT_FALSE(r.shake_held);
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_FALSE(r.force_closure);
}

TEST(HilTrials, UnreachableGraspIsRejectedWithoutARun) {
  TrialRunner runner(cell_options());
  const auto r = runner.run(box(), top_down(2.5, 0.0), 1);
  EXPECT_EQ(r.outcome, static_cast<std::uint8_t>(gk::hal::GraspOutcome::kRejected));
  EXPECT_EQ(r.reason, static_cast<std::uint8_t>(gk::hal::GraspReason::kJointLimits));
  EXPECT_EQ(r.virtual_s, 0.0);
}

TEST(HilTrials, SameSeedGivesTheSameLabels) {
  TrialRunner runner(cell_options());
  const auto a = runner.run(box(0.3), top_down(0.5, 0.01), 5);
  const auto b = runner.run(box(0.3), top_down(0.5, 0.01), 5);
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.lift_height_m, b.lift_height_m);
  EXPECT_EQ(a.slip_m, b.slip_m);
  EXPECT_EQ(a.shake_axes_held, b.shake_axes_held);
  EXPECT_EQ(a.eps_l1, b.eps_l1);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t i = 0; i < a.contacts.size(); ++i) EXPECT_EQ(a.contacts[i].force_n, b.contacts[i].force_n);
}

}  // namespace

namespace {

gk::sim::trials::TrialSetSpec random_set(std::size_t shard_index, std::size_t shard_count) {
  gk::sim::trials::TrialSetSpec s;
  s.objects = {box()};
  s.source = gk::host::dataset::HypothesisSource::kRandom;
  s.trials_per_object = 6;
  s.seed = 11;
  s.shard_index = shard_index;
  s.shard_count = shard_count;
  return s;
}

TEST(HilTrialSet, ShardsPartitionTheSetAndTheirUnionIsTheFullRun) {
  gk::sim::trials::TrialSet full(random_set(0, 1), cell_options());
  ASSERT_EQ(full.planned().size(), 6u);
  std::vector<gk::host::dataset::TrialRecord> serial;
  for (const auto& t : full.planned()) serial.push_back(full.run(t));

  std::vector<gk::host::dataset::TrialRecord> sharded;
  for (std::size_t i = 0; i < 2; ++i) {
    gk::sim::trials::TrialSet shard(random_set(i, 2), cell_options());
    EXPECT_EQ(shard.total(), 6u);
    EXPECT_EQ(shard.planned().size(), 3u);
    for (const auto& t : shard.planned()) sharded.push_back(shard.run(t));
  }
  std::sort(sharded.begin(), sharded.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  ASSERT_EQ(sharded.size(), serial.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(serial[i].index, i);
    EXPECT_TRUE(gk::host::dataset::same_trial(serial[i], sharded[i])) << "trial " << i;
  }
}

TEST(HilTrialSet, RandomGraspLabelsAreConsistent) {
  // Most random grasps on the box miss or collide; whatever happens, the labels follow the trial's order.
  gk::sim::trials::TrialSet set(random_set(0, 1), cell_options());
  int failed = 0;
  for (const auto& t : set.planned()) {
    const auto r = set.run(t);
    SCOPED_TRACE(t.index);
    EXPECT_TRUE(!r.lifted || r.force_stop);
    EXPECT_TRUE(!r.home_held || r.lifted);
    EXPECT_TRUE(!r.shake_held || r.home_held);
    EXPECT_TRUE(r.force_stop || (r.contacts.empty() && !r.force_closure));
    EXPECT_TRUE(!r.force_closure || r.eps_l1 > 0.0);
    EXPECT_EQ(r.source, gk::host::dataset::HypothesisSource::kRandom);
    EXPECT_EQ(r.key, t.key);
    failed += r.home_held ? 0 : 1;
  }
  EXPECT_GT(failed, 0);
}

}  // namespace
