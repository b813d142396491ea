// gripkit run's grasp run (sim/scenarios/grasp): a stable pick of pick-box, its report against the
// HilResult it came from, and probes added to its session.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "sim/lockstep/ground_truth.hpp"
#include "sim/scenarios/grasp/grasp_run.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

TEST(GraspRun, ReportOfAStablePickWithProbesOnItsSession) {
  const sim::Scenario scenario = sim::load_scenario("pick-box");
  const sim::FaultPlan faults;
  sim::GraspRunOptions o;
  o.params = cell_params();
  sim::GraspRun run(scenario, faults, o);

  // Probes of the caller on the same object, sampled after every step of the session.
  const sim::Plant& plant = run.session().sim().plant();
  const int box = plant.find_object("box");
  ASSERT_GE(box, 0);
  sim::HoldProbe hold(plant, box, sim::HoldCriteria{0.05, 0.01, 1.0});
  sim::SlipProbe slip(box);
  run.session().add_probe(hold);
  run.session().add_probe(slip);
  slip.mark(plant);  // the box in the open gripper at the start: it moves a lot until grasped

  const sim::HilResult r = run.run();
  ASSERT_TRUE(r.finished);
  ASSERT_EQ(sim::outcome_name(r), "stable") << r.reason_name;
  ASSERT_NE(run.session().lift_probe(), nullptr);
  EXPECT_EQ(run.session().lift_probe()->lift_m(), r.lift_height_m);
  EXPECT_GT(r.lift_height_m, 0.09);
  EXPECT_TRUE(hold.held());     // carried up and home with the gripper
  EXPECT_TRUE(hold.holding());  // still at the end
  EXPECT_GT(slip.slip_m().value(), 0.01);

  const nlohmann::json j = run.report(r);
  EXPECT_EQ(j["scenario"], "pick-box");
  EXPECT_EQ(j["scenario_file"], scenario.source);
  EXPECT_EQ(j["seed"], run.session().sim().seed());
  EXPECT_EQ(j["outcome"], "stable");
  EXPECT_EQ(j["reason"], r.reason_name);
  EXPECT_EQ(j["lift_height_m"], r.lift_height_m);
  EXPECT_EQ(j["final_rise_m"], r.final_rise_m);
  EXPECT_EQ(j["duration_s"], r.duration_s);
  EXPECT_EQ(j["ticks"], r.ticks);
  EXPECT_EQ(j["firmware_ticks"], run.session().loop().firmware_ticks());
  EXPECT_EQ(j["heap_allocations_after_configure"], 0);
  EXPECT_EQ(j["heap_allocations_after_configure"], run.heap_allocations());
  EXPECT_TRUE(j["injected_faults"].empty());
  EXPECT_TRUE(j["reserved_faults"].empty());
  EXPECT_TRUE(j["faults"].empty());
  EXPECT_EQ(j["phases"].size(), r.phases.size());
  ASSERT_EQ(j["buses"].size(), r.buses.size());
  for (const auto& b : j["buses"]) {
    EXPECT_TRUE(std::regex_match(b["digest"].get<std::string>(), std::regex("[0-9a-f]{16}"))) << b;
  }
  EXPECT_TRUE(j["bus_logs"].empty());                      // no log directory
  EXPECT_GT(j["tick_cost_us"]["max"].get<double>(), 0.0);  // the cost clock ran
  EXPECT_EQ(j["grasp"]["attempts"], r.attempts);
  EXPECT_FALSE(j.contains("vision"));  // no camera block
  EXPECT_TRUE(j.contains("servo"));    // a grasp: the servo figures (null without a refine)
  EXPECT_TRUE(j["servo_error_m"].is_null());
  EXPECT_EQ(j["plant_fault"], "");
}

}  // namespace
}  // namespace gk::hiltest
