// Reconfiguration: the observer's state machine, and escapes from structural minima of the field
// (symmetric attractors: small reconfiguration; a pressed contact over a buried attractor: repeated small
// failures, then a large reconfiguration back home). Under the allocation guard.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>

#include "firmware/control/potential_field.hpp"
#include "firmware/control/reconfiguration.hpp"
#include "tests/unit/firmware/control/potential_field/guard_fixture.hpp"

namespace gk::fw {
namespace {

constexpr double kDt = 0.003;
constexpr DurationNs kPeriod = 3'000'000;

class ObserverTest : public pftest::Guarded {};

ReconfigurationInputs still() {
  ReconfigurationInputs in;
  in.tcp_speed_m_s = 0.0;
  in.mean_rcp_speed_m_s = 0.0;
  return in;
}

// Steps until the mode changes (or the budget ends); returns the seconds it took.
double run_until_change(ReconfigurationObserver& o, const ReconfigurationInputs& in, double budget_s) {
  const ReconfigurationMode start = o.mode();
  double t = 0.0;
  while (t < budget_s && o.mode() == start) {
    (void)o.step(kDt, in);
    t += kDt;
  }
  return t;
}

TEST_F(ObserverTest, StallStartsASmallReconfigurationThatEndsAfterItsDuration) {
  ReconfigurationConfig c;
  ReconfigurationObserver o(c);
  // Moving: never a stall.
  ReconfigurationInputs moving;
  moving.tcp_speed_m_s = 0.01;
  moving.mean_rcp_speed_m_s = 0.0;
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(o.step(kDt, moving), ReconfigurationEvent::kNone);
  EXPECT_EQ(o.mode(), ReconfigurationMode::kNone);
  // Still: after the filter decays (tau 50 ms) and stall_time (0.4 s).
  const double t = run_until_change(o, still(), 5.0);
  EXPECT_EQ(o.mode(), ReconfigurationMode::kSmall);
  EXPECT_GT(t, c.stall_time_s);
  EXPECT_LT(t, c.stall_time_s + 0.3);
  EXPECT_EQ(o.small_count(), 1u);
  const double d = run_until_change(o, still(), 5.0);
  EXPECT_EQ(o.mode(), ReconfigurationMode::kNone);
  EXPECT_NEAR(d, c.small_duration_s, 2 * kDt);
}

TEST_F(ObserverTest, RepeatedFailuresStartALargeOneAndProgressResetsThem) {
  ReconfigurationConfig c;
  c.max_small_failures = 2;
  ReconfigurationObserver o(c);
  ASSERT_GT(run_until_change(o, still(), 5.0), 0.0);  // first small
  ASSERT_EQ(o.mode(), ReconfigurationMode::kSmall);
  (void)run_until_change(o, still(), 5.0);  // ends
  // Settle time + stall time before the next trigger.
  const double t = run_until_change(o, still(), 5.0);
  EXPECT_GT(t, c.settle_time_s + c.stall_time_s - kDt);
  ASSERT_EQ(o.mode(), ReconfigurationMode::kSmall);  // second small (1 failure)
  EXPECT_EQ(o.consecutive_failures(), 1);
  (void)run_until_change(o, still(), 5.0);
  (void)run_until_change(o, still(), 5.0);
  ASSERT_EQ(o.mode(), ReconfigurationMode::kLarge);  // 2 failures -> large
  EXPECT_EQ(o.small_count(), 2u);
  EXPECT_EQ(o.large_count(), 1u);
  // A large one ends on large_done.
  ReconfigurationInputs done = still();
  done.large_done = true;
  EXPECT_EQ(o.step(kDt, done), ReconfigurationEvent::kLargeEnded);
  EXPECT_EQ(o.consecutive_failures(), 0);

  // Progress between two smalls: no failure.
  (void)run_until_change(o, still(), 5.0);  // small
  (void)run_until_change(o, still(), 5.0);  // ends
  ReconfigurationInputs progress = still();
  progress.progress = true;
  (void)o.step(kDt, progress);
  (void)run_until_change(o, still(), 5.0);
  EXPECT_EQ(o.mode(), ReconfigurationMode::kSmall);
  EXPECT_EQ(o.consecutive_failures(), 0);
}

TEST_F(ObserverTest, LargeEndsOnTimeoutAndDisabledNeverTriggers) {
  ReconfigurationConfig c;
  c.max_small_failures = 0;  // straight to large
  c.large_timeout_s = 1.0;
  ReconfigurationObserver o(c);
  (void)run_until_change(o, still(), 5.0);
  ASSERT_EQ(o.mode(), ReconfigurationMode::kLarge);
  const double t = run_until_change(o, still(), 5.0);
  EXPECT_NEAR(t, 1.0, 2 * kDt);
  ReconfigurationInputs off = still();
  off.enabled = false;
  for (int i = 0; i < 2000; ++i) (void)o.step(kDt, off);
  EXPECT_EQ(o.mode(), ReconfigurationMode::kNone);
  EXPECT_EQ(o.large_count(), 1u);
  ReconfigurationConfig bad;
  bad.stall_time_s = -1.0;
  EXPECT_EQ(o.configure(bad), Status::kInvalid);
}

class ReconfigurationFieldTest : public pftest::Guarded {
 protected:
  ReconfigurationFieldTest() : field(std::make_unique<PotentialField>()) {}
  Tick next() {
    Tick t;
    t.period_ns = kPeriod;
    t.index = index_++;
    t.now_ns = static_cast<TimeNs>(t.index) * kPeriod;
    return t;
  }
  std::unique_ptr<PotentialField> field;

 private:
  std::uint64_t index_ = 0;
};

PotentialFieldInputs inputs(const std::array<Vec3, kRcpCount>& x) {
  PotentialFieldInputs in;
  for (int k = 0; k < kRcpCount; ++k)
    in.rcp[static_cast<std::size_t>(k)].position_m = x[static_cast<std::size_t>(k)];
  return in;
}

TEST_F(ReconfigurationFieldTest, SymmetricAttractorsAreAStructuralMinimumThatASmallReconfigurationEscapes) {
  PotentialFieldConfig c;
  c.cube_half_edge_m = 0.0;
  c.contact_clear_radius_m = 0.0;
  c.fingertip_repulsion_charge = 0.0;  // a pure field minimum
  ASSERT_EQ(field->configure(c), Status::kOk);
  // Two equal attractors on the x axis; the index fingertip exactly between them feels no force. All the
  // other RCPs sit on the symmetry plane too, far away: nothing moves.
  ASSERT_EQ(field->add_source(Vec3(-0.05, 0.0, 0.2), 0.2, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.05, 0.0, 0.2), 0.2, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  std::array<Vec3, kRcpCount> x{};
  for (int k = 0; k < kRcpCount; ++k) x[static_cast<std::size_t>(k)] = Vec3(0.0, 3.0 + k, 3.0);
  x[0] = Vec3(0.0, 0.0, 0.2);
  const Vec3 start = x[0];

  bool saw_small = false, saw_inverted_push = false;
  double t = 0.0, t_small = -1.0;
  for (int i = 0; i < 4000 && field->attractor_count() == 2; ++i, t += kDt) {
    const PotentialFieldOutputs out = field->step(next(), inputs(x));
    if (out.mode == FieldMode::kSmallReconfiguration) {
      if (!saw_small) t_small = t;
      saw_small = true;
      EXPECT_TRUE(field->attractors_inverted());
      EXPECT_GT(field->source(0).weight, 0.0);  // attractors repel for the duration
      saw_inverted_push = saw_inverted_push || out.velocity_m_s[0].norm() > 0.0;
    }
    if (!saw_small) {
      EXPECT_EQ(out.velocity_m_s[0].norm(), 0.0) << "stuck before the reconfiguration";
    }
    for (int k = 0; k < kRcpCount; ++k)
      x[static_cast<std::size_t>(k)] += out.velocity_m_s[static_cast<std::size_t>(k)] * kDt;
  }
  EXPECT_TRUE(saw_small);
  EXPECT_TRUE(saw_inverted_push);
  EXPECT_GT(t_small, 0.4);  // only after the stall time
  EXPECT_EQ(field->attractor_count(), 1u) << "escaped to one attractor and consumed it";
  EXPECT_GT((x[0] - start).norm(), 0.03);
  EXPECT_GE(field->observer().small_count(), 1u);
  EXPECT_LT(field->source(0).weight, 0.0);  // restored
}

TEST_F(ReconfigurationFieldTest, RepeatedFailedSmallReconfigurationsEndInALargeOneBackHome) {
  PotentialFieldConfig c;
  c.cube_half_edge_m = 0.0;
  c.contact_clear_radius_m = 0.0;
  c.min_contact_spacing_m = 0.5;  // no new contacts: a small reconfiguration cannot make progress
  c.fingertip_repulsion_charge = 0.0;
  c.reconfiguration.max_small_failures = 2;
  ASSERT_EQ(field->configure(c), Status::kOk);
  // A table z = 0 and an attractor buried under it: pressed straight down, the fingertip cannot move.
  ASSERT_EQ(field->add_source(Vec3(0.0, 0.0, -0.05), 0.5, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  std::array<Vec3, kRcpCount> x{};
  for (int k = 0; k < kRcpCount; ++k) x[static_cast<std::size_t>(k)] = Vec3(0.0, 3.0 + k, 3.0);
  x[0] = Vec3(0.0, 0.0, 0.05);
  const Vec3 home = x[0];
  const double r = 0.014;
  bool large = false, reached_home = false, touched = false;
  for (int i = 0; i < 8000; ++i) {
    PotentialFieldInputs in = inputs(x);
    if (x[0].z() <= r + 1e-6) {
      in.rcp[0].contact = true;
      in.rcp[0].contact_point_m = Vec3(x[0].x(), x[0].y(), 0.0);
      in.rcp[0].contact_normal = Vec3::UnitZ();
      touched = true;
    }
    const PotentialFieldOutputs out = field->step(next(), in);
    if (out.mode == FieldMode::kLargeReconfiguration) large = true;
    if (out.event == ReconfigurationEvent::kLargeEnded)
      reached_home = (x[0] - home).norm() < c.large_tolerance_m;
    for (int k = 0; k < kRcpCount; ++k)
      x[static_cast<std::size_t>(k)] += out.velocity_m_s[static_cast<std::size_t>(k)] * kDt;
    if (x[0].z() < r) x[0].z() = r;
    if (large && field->mode() == FieldMode::kExplore) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_TRUE(large);
  EXPECT_TRUE(reached_home);
  EXPECT_GE(field->observer().small_count(), 2u);
  EXPECT_EQ(field->observer().large_count(), 1u);
  EXPECT_EQ(field->mode(), FieldMode::kExplore);  // the large one ended when home was reached
  EXPECT_EQ(field->attractor_count(), 1u);
}

// Positions that only jitter (a real hand's encoder noise, 0.2 mm per step) read as fast per step and
// never stall; over a speed window the displacement is what counts, and the stall is seen.
TEST_F(ReconfigurationFieldTest, SpeedWindowSeesAStallThroughJitter) {
  for (const double window : {0.0, 0.25}) {
    PotentialFieldConfig c;
    c.fingertip_repulsion_charge = 0.0;
    c.speed_window_s = window;
    ASSERT_EQ(field->configure(c), Status::kOk);
    ASSERT_EQ(field->add_source(Vec3(-0.05, 0.0, 0.2), 0.2, SourceKind::kUserAttractor), Status::kOk);
    ASSERT_EQ(field->add_source(Vec3(0.05, 0.0, 0.2), 0.2, SourceKind::kUserAttractor), Status::kOk);
    ASSERT_EQ(field->start(), Status::kOk);
    std::array<Vec3, kRcpCount> x{};
    for (int k = 0; k < kRcpCount; ++k) x[static_cast<std::size_t>(k)] = Vec3(0.0, 3.0 + k, 3.0);
    x[0] = Vec3(0.0, 0.0, 0.2);
    bool small = false;
    for (int i = 0; i < 1000 && !small; ++i) {
      std::array<Vec3, kRcpCount> jittered = x;
      const double j = (i % 2 == 0) ? 2e-4 : -2e-4;
      for (Vec3& p : jittered) p += Vec3(0.0, j, j);
      small = field->step(next(), inputs(jittered)).mode == FieldMode::kSmallReconfiguration;
    }
    EXPECT_EQ(small, window > 0.0) << "window " << window;
  }
  PotentialFieldConfig bad;
  bad.speed_window_s = -1.0;
  EXPECT_EQ(field->configure(bad), Status::kInvalid);
}

}  // namespace
}  // namespace gk::fw
