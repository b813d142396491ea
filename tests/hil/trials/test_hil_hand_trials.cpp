// Hand grasp trials in lockstep HIL: the real firmware's affordance execution on the Allegro plant, the
// grasp of the trial sources turned into a thumb-finger pinch (sim/trials/hand_grasp.hpp). Labels of a
// held box, a closing line that misses it and a start inside the table; the same seed gives the same
// record; no heap in any firmware tick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "host/dataset/trial_record.hpp"
#include "sim/session/tick_alloc_counter.hpp"
#include "sim/trials/grasp_trial.hpp"
#include "sim/trials/hand_grasp.hpp"
#include "tests/hil/trials/trial_fixtures.hpp"

namespace {

using gk::hal::ExploreOutcome;
using gk::hal::ExploreReason;
using gk::sim::trials::TrialOptions;
using gk::sim::trials::TrialRunner;
using gk::trialtest::box;
using gk::trialtest::top_down;

TrialOptions hand_options() {
  TrialOptions o = gk::trialtest::cell_options();
  o.effector = gk::host::dataset::Effector::kHand;
  return o;
}

std::uint8_t byte(ExploreOutcome o) {
  return static_cast<std::uint8_t>(o);
}
std::uint8_t byte(ExploreReason r) {
  return static_cast<std::uint8_t>(r);
}

TEST(HandGrasp, TargetsAreWhereTheClosingLineMeetsTheBox) {
  // The box's y faces are at y = +-0.0275; the grasp line runs along world y at z 0.075.
  gk::sim::SurfaceMesh s;
  const double hx = 0.04, hy = 0.0275, hz = 0.05;
  for (int i = 0; i < 8; ++i)
    s.vertices.emplace_back(0.5 + ((i & 1) ? hx : -hx), (i & 2) ? hy : -hy, 0.05 + ((i & 4) ? hz : -hz));
  s.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  const auto h = gk::sim::trials::hand_grasp_for(top_down().grasp, s);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->thumb_m.y(), -hy, 1e-9);
  EXPECT_NEAR(h->finger_m.y(), hy, 1e-9);
  EXPECT_NEAR(h->span_m, 2 * hy, 1e-9);
  EXPECT_TRUE(h->fits);
  // The start: above the grasp centre along -approach, palm x = approach (down), palm z = thumb -> finger.
  EXPECT_GT(h->start.translation().z(), 0.075 + 0.2);
  EXPECT_NEAR(h->start.linear().col(0).z(), -1.0, 1e-9);
  EXPECT_NEAR(h->start.linear().col(2).y(), 1.0, 1e-9);
  EXPECT_FALSE(gk::sim::trials::hand_grasp_for(top_down(0.62, 0.0).grasp, s).has_value())
      << "a closing line beside the box";
}

TEST(HilHandTrials, TopDownPinchOfALightBoxIsHeldThroughLiftAndShake) {
  TrialOptions o = hand_options();
  gk::sim::TickAllocationCounter guard;
  o.hooks = &guard;
  TrialRunner runner(o);
  gk::sim::trials::TrialObject b = box();
  b.config.mass_kg = 0.1;
  const auto r = runner.run(b, top_down(), 1);
  std::printf(
      "hand trial: outcome %d reason %d, lift %.3f m, slip %.4f m, shake %#x, %zu contacts, virtual %.2f s, "
      "%lld force evaluations\n",
      r.outcome, r.reason, r.lift_height_m, r.slip_m, r.shake_axes_held, r.contacts.size(), r.virtual_s,
      static_cast<long long>(r.force_evaluations));
  EXPECT_EQ(r.effector, gk::host::dataset::Effector::kHand);
  EXPECT_EQ(r.outcome, byte(ExploreOutcome::kHeld));
  EXPECT_TRUE(r.passed_filters);
  EXPECT_TRUE(r.force_stop);
  EXPECT_NEAR(r.opening_m, 0.055, 1e-6) << "the span between the targets";
  EXPECT_TRUE(r.lifted);
  EXPECT_TRUE(r.home_held);
  EXPECT_TRUE(r.shake_held) << "stages held: " << int(r.shake_axes_held);
  ASSERT_FALSE(r.contacts.empty());
  bool thumb = false;
  for (const auto& c : r.contacts) {
    EXPECT_EQ(c.link % 4, 3) << "fingertip contacts";
    thumb = thumb || c.link == 4 * 3 + 3;
  }
  EXPECT_TRUE(thumb) << "the thumb touches";
  EXPECT_TRUE(r.force_closure);
  EXPECT_GT(r.force_evaluations, 0);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(guard.ticks(), 1000u);
}

TEST(HilHandTrials, AClosingLineBesideTheBoxIsNotRun) {
  TrialRunner runner(hand_options());
  const auto r = runner.run(box(), top_down(0.62, 0.0), 1);  // the line along y passes 80 mm beside the box
  EXPECT_EQ(r.outcome, byte(ExploreOutcome::kRejected));
  EXPECT_EQ(r.reason, byte(ExploreReason::kNoFingerAssigned));
  EXPECT_FALSE(r.passed_filters);
  EXPECT_EQ(r.virtual_s, 0.0);
}

TEST(HilHandTrials, AStartInsideTheTableIsNotRun) {
  // Approach straight up from below the table: the start is 0.2 m under the grasp.
  auto g = top_down();
  g.grasp.linear().col(0) = Eigen::Vector3d::UnitX();
  g.grasp.linear().col(2) = Eigen::Vector3d::UnitZ();
  g.grasp.translation().z() = 0.02;
  TrialRunner runner(hand_options());
  const auto r = runner.run(box(), g, 1);
  EXPECT_EQ(r.outcome, byte(ExploreOutcome::kRejected));
  EXPECT_EQ(r.reason, byte(ExploreReason::kTargetUnreachable));
  EXPECT_FALSE(r.passed_filters);
  EXPECT_FALSE(r.force_stop);
}

TEST(HilHandTrials, SameSeedGivesTheSameRecord) {
  TrialRunner runner(hand_options());
  const auto a = runner.run(box(0.3), top_down(0.5, 0.01), 5);
  const auto b = runner.run(box(0.3), top_down(0.5, 0.01), 5);
  EXPECT_TRUE(gk::host::dataset::same_trial(a, b)) << gk::host::dataset::first_difference(a, b);
}

}  // namespace
