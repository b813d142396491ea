// The run report's writer: only the fields a session set, at their keys and in their forms.
#include <gtest/gtest.h>

#include "sim/session/run_report.hpp"

namespace gk::sim {
namespace {

using json = nlohmann::json;

HilFault fault() {
  HilFault f;
  f.code = 0x0100;
  f.name = "device-stale";
  f.device = hal::DeviceId::kArm;
  f.detail = 3;
  f.device_error = 0x8110;
  f.time_s = 2.5;
  return f;
}

TEST(RunReport, WritesOnlyTheFieldsThatAreSet) {
  RunReport r;
  r.scenario = "explore-box";
  r.warnings = std::vector<std::string>{"w"};
  json j;
  write_run_report(r, j);
  EXPECT_EQ(j, json({{"scenario", "explore-box"}, {"warnings", {"w"}}}));

  r.allocations = RunAllocations{7, ""};  // no method: the count alone
  r.scenario_file = "/cfg/explore-box.json";
  json k;
  write_run_report(r, k);
  EXPECT_EQ(k["heap_allocations_after_configure"], 7);
  EXPECT_EQ(k["scenario_file"], "/cfg/explore-box.json");
  EXPECT_FALSE(k.contains("allocation_counting"));
  EXPECT_FALSE(k.contains("seed"));
  EXPECT_FALSE(k.contains("outcome"));
  EXPECT_FALSE(k.contains("buses"));
}

TEST(RunReport, AFullReportHasEveryCommonKeyInItsForm) {
  RunReport r;
  r.scenario = "pick-box";
  r.scenario_file = "/cfg/pick-box.json";
  r.seed = 42;
  r.outcome = "stable";
  r.reason = "none";
  r.faults = std::vector<HilFault>{fault()};
  r.phases = std::vector<HilPhase>{{1.25, hal::SequencerPhase::kLift}};
  r.timing = RunTiming{8.5, 2.0, 4.25, 1.5, 8500, 8499};
  HilBus logged{"arm", 0xabcULL, 10, 12, 0.25, "/logs/arm.log"};
  HilBus quiet{"tool", 0x1234567890abcdefULL, 0, 0, 0.0, ""};
  r.buses = std::vector<HilBus>{logged, quiet};
  r.fault_specs = RunFaultSpecs{{"silent:tool.gripper@6.0"}, {"vision-stale@1"}, 5};
  r.allocations = RunAllocations{0, "interposed malloc"};
  r.plant_fault = "";
  r.warnings = std::vector<std::string>{};
  json j;
  write_run_report(r, j);

  EXPECT_EQ(j["seed"], 42);
  EXPECT_EQ(j["outcome"], "stable");
  EXPECT_EQ(j["reason"], "none");
  ASSERT_EQ(j["faults"].size(), 1u);
  EXPECT_EQ(j["faults"][0], json({{"code", "0x0100"},
                                  {"name", "device-stale"},
                                  {"device", "arm"},
                                  {"detail", 3},
                                  {"device_error", "0x8110"},
                                  {"time_s", 2.5}}));
  EXPECT_EQ(j["phases"], json::parse(R"([{"time_s": 1.25, "phase": "lift"}])"));
  EXPECT_EQ(j["duration_s"], 8.5);
  EXPECT_EQ(j["wall_s"], 2.0);
  EXPECT_EQ(j["real_time_factor"], 4.25);
  EXPECT_EQ(j["plant_wall_s"], 1.5);
  EXPECT_EQ(j["ticks"], 8500);
  EXPECT_EQ(j["firmware_ticks"], 8499);
  EXPECT_EQ(j["bus_logs"], json({{"arm", "/logs/arm.log"}}));  // buses with a log only
  ASSERT_EQ(j["buses"].size(), 2u);
  EXPECT_EQ(j["buses"][0]["digest"], "0000000000000abc");
  EXPECT_EQ(j["buses"][1]["digest"], "1234567890abcdef");
  EXPECT_EQ(j["buses"][0]["frames"], 12);
  EXPECT_EQ(j["injected_faults"], json({"silent:tool.gripper@6.0"}));
  EXPECT_EQ(j["reserved_faults"], json({"vision-stale@1"}));
  EXPECT_EQ(j["corrupted_frames"], 5);
  EXPECT_EQ(j["allocation_counting"], "interposed malloc");
  EXPECT_EQ(j["heap_allocations_after_configure"], 0);
  EXPECT_EQ(j["plant_fault"], "");
  EXPECT_TRUE(j["warnings"].is_array());
}

TEST(RunReport, SectionPieces) {
  EXPECT_EQ(faults_json({fault()}, DeviceErrorForm::kNumber)[0]["device_error"], 0x8110);
  EXPECT_EQ(timing_section_json(RunTiming{3.0, 1.5, 2.0, 0.5, 3000, 2999}),
            json({{"sim_s", 3.0}, {"wall_s", 1.5}, {"real_time_factor", 2.0}, {"firmware_ticks", 2999}}));
  EXPECT_EQ(hex_code(0x5), "0x0005");
  EXPECT_EQ(hex_code(0xBEEF), "0xBEEF");
  EXPECT_EQ(fault_line(fault()), "device-stale (arm) at 2.500 s");
  EXPECT_TRUE(faults_json({}).is_array());
  EXPECT_TRUE(phases_json({}).is_array());
}

}  // namespace
}  // namespace gk::sim
