// Dynamic potential field: gradient, descent, contacts (repulsor, tangential motion, clearing, cubic
// charges), consumption, host attractors, the exploration box, capacity overflow. Every body runs under
// the allocation guard.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>

#include "firmware/control/potential_field.hpp"
#include "tests/unit/firmware/control/potential_field/guard_fixture.hpp"

namespace gk::fw {
namespace {

constexpr DurationNs kPeriod = 3'000'000;  // 333 Hz hand rate group

// RCPs not under test sit far away (they feel nothing and touch nothing).
std::array<Vec3, kRcpCount> parked() {
  std::array<Vec3, kRcpCount> x{};
  for (int k = 0; k < kRcpCount; ++k) x[static_cast<std::size_t>(k)] = Vec3(5.0 + k, 5.0, 5.0);
  return x;
}

PotentialFieldInputs inputs(const std::array<Vec3, kRcpCount>& x) {
  PotentialFieldInputs in;
  for (int k = 0; k < kRcpCount; ++k)
    in.rcp[static_cast<std::size_t>(k)].position_m = x[static_cast<std::size_t>(k)];
  return in;
}

class PotentialFieldTest : public pftest::Guarded {
 protected:
  PotentialFieldTest() : field(std::make_unique<PotentialField>()) {}

  // The mechanics config: no isolation cubes, clearing or reconfiguration unless a test turns them on;
  // one gain for every RCP.
  static PotentialFieldConfig plain() {
    PotentialFieldConfig c;
    c.cube_half_edge_m = 0.0;
    c.contact_clear_radius_m = 0.0;
    c.reconfiguration.stall_time_s = 1e9;
    c.gain.fill(1e-3);
    c.fingertip_repulsion_charge = 0.0;
    return c;
  }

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

TEST_F(PotentialFieldTest, GradientMatchesFiniteDifferences) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  pftest::Lcg rng;
  for (int i = 0; i < 40; ++i) {
    const Vec3 p(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    const SourceKind kind = i % 3 == 0 ? SourceKind::kUserRepulsor : SourceKind::kUserAttractor;
    ASSERT_EQ(field->add_source(p, rng.uniform(0.001, 0.01), kind), Status::kOk);
  }
  const double h = 1e-6;
  for (int t = 0; t < 20; ++t) {
    const Vec3 x(rng.uniform(-0.12, 0.12), rng.uniform(-0.12, 0.12), rng.uniform(-0.12, 0.12));
    const Vec3 g = field->gradient(x);
    Vec3 fd;
    for (int a = 0; a < 3; ++a) {
      Vec3 e = Vec3::Zero();
      e(a) = h;
      fd(a) = (field->potential(x + e) - field->potential(x - e)) / (2 * h);
    }
    EXPECT_LT((g - fd).norm(), 1e-5 * (1.0 + g.norm())) << "at sample " << t;
    // The float block loop used by step() agrees with the double reference.
    const Vec3 d = field->descent_fast(x);
    EXPECT_LT((d + g).norm(), 2e-4 * (1.0 + g.norm())) << "at sample " << t;
  }
}

TEST_F(PotentialFieldTest, SignConventionAttractorIsAWellRepulsorAHill) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3::Zero(), 1.0, SourceKind::kUserAttractor), Status::kOk);
  EXPECT_LT(field->potential(Vec3::Zero()), field->potential(Vec3(0.05, 0, 0)));
  EXPECT_EQ(field->source(0).weight, -1.0);
  EXPECT_GT(field->descent_fast(Vec3(0.05, 0, 0)).dot(-Vec3::UnitX()), 0.0);  // towards the attractor
  field->clear();
  ASSERT_EQ(field->add_source(Vec3::Zero(), 1.0, SourceKind::kUserRepulsor), Status::kOk);
  EXPECT_GT(field->potential(Vec3::Zero()), field->potential(Vec3(0.05, 0, 0)));
  EXPECT_GT(field->descent_fast(Vec3(0.05, 0, 0)).x(), 0.0);  // away from the repulsor
}

TEST_F(PotentialFieldTest, RcpDescendsToAttractorAndConsumesIt) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  const Vec3 target(0.02, -0.01, 0.03);
  ASSERT_EQ(field->add_source(target, 0.5, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[0] = Vec3(0.12, 0.05, 0.1);
  double last = (x[0] - target).norm();
  int steps = 0;
  for (; steps < 4000 && field->attractor_count() > 0; ++steps) {
    const PotentialFieldOutputs out = field->step(next(), inputs(x));
    ASSERT_TRUE(out.mode == FieldMode::kExplore || field->attractor_count() == 0) << to_string(out.mode);
    EXPECT_LE(out.velocity_m_s[0].norm(), field->config().max_speed_m_s[0] + 1e-12);
    x[0] += out.velocity_m_s[0] * 0.003;
    const double d = (x[0] - target).norm();
    EXPECT_LE(d, last + 1e-9) << "distance grew at step " << steps;
    last = d;
  }
  EXPECT_EQ(field->attractor_count(), 0u);
  EXPECT_EQ(field->counters().attractors_consumed.value(), 1u);
  EXPECT_LE(last, field->config().consume_radius_m + 0.05 * 0.003);
  // Nothing left to explore: the field stops the RCPs.
  const PotentialFieldOutputs out = field->step(next(), inputs(x));
  EXPECT_EQ(out.mode, FieldMode::kExhausted);
  EXPECT_EQ(out.velocity_m_s[0].norm(), 0.0);
}

TEST_F(PotentialFieldTest, TcpFollowsTheFieldButNeverConsumes) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  const Vec3 target(0.0, 0.0, 0.2);
  ASSERT_EQ(field->add_source(target, 0.5, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[kRcpTcp] = Vec3(0.05, 0.0, 0.3);
  for (int i = 0; i < 6000; ++i) {
    const PotentialFieldOutputs out = field->step(next(), inputs(x));
    x[kRcpTcp] += out.velocity_m_s[kRcpTcp] * 0.003;
    EXPECT_LE(out.velocity_m_s[kRcpTcp].norm(), field->config().max_speed_m_s[kRcpTcp] + 1e-12);
  }
  EXPECT_LT((x[kRcpTcp] - target).norm(), 0.001);
  EXPECT_EQ(field->attractor_count(), 1u);
}

TEST_F(PotentialFieldTest, ContactInsertsRepulsorAndMotionBecomesTangential) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  // An attractor below the plane z = 0, ahead in +x: the RCP is pulled into and along the plane.
  ASSERT_EQ(field->add_source(Vec3(0.04, 0.0, -0.03), 0.05, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[0] = Vec3(0.0, 0.0, 0.014);  // fingertip centre, radius 14 mm above the plane

  // Free: the velocity points into the plane.
  PotentialFieldOutputs free = field->step(next(), inputs(x));
  EXPECT_LT(free.velocity_m_s[0].z(), 0.0);
  EXPECT_EQ(field->repulsor_count(), 0u);

  PotentialFieldInputs in = inputs(x);
  in.rcp[0].contact = true;
  in.rcp[0].contact_point_m = Vec3(0.0, 0.0, 0.0);
  in.rcp[0].contact_normal = Vec3::UnitZ();
  const PotentialFieldOutputs touch = field->step(next(), in);
  EXPECT_EQ(touch.contacts_inserted, 1);
  EXPECT_EQ(field->repulsor_count(), 1u);
  EXPECT_EQ(field->contact_count(), 1u);
  EXPECT_EQ(field->source(field->attractor_count()).kind, SourceKind::kContactRepulsor);
  EXPECT_GT(field->source(field->attractor_count()).weight, 0.0);
  EXPECT_GE(touch.velocity_m_s[0].z(), -1e-12);  // no motion into the surface
  EXPECT_GT(touch.velocity_m_s[0].x(), 1e-4);    // slides towards the attractor
  EXPECT_NEAR(touch.velocity_m_s[0].y(), 0.0, 1e-9);

  // A second contact within min_contact_spacing merges.
  in.rcp[0].contact_point_m = Vec3(0.001, 0.0, 0.0);
  const PotentialFieldOutputs again = field->step(next(), in);
  EXPECT_EQ(again.contacts_inserted, 0);
  EXPECT_EQ(field->contact_count(), 1u);
  EXPECT_EQ(field->counters().contacts_merged.value(), 1u);
  // Farther away: a new contact.
  in.rcp[0].contact_point_m = Vec3(0.01, 0.0, 0.0);
  EXPECT_EQ(field->step(next(), in).contacts_inserted, 1);
  EXPECT_EQ(field->contact_count(), 2u);
}

TEST_F(PotentialFieldTest, ContactFromTcpIsTangentialButNotInserted) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.04, 0.0, -0.03), 0.05, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[kRcpTcp] = Vec3(0.0, 0.0, 0.04);
  PotentialFieldInputs in = inputs(x);
  in.rcp[kRcpTcp].contact = true;
  in.rcp[kRcpTcp].contact_point_m = Vec3::Zero();
  in.rcp[kRcpTcp].contact_normal = Vec3::UnitZ();
  const PotentialFieldOutputs out = field->step(next(), in);
  EXPECT_EQ(field->contact_count(), 0u);
  EXPECT_GE(out.velocity_m_s[kRcpTcp].z(), -1e-12);
}

TEST_F(PotentialFieldTest, TcpFollowsTheFingertipsMeanAndNeverPressesATouchingTip) {
  PotentialFieldConfig c = plain();
  c.gain[kRcpTcp] = 0.0;  // only the follow term moves the TCP
  c.tcp_follow = 1.0;
  ASSERT_EQ(field->configure(c), Status::kOk);
  // The attractor pulls fingertip 0 along +x and down; the other tips are parked far away (no pull).
  ASSERT_EQ(field->add_source(Vec3(0.05, 0.0, -0.02), 0.05, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[0] = Vec3(0.0, 0.0, 0.014);
  x[kRcpTcp] = Vec3(0.0, 0.0, 0.15);
  const PotentialFieldOutputs free = field->step(next(), inputs(x));
  // Mean of the four tips: tip 0's velocity / 4 (the parked ones feel almost nothing).
  EXPECT_LT((free.velocity_m_s[kRcpTcp] - free.velocity_m_s[0] / 4.0).norm(),
            1e-3 * free.velocity_m_s[0].norm());
  EXPECT_LT(free.velocity_m_s[kRcpTcp].z(), 0.0);
  // Tip 0 touches a plane (normal +z): neither it nor the TCP moves into the plane, both still slide in +x.
  PotentialFieldInputs in = inputs(x);
  in.rcp[0].contact = true;
  in.rcp[0].contact_point_m = Vec3::Zero();
  in.rcp[0].contact_normal = Vec3::UnitZ();
  const PotentialFieldOutputs touch = field->step(next(), in);
  EXPECT_GE(touch.velocity_m_s[0].z(), -1e-12);
  EXPECT_GE(touch.velocity_m_s[kRcpTcp].z(), -1e-12);
  EXPECT_GT(touch.velocity_m_s[kRcpTcp].x(), 1e-5);
  // tcp_tangential_to_tips off: the TCP may move into the touching tip's surface (the finger flexes).
  c.tcp_tangential_to_tips = false;
  c.gain[kRcpTcp] = 1e-3;  // the TCP's own pull is down into the plane
  ASSERT_EQ(field->configure(c), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.05, 0.0, -0.02), 0.05, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  (void)field->step(next(), inputs(x));
  const PotentialFieldOutputs flex = field->step(next(), in);
  EXPECT_GE(flex.velocity_m_s[0].z(), -1e-12);     // the tip itself stays tangential
  EXPECT_LT(flex.velocity_m_s[kRcpTcp].z(), 0.0);  // the TCP still descends
  // Off (the default): the TCP's velocity does not depend on the tips.
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  EXPECT_EQ(field->config().tcp_follow, 0.0);
}

TEST_F(PotentialFieldTest, FloorsStopTheTcpAndTheFingertipsAboveTheTable) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  // An attractor on the "table" (z = 0) right below both RCPs.
  ASSERT_EQ(field->add_source(Vec3(0.0, 0.0, 0.0), 0.5, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  field->set_floors(0.12, 0.02);
  auto x = parked();
  x[0] = Vec3(0.0, 0.0, 0.08);
  x[kRcpTcp] = Vec3(0.001, 0.0, 0.2);
  double lowest_tip = 1.0, lowest_tcp = 1.0;
  for (int i = 0; i < 4000; ++i) {
    const PotentialFieldOutputs out = field->step(next(), inputs(x));
    for (int k : {0, kRcpTcp})
      x[static_cast<std::size_t>(k)] += out.velocity_m_s[static_cast<std::size_t>(k)] * 0.003;
    lowest_tip = std::fmin(lowest_tip, x[0].z());
    lowest_tcp = std::fmin(lowest_tcp, x[kRcpTcp].z());
  }
  EXPECT_GE(lowest_tip, 0.02 - 1e-6);
  EXPECT_GE(lowest_tcp, 0.12 - 1e-6);
  EXPECT_LT(x[0].z(), 0.021);  // it did go down to the floor
  EXPECT_LT(x[kRcpTcp].z(), 0.121);
  // Below a floor (started there): pushed back up.
  x[0].z() = 0.01;
  EXPECT_GT(field->step(next(), inputs(x)).velocity_m_s[0].z(), 0.0);
  // clear() removes the floors: the tip goes on down.
  field->clear();
  ASSERT_EQ(field->add_source(Vec3(0.0, 0.0, 0.0), 0.5, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  x[0].z() = 0.02;
  EXPECT_LT(field->step(next(), inputs(x)).velocity_m_s[0].z(), 0.0);
}

TEST_F(PotentialFieldTest, AttractorReachedWithoutContactIsDeletedWithContactItStays) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  const Vec3 a(0.0, 0.0, 0.0);
  ASSERT_EQ(field->add_source(a, 0.01, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.2, 0, 0), 0.01, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[1] = a + Vec3(0.005, 0.0, 0.0);  // inside consume_radius (12 mm)
  PotentialFieldInputs in = inputs(x);
  in.rcp[1].contact = true;  // touching something there: the attractor is not "empty space"
  in.rcp[1].contact_point_m = a + Vec3(0.005, 0.0, -0.014);
  in.rcp[1].contact_normal = Vec3::UnitZ();
  (void)field->step(next(), in);
  EXPECT_EQ(field->attractor_count(), 2u);
  // Lifted off (no contact): reached and empty, deleted. The far one stays.
  in.rcp[1].contact = false;
  const PotentialFieldOutputs out = field->step(next(), in);
  EXPECT_EQ(out.attractors_consumed, 1);
  ASSERT_EQ(field->attractor_count(), 1u);
  EXPECT_NEAR(field->source(0).position_m.x(), 0.2, 1e-6);
}

TEST_F(PotentialFieldTest, NewContactClearsAttractorsAroundIt) {
  PotentialFieldConfig c = plain();
  c.contact_clear_radius_m = 0.01;
  c.contact_clear_depth_m = 0.0;  // the ball only
  ASSERT_EQ(field->configure(c), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.0, 0.0, -0.005), 0.01, SourceKind::kGridAttractor), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.0, 0.0, -0.03), 0.01, SourceKind::kGridAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[2] = Vec3(0.0, 0.0, 0.014);
  PotentialFieldInputs in = inputs(x);
  in.rcp[2].contact = true;
  in.rcp[2].contact_point_m = Vec3::Zero();
  in.rcp[2].contact_normal = Vec3::UnitZ();
  (void)field->step(next(), in);
  EXPECT_EQ(field->attractor_count(), 1u);
  EXPECT_EQ(field->counters().attractors_cleared.value(), 1u);
  EXPECT_NEAR(field->source(0).position_m.z(), -0.03, 1e-6);
}

TEST_F(PotentialFieldTest, NewContactClearsTheColumnUnderItInsideTheObject) {
  PotentialFieldConfig c = plain();
  c.contact_clear_radius_m = 0.01;
  c.contact_clear_depth_m = 0.04;
  ASSERT_EQ(field->configure(c), Status::kOk);
  // Contact at the origin, object below (normal +z).
  const std::array<Vec3, 6> pts{Vec3(0.0, 0.0, -0.03),     // in the column: cleared
                                Vec3(0.005, 0.0, -0.039),  // in the column: cleared
                                Vec3(0.0, 0.0, -0.05),     // below the column: kept
                                Vec3(0.02, 0.0, -0.03),    // beside it: kept
                                Vec3(0.0, 0.0, 0.03),      // outside the object, above: kept
                                Vec3(0.0, 0.008, 0.002)};  // in the ball: cleared
  for (const Vec3& p : pts) ASSERT_EQ(field->add_source(p, 0.01, SourceKind::kGridAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[0] = Vec3(0.0, 0.0, 0.014);
  PotentialFieldInputs in = inputs(x);
  in.rcp[0].contact = true;
  in.rcp[0].contact_point_m = Vec3::Zero();
  in.rcp[0].contact_normal = Vec3::UnitZ();
  const PotentialFieldOutputs out = field->step(next(), in);
  EXPECT_EQ(out.attractors_consumed, 3);
  ASSERT_EQ(field->attractor_count(), 3u);
  for (std::size_t i = 0; i < field->attractor_count(); ++i) {
    const Vec3 p = field->source(i).position_m;
    const bool kept = (p - pts[2]).norm() < 1e-6 || (p - pts[3]).norm() < 1e-6 || (p - pts[4]).norm() < 1e-6;
    EXPECT_TRUE(kept) << p.transpose();
  }
}

TEST_F(PotentialFieldTest, FingertipsRepelEachOther) {
  PotentialFieldConfig c = plain();
  c.fingertip_repulsion_charge = 0.002;
  ASSERT_EQ(field->configure(c), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.0, 0.0, -1.0), 1e-6, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[0] = Vec3(0.0, 0.01, 0.0);
  x[1] = Vec3(0.0, -0.01, 0.0);
  const PotentialFieldOutputs out = field->step(next(), inputs(x));
  EXPECT_GT(out.velocity_m_s[0].y(), 1e-4);
  EXPECT_LT(out.velocity_m_s[1].y(), -1e-4);
  EXPECT_NEAR(out.velocity_m_s[0].y(), -out.velocity_m_s[1].y(), 1e-6);  // (the parked tips push a little)
  EXPECT_EQ(out.velocity_m_s[kRcpTcp].norm() < 1e-6, true);              // the TCP takes no part
}

TEST_F(PotentialFieldTest, IsolatedContactGetsEightCubicCharges) {
  PotentialFieldConfig c = plain();
  c.cube_half_edge_m = 0.02;
  c.isolation_radius_m = 0.03;
  ASSERT_EQ(field->configure(c), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.5, 0.5, 0.5), 0.01, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  const Vec3 p(0.1, -0.05, 0.2);
  x[0] = p + Vec3(0, 0, 0.014);
  PotentialFieldInputs in = inputs(x);
  in.rcp[0].contact = true;
  in.rcp[0].contact_point_m = p;
  in.rcp[0].contact_normal = Vec3::UnitZ();
  const PotentialFieldOutputs out = field->step(next(), in);
  EXPECT_EQ(out.cubic_sets, 1);
  ASSERT_EQ(field->attractor_count(), 9u);
  int corners = 0;
  for (std::size_t i = 0; i < field->attractor_count(); ++i) {
    const SourceView s = field->source(i);
    if (s.kind != SourceKind::kCubicAttractor) continue;
    const Vec3 d = s.position_m - p;
    EXPECT_NEAR(std::abs(d.x()), 0.02, 1e-6);
    EXPECT_NEAR(std::abs(d.y()), 0.02, 1e-6);
    EXPECT_NEAR(std::abs(d.z()), 0.02, 1e-6);
    EXPECT_LT(s.weight, 0.0);
    ++corners;
  }
  EXPECT_EQ(corners, 8);
  // A neighbour within the isolation radius is not isolated: no second cube.
  in.rcp[0].contact_point_m = p + Vec3(0.01, 0.0, 0.0);
  EXPECT_EQ(field->step(next(), in).cubic_sets, 0);
  // A contact far from every other one is.
  in.rcp[0].contact_point_m = p + Vec3(0.2, 0.0, 0.0);
  EXPECT_EQ(field->step(next(), in).cubic_sets, 1);
  EXPECT_EQ(field->counters().cubic_sets.value(), 2u);
}

TEST_F(PotentialFieldTest, HostAttractorsReplaceThePreviousOnes) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3(0.3, 0, 0), 0.01, SourceKind::kGridAttractor), Status::kOk);
  const std::array<Vec3, 3> first{Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), Vec3(0, 0, 0.1)};
  ASSERT_EQ(field->set_host_attractors(first.data(), first.size()), Status::kOk);
  EXPECT_EQ(field->attractor_count(), 4u);
  const std::array<Vec3, 3> second{Vec3(0.2, 0, 0), Vec3(NAN, 0, 0), Vec3(9.0, 0, 0)};  // 2 bad
  ASSERT_EQ(field->set_host_attractors(second.data(), second.size()), Status::kOk);
  EXPECT_EQ(field->attractor_count(), 2u);
  EXPECT_EQ(field->counters().host_attractors_rejected.value(), 2u);
  int host = 0;
  for (std::size_t i = 0; i < field->attractor_count(); ++i) {
    if (field->source(i).kind == SourceKind::kHostAttractor) {
      ++host;
      EXPECT_NEAR(field->source(i).position_m.x(), 0.2, 1e-6);
      EXPECT_NEAR(field->source(i).weight, -field->config().host_charge, 1e-9);
    }
  }
  EXPECT_EQ(host, 1);
  EXPECT_EQ(field->set_host_attractors(nullptr, 3), Status::kInvalid);
}

TEST_F(PotentialFieldTest, HostAttractorsRestartAnExhaustedField) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  EXPECT_EQ(field->step(next(), inputs(x)).mode, FieldMode::kExhausted);
  const Vec3 p(0.1, 0.0, 0.1);
  ASSERT_EQ(field->set_host_attractors(&p, 1), Status::kOk);
  x[0] = Vec3(0.1, 0.0, 0.2);
  const PotentialFieldOutputs out = field->step(next(), inputs(x));
  EXPECT_EQ(out.mode, FieldMode::kExplore);
  EXPECT_LT(out.velocity_m_s[0].z(), 0.0);
}

TEST_F(PotentialFieldTest, ExplorationBoxIsValidatedWithAReason) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  ExplorationBox b;
  b.centre_m = Vec3(0.5, 0.0, 0.1);
  b.size_m = Vec3(0.1, 0.0, 0.1);
  EXPECT_EQ(field->init_from_box(b).reason, BoxReason::kEmpty);
  b.size_m = Vec3(0.1, -0.05, 0.1);
  FieldInitResult r = field->init_from_box(b);
  EXPECT_EQ(r.reason, BoxReason::kInverted);
  EXPECT_EQ(r.status, Status::kInvalid);
  b.size_m = Vec3(0.1, NAN, 0.1);
  EXPECT_EQ(field->init_from_box(b).reason, BoxReason::kNonFinite);
  b.size_m = Vec3(0.1, 0.1, 0.1);
  b.orientation = Quat(0.9, 0.0, 0.0, 0.0);
  EXPECT_EQ(field->init_from_box(b).reason, BoxReason::kBadOrientation);
  b.orientation = Quat::Identity();
  b.centre_m = Vec3(1.48, 0.0, 0.1);  // a corner beyond workspace_max x = 1.5
  r = field->init_from_box(b);
  EXPECT_EQ(r.reason, BoxReason::kOutOfWorkspace);
  EXPECT_EQ(r.status, Status::kOutOfRange);
  EXPECT_EQ(field->mode(), FieldMode::kIdle);
  EXPECT_EQ(field->step(next(), inputs(parked())).velocity_m_s[0].norm(), 0.0);  // nothing laid
  EXPECT_STREQ(to_string(BoxReason::kOutOfWorkspace), "box outside the workspace");

  // A good box: a 11 x 11 x 6 grid at 1 cm, charges sharing grid_total_charge, points on the faces.
  b.centre_m = Vec3(0.5, 0.0, 0.1);
  b.size_m = Vec3(0.1, 0.1, 0.05);
  b.orientation = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()));
  r = field->init_from_box(b);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.points_per_axis, (std::array<int, 3>{11, 11, 6}));
  EXPECT_EQ(r.attractors, 11u * 11u * 6u);
  EXPECT_EQ(field->attractor_count(), r.attractors);
  EXPECT_EQ(field->mode(), FieldMode::kExplore);
  double total = 0.0;
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  const Mat3 Rt = b.orientation.toRotationMatrix().transpose();
  for (std::size_t i = 0; i < field->attractor_count(); ++i) {
    total += -field->source(i).weight;
    const Vec3 local = Rt * (field->source(i).position_m - b.centre_m);
    lo = lo.cwiseMin(local);
    hi = hi.cwiseMax(local);
  }
  EXPECT_NEAR(total, field->config().grid_total_charge, 1e-5);
  EXPECT_LT((hi - b.size_m / 2).norm(), 1e-6);
  EXPECT_LT((lo + b.size_m / 2).norm(), 1e-6);
}

TEST_F(PotentialFieldTest, LargeBoxGridIsCoarsenedToFit) {
  PotentialFieldConfig c = plain();
  c.max_grid_attractors = 1000;
  ASSERT_EQ(field->configure(c), Status::kOk);
  ExplorationBox b;
  b.centre_m = Vec3(0.5, 0.0, 0.2);
  b.size_m = Vec3(0.3, 0.3, 0.3);  // 31^3 at 1 cm
  const FieldInitResult r = field->init_from_box(b);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_LE(r.attractors, 1000u);
  EXPECT_GT(r.attractors, 500u);
  EXPECT_GT(r.spacing_m, 0.01);
}

TEST_F(PotentialFieldTest, CapacityOverflowIsCountedAndNothingIsCorrupted) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  for (std::size_t i = 0; i < kPfMaxSources; ++i) {
    const double a = static_cast<double>(i);
    ASSERT_EQ(field->add_source(Vec3(0.3 + 1e-5 * a, 0.0, 0.0), 1e-4,
                                i % 2 ? SourceKind::kUserAttractor : SourceKind::kUserRepulsor),
              Status::kOk);
  }
  EXPECT_EQ(field->source_count(), kPfMaxSources);
  EXPECT_EQ(field->add_source(Vec3::Zero(), 1.0, SourceKind::kUserAttractor), Status::kFull);
  EXPECT_EQ(field->add_source(Vec3::Zero(), 1.0, SourceKind::kContactRepulsor), Status::kFull);
  EXPECT_EQ(field->counters().sources_rejected.value(), 2u);
  const Vec3 probe(0.1, 0.05, 0.02);
  const Vec3 before = field->descent_fast(probe);
  ASSERT_EQ(field->start(), Status::kOk);

  // Contacts on a full field are rejected and counted; the field is unchanged.
  auto x = parked();
  x[0] = Vec3(0.0, 0.0, 0.2);
  PotentialFieldInputs in = inputs(x);
  in.rcp[0].contact = true;
  in.rcp[0].contact_point_m = Vec3(0.0, 0.0, 0.186);
  in.rcp[0].contact_normal = Vec3::UnitZ();
  const PotentialFieldOutputs out = field->step(next(), in);
  EXPECT_EQ(out.contacts_inserted, 0);
  EXPECT_EQ(field->counters().contacts_rejected.value(), 1u);
  EXPECT_EQ(field->source_count(), kPfMaxSources);
  EXPECT_TRUE(out.velocity_m_s[0].allFinite());
  EXPECT_EQ(field->descent_fast(probe), before);
  const Vec3 host(0.1, 0.1, 0.1);
  EXPECT_EQ(field->set_host_attractors(&host, 1), Status::kFull);

  // The contact list has its own capacity: filling it is counted the same way.
  PotentialFieldConfig c = plain();
  c.min_contact_spacing_m = 0.0;
  ASSERT_EQ(field->configure(c), Status::kOk);  // clears the field (counters are monotonic: not reset)
  const std::uint32_t rejected_before = field->counters().contacts_rejected.value();
  ASSERT_EQ(field->add_source(Vec3(0.5, 0.5, 0.5), 0.01, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  for (std::size_t i = 0; i < kPfMaxContacts + 10; ++i) {
    in.rcp[0].contact_point_m = Vec3(1e-4 * static_cast<double>(i), 0.0, 0.186);
    (void)field->step(next(), in);
  }
  EXPECT_EQ(field->contact_count(), kPfMaxContacts);
  EXPECT_EQ(field->counters().contacts_rejected.value() - rejected_before, 10u);
  EXPECT_EQ(field->repulsor_count(), kPfMaxContacts);
  EXPECT_NEAR(field->contact(kPfMaxContacts - 1).x(), 1e-4 * static_cast<double>(kPfMaxContacts - 1), 1e-6);
}

TEST_F(PotentialFieldTest, InvalidInputsGiveZeroVelocityAndAreCounted) {
  ASSERT_EQ(field->configure(plain()), Status::kOk);
  ASSERT_EQ(field->add_source(Vec3::Zero(), 0.01, SourceKind::kUserAttractor), Status::kOk);
  ASSERT_EQ(field->start(), Status::kOk);
  auto x = parked();
  x[0] = Vec3(NAN, 0, 0);
  x[1] = Vec3(0.1, 0, 0);
  PotentialFieldInputs in = inputs(x);
  in.rcp[1].contact = true;
  in.rcp[1].contact_point_m = Vec3(0.086, 0, 0);
  in.rcp[1].contact_normal = Vec3::Zero();  // unusable normal
  in.rcp[2].valid = false;
  const PotentialFieldOutputs out = field->step(next(), in);
  EXPECT_EQ(out.invalid_inputs, 3);
  EXPECT_EQ(field->counters().invalid_inputs.value(), 3u);
  EXPECT_EQ(out.velocity_m_s[0].norm(), 0.0);
  EXPECT_EQ(out.velocity_m_s[1].norm(), 0.0);
  EXPECT_EQ(field->contact_count(), 0u);
}

TEST_F(PotentialFieldTest, ConfigureRejectsBadValues) {
  PotentialFieldConfig c = plain();
  c.softening_m = 0.0;
  EXPECT_EQ(field->configure(c), Status::kInvalid);
  c = plain();
  c.max_grid_attractors = kPfMaxSources + 1;
  EXPECT_EQ(field->configure(c), Status::kInvalid);
  c = plain();
  c.workspace_min_m.x() = 2.0;
  EXPECT_EQ(field->configure(c), Status::kInvalid);
  c = plain();
  c.reconfiguration.max_small_failures = -1;
  EXPECT_EQ(field->configure(c), Status::kInvalid);
  EXPECT_EQ(field->configure(plain()), Status::kOk);
}

TEST_F(PotentialFieldTest, TenThousandStepsOnAFullSizeFieldAllocateNothing) {
  ASSERT_EQ(field->configure(PotentialFieldConfig{}), Status::kOk);
  ExplorationBox b;
  b.centre_m = Vec3(0.5, 0.0, 0.1);
  b.size_m = Vec3(0.15, 0.15, 0.15);
  ASSERT_EQ(field->init_from_box(b).status, Status::kOk);
  ASSERT_GT(field->attractor_count(), 3000u);
  std::array<Vec3, kRcpCount> x{};
  for (int k = 0; k < kRcpCount; ++k) x[static_cast<std::size_t>(k)] = Vec3(0.5 + 0.03 * (k - 2), 0.0, 0.25);
  const double r = 0.05;  // a sphere object at the box centre
  for (int i = 0; i < 10'000; ++i) {
    PotentialFieldInputs in = inputs(x);
    for (int k = 0; k < kRcpFingertips; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const Vec3 d = x[ks] - b.centre_m;
      if (d.norm() <= r + 0.0141) {
        in.rcp[ks].contact = true;
        in.rcp[ks].contact_normal = d.normalized();
        in.rcp[ks].contact_point_m = b.centre_m + r * d.normalized();
      }
    }
    const PotentialFieldOutputs out = field->step(next(), in);
    for (int k = 0; k < kRcpCount; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      x[ks] += out.velocity_m_s[ks] * 0.003;
      const Vec3 d = x[ks] - b.centre_m;
      if (k < kRcpFingertips && d.norm() < r + 0.014) x[ks] = b.centre_m + (r + 0.014) * d.normalized();
    }
  }
  EXPECT_GT(field->contact_count(), 20u);
}

}  // namespace
}  // namespace gk::fw
