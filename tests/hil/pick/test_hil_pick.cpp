// Lockstep HIL picks: the real firmware picks objects in the Simbody plant, commanded by the host over the
// host link. Outcomes come from the firmware (StatusReport); ground truth (object height, jaw opening,
// TCP speed) from the plant. Every run is 10,000 ticks with the allocation guard in every firmware tick.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

struct PickCase {
  const char* scenario;
  const char* object;
  double width_m;
};

void PrintTo(const PickCase& c, std::ostream* os) {
  *os << c.scenario;
}

class HilStablePick : public ::testing::TestWithParam<PickCase> {};

TEST_P(HilStablePick, PickedLiftedAndStable) {
  const PickCase c = GetParam();
  Rig rig(c.scenario);
  const double z0 = rig.object_z(c.object);
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  std::printf("%s: %s after %.3f s, lift %.4f m, final rise %.4f m, rtf %.2f\n", c.scenario,
              sim::outcome_name(r).c_str(), r.outcome_time_s, r.lift_height_m, r.final_rise_m,
              r.real_time_factor);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kStable) << r.reason_name;
  EXPECT_EQ(r.attempts, 1u);
  EXPECT_TRUE(r.faults.empty());
  // Lifted by the sequencer's 0.10 m (ground truth: the object itself rose), then carried home and still
  // held.
  EXPECT_GT(r.lift_height_m, 0.09);
  EXPECT_LT(r.lift_height_m, 0.11);
  EXPECT_GT(rig.object_z(c.object) - z0, 0.09);
  EXPECT_GT(r.reported_lift_height_m, 0.09);
  EXPECT_NEAR(rig.sim().plant().gripper_opening_m(), c.width_m, 0.004);
  EXPECT_GT(rig.sim().plant().gripper_contact_force_n(), 10.0);
  // The phases came in the sequencer's order.
  std::vector<hal::SequencerPhase> want = {hal::SequencerPhase::kPreGrasp, hal::SequencerPhase::kApproach,
                                           hal::SequencerPhase::kClose,    hal::SequencerPhase::kLift,
                                           hal::SequencerPhase::kVerify,   hal::SequencerPhase::kHome,
                                           hal::SequencerPhase::kReverify, hal::SequencerPhase::kDone};
  std::vector<hal::SequencerPhase> seen;
  for (const auto& p : r.phases) {
    if (p.phase != hal::SequencerPhase::kIdle) seen.push_back(p.phase);
  }
  EXPECT_EQ(seen, want);
  EXPECT_EQ(rig.safety(), fw::SafetyState::kNormal);
}

INSTANTIATE_TEST_SUITE_P(Objects, HilStablePick,
                         ::testing::Values(PickCase{"pick-box", "box", 0.055},
                                           PickCase{"pick-cylinder", "salt", 0.055}),
                         [](const auto& p) { return std::string(p.param.object); });

TEST(HilPick, NothingBetweenTheJawsIsEmpty) {
  Rig rig("pick-empty");
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kEmpty) << r.reason_name;
  EXPECT_EQ(r.reason, hal::GraspReason::kNoObject);
  EXPECT_TRUE(r.faults.empty());
  EXPECT_LT(rig.sim().plant().gripper_opening_m(), 0.003);                        // closed on nothing
  for (const auto& p : r.phases) EXPECT_NE(p.phase, hal::SequencerPhase::kLift);  // no lift without an object
}

TEST(HilPick, LowFrictionObjectIsLost) {
  Rig rig("pick-slippery");
  const double z0 = rig.object_z("slick");
  const sim::HilResult r = rig.finish();
  expect_long_clean_run(rig, r);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kLost) << r.reason_name;
  EXPECT_EQ(r.reason, hal::GraspReason::kObjectLost);
  EXPECT_TRUE(r.faults.empty());
  EXPECT_LT(rig.object_z("slick") - z0, 0.01);  // it stayed on (or fell back to) the table
  bool closed = false;
  for (const auto& p : r.phases) closed = closed || p.phase == hal::SequencerPhase::kLift;
  EXPECT_TRUE(closed) << "the grasp closed and lifted before the loss was seen";
}

// A fixed shelf above the box, in the approach path: the approach's collision watch stops the arm.
TEST(HilPick, CollisionDuringApproachStopsTheArm) {
  Rig rig("pick-collision");
  // Ground truth of the first touch: the fingertip spheres (5 mm, centres 11 mm below the TCP along the tool
  // axis, which points down) reach the shelf top.
  const auto shelf = rig.sim().plant().object_pose("shelf");
  ASSERT_TRUE(shelf.has_value());
  const double shelf_top = shelf->translation().z() + 0.01;
  double fz_ref = NAN, t_touch = -1, t_detect = -1, t_cmd_still = -1, t_still = -1;
  double v_at_detect = 0, travel_after_detect = 0;
  Eigen::Vector3d p_detect = Eigen::Vector3d::Zero(), p_prev = rig.tcp();
  double max_force_after = 0;
  rig.run_until([&] {
    const Eigen::Vector3d p = rig.tcp();
    const double speed = (p - p_prev).norm() / 1e-3;
    p_prev = p;
    const double fz = rig.sim().plant().ft_wrench()(2);
    if (rig.phase() == fw::SequencerPhase::kApproach && std::isnan(fz_ref)) fz_ref = fz;
    if (t_touch < 0 && p.z() - 0.016 <= shelf_top) t_touch = rig.t();
    const auto& col = rig.fw().topics().collision.latest();
    if (col.collision && t_detect < 0) {
      t_detect = to_seconds(col.detected_at_ns);
      v_at_detect = speed;
      p_detect = p;
    }
    if (t_detect > 0) {
      max_force_after = std::max(max_force_after, std::fabs(fz - fz_ref));
      travel_after_detect = std::max(travel_after_detect, (p - p_detect).norm());
      if (t_cmd_still < 0 && rig.fw().topics().trajectory.latest().qd_target.norm() < 1e-9)
        t_cmd_still = rig.t();
      if (t_still < 0 && speed < 0.002) t_still = rig.t();
    }
    return false;
  });
  const sim::HilResult r = rig.session->result();
  expect_long_clean_run(rig, r);
  std::printf(
      "collision: touch %.3f s, detected %.3f s, command still %.3f s, TCP still %.3f s; speed at detection "
      "%.4f m/s, travel after detection %.4f m, peak contact force %.1f N\n",
      t_touch, t_detect, t_cmd_still, t_still, v_at_detect, travel_after_detect, max_force_after);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kCollision) << r.reason_name;
  EXPECT_EQ(r.reason, hal::GraspReason::kUnexpectedContact);
  ASSERT_GT(t_touch, 0.0);
  ASSERT_GT(t_detect, 0.0);
  EXPECT_LE(t_detect - t_touch, 0.030);  // the 8 N watch trips within 30 ms of the first touch (soft pads)
  ASSERT_GT(t_cmd_still, 0.0);
  EXPECT_LE(t_cmd_still - t_detect, 0.020);  // the commanded arm motion stops within 20 ms of the detection
  EXPECT_LT(travel_after_detect, 0.001);     // the TCP moved on by less than 1 mm
  ASSERT_GT(t_still, 0.0);
  EXPECT_LE(t_still - t_detect, 0.100);  // and settles (< 2 mm/s, the contact's elastic rebound) soon after
  EXPECT_LT(max_force_after, 40.0);      // no crushing: the peak stays well below the 120 N hard limit
  for (const auto& p : r.phases) EXPECT_NE(p.phase, hal::SequencerPhase::kClose);
}

}  // namespace
}  // namespace gk::hiltest
