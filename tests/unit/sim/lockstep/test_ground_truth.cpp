// The ground-truth probes on a plant: a box moved by hand (fixed, teleported) or falling freely, under the
// default arm and gripper (the TCP holds its pose).
#include <gtest/gtest.h>

#include <cmath>

#include "sim/lockstep/ground_truth.hpp"
#include "sim/plant/objects.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace {

Eigen::Isometry3d at(double x, double y, double z, double yaw_rad = 0.0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

// A 40 x 50 x 80 mm box on the table, away from the arm; fixed unless `free`.
PlantConfig box_on_table(double z = 0.0) {
  PlantConfig c;
  c.objects.push_back(make_box_object("box", Eigen::Vector3d(0.04, 0.05, 0.08), 0.3, at(0.4, 0.2, z)));
  return c;
}

void move_box(Plant& plant, double x, double y, double z, double yaw_rad = 0.0) {
  ASSERT_EQ(plant.set_object_fixed("box", true), Status::kOk);
  ASSERT_EQ(plant.set_object_pose("box", at(x, y, z, yaw_rad)), Status::kOk);
}

// Steps the plant for `seconds`, sampling `probe` after every 1 ms step from virtual time `t_ns` on.
void run(Plant& plant, GroundTruthProbe& probe, TimeNs& t_ns, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(plant.step(1e-3), Status::kOk);
    t_ns += ms(1);
    probe.sample(plant, t_ns);
  }
}

TEST(LiftProbe, HighestRiseInTheWindowAndRiseAtTheLatestSample) {
  Plant plant(box_on_table());
  move_box(plant, 0.4, 0.2, 0.0);
  LiftProbe lift(plant, 0);
  lift.sample(plant, 0);
  EXPECT_DOUBLE_EQ(lift.lift_m(), 0.0);
  EXPECT_DOUBLE_EQ(lift.final_rise_m(), 0.0);

  lift.set_window(false);  // risen outside the window: only the final rise sees it
  move_box(plant, 0.4, 0.2, 0.06);
  lift.sample(plant, ms(1));
  EXPECT_DOUBLE_EQ(lift.lift_m(), 0.0);
  EXPECT_NEAR(lift.final_rise_m(), 0.06, 1e-9);

  lift.set_window(true);
  move_box(plant, 0.4, 0.2, 0.05);
  lift.sample(plant, ms(2));
  move_box(plant, 0.4, 0.2, 0.03);
  lift.sample(plant, ms(3));
  EXPECT_NEAR(lift.lift_m(), 0.05, 1e-9);
  EXPECT_NEAR(lift.final_rise_m(), 0.03, 1e-9);

  const std::vector<GroundTruthFigure> f = lift.figures();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].name, "lift_m");
  EXPECT_NEAR(f[0].value.value(), 0.05, 1e-9);
  EXPECT_EQ(f[1].name, "final_rise_m");
  EXPECT_NEAR(f[1].value.value(), 0.03, 1e-9);

  // A new start height: the rise counts from there, the highest rise so far stands.
  lift.restart(plant);
  lift.sample(plant, ms(4));
  EXPECT_NEAR(lift.final_rise_m(), 0.0, 1e-12);
  EXPECT_NEAR(lift.lift_m(), 0.05, 1e-9);
  move_box(plant, 0.4, 0.2, 0.09);
  lift.sample(plant, ms(5));
  EXPECT_NEAR(lift.lift_m(), 0.06, 1e-9);
  EXPECT_NEAR(lift.final_rise_m(), 0.06, 1e-9);
}

TEST(LiftProbe, AFallingObjectNeverLifts) {
  Plant plant(box_on_table(0.05));  // free, 5 cm above the table
  LiftProbe lift(plant, plant.find_object("box"));
  TimeNs t = 0;
  run(plant, lift, t, 1.0);
  EXPECT_DOUBLE_EQ(lift.lift_m(), 0.0);           // the highest rise is never below the start
  EXPECT_NEAR(lift.final_rise_m(), -0.05, 2e-3);  // it came to rest on the table
}

TEST(HoldProbe, AHoldLastsWhileLiftedAndWithTheTcp) {
  Plant plant(box_on_table());
  move_box(plant, 0.4, 0.2, 0.0);
  HoldProbe hold(plant, 0, HoldCriteria{0.02, 0.01, 0.5});
  TimeNs t = 0;
  run(plant, hold, t, 0.1);  // on the table: not lifted
  EXPECT_FALSE(hold.holding());
  EXPECT_DOUBLE_EQ(hold.held_s(), 0.0);

  move_box(plant, 0.4, 0.2, 0.03);  // lifted, and the TCP holds its pose: a hold
  run(plant, hold, t, 0.3);
  EXPECT_TRUE(hold.holding());
  EXPECT_NEAR(hold.held_s(), 0.299, 1e-9);  // from the first lifted sample to the latest
  EXPECT_FALSE(hold.held());

  move_box(plant, 0.42, 0.2, 0.03);  // 2 cm in the TCP frame: the hold breaks ...
  run(plant, hold, t, 0.001);
  EXPECT_FALSE(hold.holding());
  run(plant, hold, t, 0.6);  // ... and the next lifted sample begins a new one
  EXPECT_TRUE(hold.holding());
  EXPECT_NEAR(hold.held_s(), 0.599, 1e-9);
  EXPECT_TRUE(hold.held());

  move_box(plant, 0.42, 0.2, 0.01);  // below the rise: over
  run(plant, hold, t, 0.001);
  EXPECT_FALSE(hold.holding());
  const std::vector<GroundTruthFigure> f = hold.figures();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].name, "held_s");
  EXPECT_NEAR(f[0].value.value(), 0.599, 1e-9);
  EXPECT_EQ(f[1].name, "holding");
  EXPECT_EQ(f[1].value.value(), 0.0);
}

TEST(HoldProbe, RestartMeasuresTheRiseFromTheNewStart) {
  Plant plant(box_on_table());
  move_box(plant, 0.4, 0.2, 0.03);
  HoldProbe hold(plant, 0, HoldCriteria{0.02, 0.01, 0.5});
  TimeNs t = 0;
  run(plant, hold, t, 0.05);
  EXPECT_FALSE(hold.holding());  // 3 cm up, but that is where it started
  move_box(plant, 0.4, 0.2, 0.0);
  hold.restart(plant);
  move_box(plant, 0.4, 0.2, 0.03);
  run(plant, hold, t, 0.05);
  EXPECT_TRUE(hold.holding());
}

TEST(SlipProbe, DisplacementInTheTcpFrameBetweenTheMarks) {
  Plant plant(box_on_table());
  move_box(plant, 0.4, 0.2, 0.0);
  SlipProbe slip(0);
  slip.sample(plant, 0);  // no start mark yet: nothing
  EXPECT_FALSE(slip.slip_m());
  EXPECT_FALSE(slip.figures()[0].value);

  slip.mark(plant);
  EXPECT_TRUE(slip.marked());
  EXPECT_FALSE(slip.slip_m());  // no end mark yet
  slip.sample(plant, ms(1));
  EXPECT_NEAR(slip.slip_m().value(), 0.0, 1e-12);
  EXPECT_NEAR(slip.slip_deg().value(), 0.0, 1e-6);

  // The TCP stands still (no step): 3 cm and 15 degrees of the object are 3 cm and 15 degrees in its frame.
  move_box(plant, 0.43, 0.2, 0.0, 15.0 * M_PI / 180.0);
  slip.mark(plant);  // a second mark does not move the start
  slip.sample(plant, ms(2));
  EXPECT_NEAR(slip.slip_m().value(), 0.03, 1e-9);
  EXPECT_NEAR(slip.slip_deg().value(), 15.0, 1e-6);
  const std::vector<GroundTruthFigure> f = slip.figures();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].name, "slip_m");
  EXPECT_EQ(f[1].name, "slip_deg");
  EXPECT_NEAR(f[1].value.value(), 15.0, 1e-6);
}

}  // namespace
}  // namespace gk::sim
