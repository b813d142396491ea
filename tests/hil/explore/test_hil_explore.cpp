// Lockstep HIL of tactile exploration and affordance execution with the hand (docs/tactile-exploration.md):
// the real firmware (HandModule: potential field + VMC + joint PD, arm part streamed) on the Allegro plant
// with tactile pads, commanded over the host link as the host would (ExploreCommand), contacts and the
// ExploreStatus read from the link; ground truth from the plant only for the checks. Allocation guard in
// every firmware tick.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "host/link/host_link_client.hpp"
#include "host/link/vocabulary.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

constexpr double kSphereRadius = 0.04;

hal::ExploreCommand start_for(const sim::Scenario& s, std::uint32_t id) {
  hal::ExploreCommand c;
  c.id = id;
  c.mode = hal::ExploreMode::kStart;
  const Eigen::Vector3d p = s.explore.box.translation();
  const Eigen::Quaterniond q(s.explore.box.rotation());
  c.box.pose.position_m = {p.x(), p.y(), p.z()};
  c.box.pose.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  c.box.size_m = {s.explore.box_size_m.x(), s.explore.box_size_m.y(), s.explore.box_size_m.z()};
  return c;
}

// Runs until the firmware allows motion (the host script's reset went through).
void wait_ready(Rig& rig) {
  ASSERT_TRUE(rig.run_until([&] { return rig.fw().topics().safety.latest().allow_motion && rig.t() > 1.0; }));
}

Eigen::Vector3d sphere_centre(Rig& rig) {
  return *rig.sim().plant().object_pose("sphere") *
         Eigen::Vector3d(0, 0, kSphereRadius);  // resting on its origin
}

// Runs until the host's latest ExploreStatus satisfies `pred` (or the end).
template <typename Pred>
bool until_status(Rig& rig, Pred pred) {
  return rig.run_until([&] {
    const auto& s = rig.session->host().last_explore_status();
    return s.has_value() && pred(*s);
  });
}

// Steady clock for the executive's per-module cost statistics (test code may read clocks).
struct SteadyClock final : fw::TimeSource {
  TimeNs now_ns() override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

TEST(HilExplore, SphereContactsLieOnTheSurfaceInTheBaseFrame) {
  Rig rig("explore-sphere", {}, 10.0, false);
  SteadyClock clock;
  rig.session->firmware().set_time_source(&clock);
  wait_ready(rig);
  ASSERT_TRUE(rig.session->host().send(start_for(rig.scenario, 5)));
  ASSERT_TRUE(until_status(rig, [](const hal::ExploreStatus& s) { return s.command_id == 5; }));
  EXPECT_EQ(rig.session->host().last_explore_status()->phase, hal::ExplorePhase::kExploring);
  EXPECT_GT(rig.session->host().last_explore_status()->attractors, 100);
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  EXPECT_TRUE(r.faults.empty());

  const auto& host = rig.session->host();
  const hal::ExploreStatus st = *host.last_explore_status();
  EXPECT_EQ(st.outcome, hal::ExploreOutcome::kNone);
  EXPECT_EQ(st.reason, hal::ExploreReason::kNone);
  const Eigen::Vector3d centre = sphere_centre(rig);
  std::size_t on_sphere = 0, on_table = 0;
  double worst = 0.0, sum = 0.0;
  for (const hal::Contact& c : host.contacts()) {
    const Eigen::Vector3d p(c.position_m[0], c.position_m[1], c.position_m[2]);
    const Eigen::Vector3d n(c.normal[0], c.normal[1], c.normal[2]);
    EXPECT_NEAR(n.norm(), 1.0, 1e-5);
    ASSERT_LT(c.fingertip, 4);
    if (p.z() < 0.003) {  // the table top (z = 0): normal up
      ++on_table;
      EXPECT_GT(n.z(), 0.9);
      continue;
    }
    const double d = std::fabs((p - centre).norm() - kSphereRadius);
    worst = std::fmax(worst, d);
    sum += d;
    ++on_sphere;
    // The normal estimate points away from the centre (from the fingertip orientation).
    EXPECT_GT(n.dot((p - centre).normalized()), 0.7);
  }
  std::printf(
      "explore-sphere 10 s: %u field contacts, %zu streamed (%zu on the sphere, %zu on the table), "
      "mean |d| %.2f mm, worst %.2f mm, %u merged, %u dropped, attractors %u, reconfigurations %u/%u\n",
      st.contacts, host.contacts().size(), on_sphere, on_table,
      on_sphere ? 1e3 * sum / double(on_sphere) : 0.0, 1e3 * worst, rig.fw().hand_module().contacts_merged(),
      st.contacts_dropped, st.attractors, st.small_reconfigurations, st.large_reconfigurations);
  const fw::Executive& ex = rig.fw().executive();
  for (std::size_t i = 0; i < ex.module_count(); ++i) {
    if (std::string(ex.entry(i).module->name()) != "hand") continue;
    const fw::CostStats& c = ex.entry(i).cost;
    std::printf("hand module cost over %llu runs: p50 %.1f us, p99 %.1f us, max %.1f us (sources %zu)\n",
                static_cast<unsigned long long>(c.count()), 1e-3 * double(c.percentile_ns(0.5)),
                1e-3 * double(c.percentile_ns(0.99)), 1e-3 * double(c.max_ns()),
                rig.fw().hand_module().controller().field().source_count());
  }
  EXPECT_GE(on_sphere, 20u);
  EXPECT_LT(worst, 0.004);
  EXPECT_LT(sum / double(on_sphere), 0.0015);
  EXPECT_GE(st.contacts, 10u);
  // Every contact inserted a repulsive source in the field (the module's own status: the last one the host
  // received may be a tick older).
  EXPECT_EQ(rig.fw().hand_module().controller().field().repulsor_count(),
            rig.fw().hand_module().status().contacts);
  EXPECT_LE(st.contacts, rig.fw().hand_module().status().contacts);
  EXPECT_EQ(st.contacts_sent, host.contacts().size());
  EXPECT_EQ(st.contacts_dropped, 0u);
}

// Bad exploration boxes are rejected over the link with the reason; a good one then starts.
TEST(HilExplore, BadBoxesAreRejectedWithTheReason) {
  Rig rig("explore-sphere", {}, 10.0, false);
  wait_ready(rig);

  const Eigen::Vector3d tcp0 = rig.tcp();
  struct Case {
    std::uint32_t id;
    hal::Vec3 centre;
    hal::Vec3 size;
    hal::ExploreReason want;
  };
  const Case cases[] = {
      {10, {0.49, 0.09, 0.045}, {0.1, 0.0, 0.09}, hal::ExploreReason::kBoxEmpty},
      {11, {0.49, 0.09, 0.045}, {0.1, -0.1, 0.09}, hal::ExploreReason::kBoxInverted},
      {12, {1.5, 0.09, 0.045}, {0.1, 0.1, 0.09}, hal::ExploreReason::kBoxOutsideWorkspace},
      {13,
       {0.49, 0.09, -0.03},
       {0.1, 0.1, 0.09},
       hal::ExploreReason::kBoxOutsideWorkspace},  // under the table
  };
  for (const Case& k : cases) {
    hal::ExploreCommand c = start_for(rig.scenario, k.id);
    c.box.pose.position_m = k.centre;
    c.box.size_m = k.size;
    ASSERT_TRUE(rig.session->host().send(c));
    ASSERT_TRUE(until_status(rig, [&](const hal::ExploreStatus& s) { return s.command_id == k.id; })) << k.id;
    const hal::ExploreStatus s = *rig.session->host().last_explore_status();
    EXPECT_EQ(s.outcome, hal::ExploreOutcome::kRejected) << k.id;
    EXPECT_EQ(s.reason, k.want) << k.id << ": " << host::link::to_string(s.reason);
    EXPECT_EQ(s.phase, hal::ExplorePhase::kIdle) << k.id;
  }
  // Attractors before any accepted Start are refused too.
  hal::ExploreCommand a;
  a.id = 20;
  a.count = 1;
  a.attractors_m[0] = {0.49, 0.09, 0.05};
  ASSERT_TRUE(rig.session->host().send(a));
  ASSERT_TRUE(until_status(rig, [](const hal::ExploreStatus& s) { return s.command_id == 20; }));
  EXPECT_EQ(rig.session->host().last_explore_status()->reason, hal::ExploreReason::kNoFieldStarted);
  // The arm did not move for any of them.
  EXPECT_LT((rig.tcp() - tcp0).norm(), 1e-3);

  ASSERT_TRUE(rig.session->host().send(start_for(rig.scenario, 30)));
  ASSERT_TRUE(until_status(rig, [](const hal::ExploreStatus& s) { return s.command_id == 30; }));
  EXPECT_EQ(rig.session->host().last_explore_status()->outcome, hal::ExploreOutcome::kNone);
  EXPECT_EQ(rig.session->host().last_explore_status()->phase, hal::ExplorePhase::kExploring);
  // Stop: back to idle, outcome stopped.
  hal::ExploreCommand stop;
  stop.id = 31;
  stop.mode = hal::ExploreMode::kStop;
  ASSERT_TRUE(rig.run_until([&] { return rig.t() > 4.0; }));
  ASSERT_TRUE(rig.session->host().send(stop));
  ASSERT_TRUE(until_status(rig, [](const hal::ExploreStatus& s) { return s.command_id == 31; }));
  EXPECT_EQ(rig.session->host().last_explore_status()->outcome, hal::ExploreOutcome::kStopped);
  EXPECT_EQ(rig.session->host().last_explore_status()->phase, hal::ExplorePhase::kIdle);
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
}

// The palm axes in the base frame from the firmware's own kinematics at the measured joints.
fw::Mat3 palm_rotation(Rig& rig) {
  const auto& fwr = rig.fw();
  fw::HandJointVec qh;
  const auto& hfb = fwr.hand_driver().feedback();
  for (int j = 0; j < 16; ++j) qh(j) = hfb.position_rad[static_cast<std::size_t>(j)];
  fw::JointVec qa;
  const auto& afb = fwr.arm_driver().feedback();
  for (int j = 0; j < 6; ++j) qa(j) = afb.position_rad[static_cast<std::size_t>(j)];
  fw::RcpKinematics k;
  fwr.hand_module().controller().vmc().kinematics(qa, qh, &k);
  return k.palm.block<3, 3>(0, 0);
}

// An affordance on the fixed sphere as the host would send it: index, middle and ring on the side their
// pads face (-palm x), spread along palm y, a little above the equator; from above. The thumb is unused: in
// this hand posture (the plant's initial thumb joints) its tip stays above the palm and cannot reach the
// sphere's far side (docs/tactile-exploration.md, limits).
hal::ExploreCommand sphere_affordance(Rig& rig, std::uint32_t id) {
  const Eigen::Vector3d c = sphere_centre(rig);
  const fw::Mat3 R = palm_rotation(rig);
  Eigen::Vector3d x = R.col(0);
  x.z() = 0.0;
  x.normalize();
  Eigen::Vector3d y = R.col(1);
  y -= x * y.dot(x);
  y.z() = 0.0;
  y.normalize();
  const double s = 0.4;  // finger spread angle, rad
  auto on_sphere = [&](const Eigen::Vector3d& dir, double h = 0.01) {
    const Eigen::Vector3d d = dir.normalized();
    const double rho = std::sqrt(kSphereRadius * kSphereRadius - h * h);
    const Eigen::Vector3d p = c + rho * d + Eigen::Vector3d(0, 0, h);
    return hal::Vec3{p.x(), p.y(), p.z()};
  };
  hal::ExploreCommand e;
  e.id = id;
  e.mode = hal::ExploreMode::kExecute;
  e.affordance.fingers[0] = {on_sphere(-x * std::cos(s) - y * std::sin(s)), true};  // index at +palm y
  e.affordance.fingers[1] = {on_sphere(-x), true};
  (void)y;
  e.affordance.fingers[2] = {on_sphere(-x * std::cos(s) + y * std::sin(s)), true};
  e.affordance.fingers[3] = {on_sphere(x, 0.03), false};
  e.affordance.approach = {0.0, 0.0, -1.0};
  e.affordance.lift_height_m = 0.05;
  return e;
}

// Executing an affordance on the fixed sphere: approach, close until every assigned fingertip touches
// (tactile, over the link), then the lift starts (the fixed sphere cannot follow: contact is lost).
// Exploring the fixed carton of explore-box: the hand rests on it and slides down its sides, the arm is often
// blocked. The wrist F/T stays far below the safety limit (120 N, 10 N*m) and the trajectory's target never
// runs ahead of the measured arm (before the anti wind-up of the arm stream: 60-104 N within 20 s, lead up to
// 25 mrad, ft-collision at 36 s).
TEST(HilExplore, CartonExplorationStaysLightOnTheWrist) {
  Rig rig("explore-box", {}, 22.0, false);
  wait_ready(rig);
  ASSERT_TRUE(rig.session->host().send(start_for(rig.scenario, 5)));
  ASSERT_TRUE(until_status(rig, [](const hal::ExploreStatus& s) { return s.command_id == 5; }));
  const double t0 = rig.t();
  double max_force = 0.0, max_torque = 0.0, max_lead = 0.0;
  rig.run_until([&] {
    const fw::CollisionOutput& c = rig.fw().topics().collision.latest();
    max_force = std::fmax(max_force, c.force_magnitude_n);
    max_torque = std::fmax(max_torque, c.torque_magnitude_n_m);
    const fw::TrajectoryOutput& tr = rig.fw().topics().trajectory.latest();
    const hal::ArmFeedback& a = rig.fw().arm_driver().feedback();
    if (tr.valid && tr.phase == fw::TrajectoryPhase::kStreaming) {
      for (int j = 0; j < 6; ++j) {
        max_lead =
            std::fmax(max_lead, std::fabs(tr.q_target(j) - a.position_rad[static_cast<std::size_t>(j)]));
      }
    }
    return false;
  });
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  EXPECT_TRUE(r.faults.empty());
  const hal::ExploreStatus st = *rig.session->host().last_explore_status();
  std::printf(
      "explore-box %.1f s: wrist |F| <= %.1f N (the hand weighs ~10 N), |T| <= %.2f N*m, arm target lead <= "
      "%.1f "
      "mrad, %u field contacts, %zu streamed, reconfigurations %u/%u, phase %u\n",
      rig.t() - t0, max_force, max_torque, 1e3 * max_lead, st.contacts, rig.session->host().contacts().size(),
      st.small_reconfigurations, st.large_reconfigurations, static_cast<unsigned>(st.phase));
  EXPECT_NE(st.outcome, hal::ExploreOutcome::kFailed);
  EXPECT_GE(st.contacts, 10u);  // it did touch the carton
  EXPECT_LT(max_force, 40.0);
  EXPECT_LT(max_torque, 5.0);
  EXPECT_LT(max_lead, 0.012);
}

TEST(HilExplore, ExecuteClosesUntilEveryAssignedFingertipTouches) {
  Rig rig("explore-sphere", {}, 10.0, false);
  wait_ready(rig);
  const hal::ExploreCommand cmd = sphere_affordance(rig, 40);
  ASSERT_TRUE(rig.session->host().send(cmd));
  bool seen_close = false;
  bool lifted = false;
  std::uint8_t mask_at_lift = 0;
  while (!rig.session->done()) {
    rig.step();
    const auto& st = rig.session->host().last_explore_status();
    if (st && st->command_id == 40) seen_close = seen_close || st->phase == hal::ExplorePhase::kClose;
    if (!lifted && rig.fw().hand_module().phase() == hal::ExplorePhase::kLift) {
      lifted = true;
      mask_at_lift = rig.fw().hand_module().status().fingers_in_contact;
    }
  }
  const hal::ExploreStatus st = *rig.session->host().last_explore_status();
  std::printf("execute on the fixed sphere: lift started %s with tips %x in contact; outcome %s (%s)\n",
              lifted ? "yes" : "no", mask_at_lift, host::link::to_string(st.outcome),
              host::link::to_string(st.reason));
  EXPECT_TRUE(seen_close);
  EXPECT_TRUE(lifted);
  EXPECT_EQ(mask_at_lift & 0b0111, 0b0111);  // every assigned tip touched when the lift began
  // The sphere is fixed: the lift slides the tips off and the firmware reports the loss.
  EXPECT_EQ(st.command_id, 40u);
  EXPECT_EQ(st.outcome, hal::ExploreOutcome::kLost);
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
}

}  // namespace
}  // namespace gk::hiltest
