// gripkit run --servo MODE (sim/scenarios/servo/run_servo_report.hpp): auto turns the servo on for a camera
// scenario with a grasp unless the firmware config was explicit; on / off force it; anything else refused.
#include <gtest/gtest.h>

#include "sim/scenarios/servo/run_servo_report.hpp"

namespace gk::sim {
namespace {

TEST(ServoMode, AutoOnOffAndExplicitConfig) {
  const sim::Scenario camera = sim::load_scenario("servo-calib-error");
  ASSERT_TRUE(camera.camera.present);
  const sim::Scenario plain = sim::load_scenario("pick-box");
  ASSERT_FALSE(plain.camera.present);
  fw::Params p;
  ASSERT_FALSE(p.servo.enabled);
  EXPECT_EQ(apply_servo_mode("auto", false, camera, p), "");
  EXPECT_TRUE(p.servo.enabled);  // the cell default for a camera scenario
  p = fw::Params{};
  EXPECT_EQ(apply_servo_mode("auto", false, plain, p), "");
  EXPECT_FALSE(p.servo.enabled);  // no camera, no servo
  p = fw::Params{};
  EXPECT_EQ(apply_servo_mode("auto", true, camera, p), "");
  EXPECT_FALSE(p.servo.enabled);  // an explicit --config with the servo off is respected
  p.servo.enabled = true;
  EXPECT_EQ(apply_servo_mode("auto", true, plain, p), "");
  EXPECT_TRUE(p.servo.enabled);  // ... and one with it on
  EXPECT_EQ(apply_servo_mode("off", false, camera, p), "");
  EXPECT_FALSE(p.servo.enabled);  // the open-loop baseline
  EXPECT_EQ(apply_servo_mode("on", true, plain, p), "");
  EXPECT_TRUE(p.servo.enabled);
  const std::string e = apply_servo_mode("yes", false, camera, p);
  EXPECT_NE(e.find("--servo"), std::string::npos) << e;
  EXPECT_NE(e.find("yes"), std::string::npos) << e;
}

}  // namespace
}  // namespace gk::sim
