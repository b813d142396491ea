// Scenario files and the fault-spec syntax (sim/lockstep/scenario).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "sim/lockstep/scenario.hpp"
#include "tests/unit/sim/lockstep/scenario_error.hpp"

namespace gk::sim {
namespace {

namespace inproc = hal::inproc;
const std::string kDir = std::string(GK_SOURCE_DIR) + "/config/scenarios";

using test::error_of;

TEST(SimScenario, EveryShippedScenarioLoads) {
  const auto all = list_scenarios(kDir);
  std::set<std::string> names;
  for (const ScenarioInfo& info : all) {
    SCOPED_TRACE(info.path);
    const Scenario s = load_scenario_file(info.path);
    EXPECT_EQ(s.name, info.name);
    EXPECT_FALSE(s.description.empty());
    EXPECT_EQ(s.description.find('\n'), std::string::npos);
    names.insert(info.name);
  }
  for (const char* required : {"pick-box", "pick-cylinder", "pick-empty", "pick-slippery", "hand-sphere",
                               "explore-sphere", "explore-receiver", "explore-duck", "servo-calib-error"}) {
    EXPECT_TRUE(names.count(required)) << required;
  }
  const Scenario box = load_scenario_file(kDir + "/pick-box.json");
  EXPECT_EQ(box.plant.tool, ToolKind::kGripper);
  ASSERT_EQ(box.plant.objects.size(), 1u);
  EXPECT_EQ(box.plant.objects[0].name, "box");
  EXPECT_TRUE(box.grasp.present);
  EXPECT_NEAR(box.grasp.width_m, 0.055, 1e-12);
  EXPECT_NEAR(box.grasp.grasp.translation().z(), 0.075, 1e-12);
  // The grasp orientation points the tool down.
  EXPECT_NEAR((box.grasp.grasp.linear() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-6);
  EXPECT_EQ(load_scenario_file(kDir + "/hand-sphere.json").plant.tool, ToolKind::kHand);
  EXPECT_TRUE(load_scenario_file(kDir + "/pick-empty.json").plant.objects.empty());
  EXPECT_LT(load_scenario_file(kDir + "/pick-slippery.json").plant.objects[0].material.mu_static, 0.2);
  EXPECT_NE(load_scenario_file(kDir + "/servo-calib-error.json").plant.arm.calibration.joint_offset_rad[2],
            0.0);
  EXPECT_TRUE(load_scenario_file(kDir + "/explore-duck.json").plant.objects[0].fixed);
  EXPECT_EQ(load_scenario_file(kDir + "/pick-box-faults.json").faults.size(), 5u);
}

TEST(SimScenario, FieldsMapOntoThePlantAndDevices) {
  const Scenario s = parse_scenario(R"({
    "name": "t", "description": "d", "seed": 42, "duration_s": 3.5, "tick_s": 0.0005,
    "robot": {"tool": "hand", "initial_q": [1, 2, 3, 4, 5, 6],
              "calibration_error": {"joint_offset_rad": [0.01, 0, 0, 0, 0, 0], "link_length_scale": [1, 1.02, 1, 1, 1, 1]}},
    "table": {"top_z": 0.01},
    "objects": [{"name": "b", "box": [0.1, 0.05, 0.02], "mass_kg": 0.3, "fixed": true, "friction": 0.3,
                 "pose": {"xyz": [0.4, 0, 0.01], "rpy": [0, 0, 1.5707963267948966]}},
                {"sphere": 0.02, "pose": {"xyz": [0, 0.3, 0.01]}},
                {"cylinder": {"radius": 0.02, "length": 0.1}, "pose": {"xyz": [0, -0.3, 0.01]}}],
    "integrator": {"kind": "rkm", "accuracy": 1e-5},
    "sensors": {"ft": {"force_noise_n": 0.1, "offset": [1, 2, 3, 0, 0, 0]}, "tactile": {"force_noise_n": 0.02},
                "joint_encoder_noise_rad": 1e-4},
    "devices": {"arm": {"first_node": 10, "heartbeat_ms": 50, "following_error_window_rad": 0.2},
                "gripper": {"module": 13}, "hand": {"comm_timeout_periods": 5}, "ft": {"base": 2}},
    "faults": ["drop:arm@1:0.5", "estop@2"],
    "grasp": {"object": "b", "pre_grasp": {"xyz": [0.4, 0, 0.2]}, "grasp": {"xyz": [0.4, 0, 0.05]}, "force_n": 10}
  })",
                                    "mem.json");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.duration_s, 3.5);
  EXPECT_EQ(s.tick_s, 0.0005);
  EXPECT_EQ(s.plant.tool, ToolKind::kHand);
  EXPECT_EQ(s.plant.arm.initial_q[5], 6.0);
  EXPECT_EQ(s.plant.arm.calibration.joint_offset_rad[0], 0.01);
  EXPECT_EQ(s.plant.arm.calibration.link_length_scale[1], 1.02);
  EXPECT_EQ(s.plant.table.top_z, 0.01);
  ASSERT_EQ(s.plant.objects.size(), 3u);
  EXPECT_EQ(s.plant.objects[0].mass_kg, 0.3);
  EXPECT_TRUE(s.plant.objects[0].fixed);
  EXPECT_EQ(s.plant.objects[0].material.mu_static, 0.3);
  EXPECT_NEAR((s.plant.objects[0].pose.linear() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-9);
  EXPECT_EQ(s.plant.objects[1].name, "object1");
  EXPECT_EQ(s.plant.objects[2].parts[0].kind, ShapeKind::kCylinder);
  EXPECT_EQ(s.plant.integrator.kind, IntegratorKind::kRungeKuttaMerson);
  EXPECT_EQ(s.ft.force_noise_n, 0.1);
  EXPECT_EQ(s.ft.offset[2], 3.0);
  EXPECT_EQ(s.hand.tactile_force_noise_n, 0.02);
  EXPECT_EQ(s.drive.encoder_noise_rad, 1e-4);
  EXPECT_EQ(s.first_node, 10);
  EXPECT_EQ(s.drive.heartbeat_ms, 50);
  EXPECT_EQ(s.gripper.module, 13);
  EXPECT_EQ(s.hand.comm_timeout_periods, 5u);
  EXPECT_EQ(s.ft.base, 2);
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[1].kind, FaultEvent::Kind::kEmergencyStop);
  EXPECT_EQ(s.grasp.object, "b");
  EXPECT_EQ(s.grasp.force_n, 10.0);
}

TEST(SimScenario, MalformedScenariosGiveOneLineWithFileAndField) {
  const std::string unknown = error_of(R"({"robot": {"tool": "gripper", "initial_qq": [0,0,0,0,0,0]}})");
  EXPECT_EQ(unknown, "x.json: robot.initial_qq: unknown field");
  // Keys end in lowercase units; other spellings are unknown fields.
  EXPECT_EQ(error_of(R"({"sensors": {"ft": {"torque_noise_nm": 0.01}}})"),  // gk-allow(units): refused
            "x.json: sensors.ft.torque_noise_nm: unknown field");           // gk-allow(units): refused
  EXPECT_EQ(error_of(R"({"robot": {"initial_q": [0, 0, 0]}})"),
            "x.json: robot.initial_q: expected an array of 6 numbers");
  EXPECT_EQ(error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1]}, {"builtin": "teapot"}]})")
                .rfind("x.json: objects[1].builtin: unknown built-in object 'teapot'", 0),
            0u);
  EXPECT_EQ(error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1], "sphere": 0.1}]})"),
            "x.json: objects[0]: give exactly one of builtin, box, sphere, cylinder, ellipsoid, mesh");
  EXPECT_EQ(error_of(R"({"faults": ["drop:arm@1", "melt:arm@2"]})")
                .rfind("x.json: faults[1]: fault 'melt:arm@2': unknown kind 'melt'", 0),
            0u);
  EXPECT_EQ(error_of(R"({"faults": ["drop:can7@1"]})"),
            "x.json: faults[0]: unknown bus 'can7' (arm, hand, tool, host)");
  EXPECT_EQ(error_of(R"({"seed": -1})"), "x.json: seed: expected a non-negative integer");
  EXPECT_EQ(error_of(R"({"robot": {"tool": "claw"}})"), "x.json: robot.tool: expected gripper, hand or none");
  EXPECT_EQ(error_of(R"({"grasp": {"object": "nothing", "pre_grasp": {}, "grasp": {}}})"),
            "x.json: grasp.object: no object named 'nothing'");
  EXPECT_EQ(error_of(R"({"objects": [{"mesh": "no/such/file.stl", "mass_kg": 1}]})"),
            "x.json: objects[0].mesh: mesh file 'no/such/file.stl' does not exist");
  EXPECT_EQ(error_of("{\"seed\": 1,}").rfind("x.json: not valid JSON: ", 0), 0u);
  EXPECT_EQ(error_of("[1]"), "x.json: (top level): expected an object");
  for (const std::string& e : {unknown, error_of("{")}) EXPECT_EQ(e.find('\n'), std::string::npos);
  try {
    load_scenario("no-such-scenario");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("no such scenario"), std::string::npos);
  }
}

TEST(SimScenario, FaultSpecsMapToInprocFaults) {
  FaultEvent ev;
  std::string error;
  ASSERT_TRUE(parse_fault("drop:arm@1.0:0.1", ev, error)) << error;
  EXPECT_EQ(ev.kind, FaultEvent::Kind::kBus);
  EXPECT_EQ(ev.bus, "arm");
  EXPECT_EQ(ev.target, "");
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kDrop);
  EXPECT_EQ(ev.spec.probability, 0.1);
  EXPECT_EQ(ev.spec.start_ns, seconds(1));
  EXPECT_EQ(ev.spec.stop_ns, inproc::kForever);

  ASSERT_TRUE(parse_fault("silent:arm.5@2.0", ev, error)) << error;
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kSilent);
  EXPECT_EQ(ev.target, "5");
  EXPECT_EQ(ev.spec.start_ns, seconds(2));

  ASSERT_TRUE(parse_fault("busoff:tool@3.0", ev, error)) << error;
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kBusOff);
  EXPECT_EQ(ev.bus, "tool");
  EXPECT_EQ(ev.stop_ns, inproc::kForever);
  ASSERT_TRUE(parse_fault("busoff:tool.ft@3.0:0.5", ev, error)) << error;
  EXPECT_EQ(ev.target, "ft");
  EXPECT_EQ(ev.stop_ns, ms(3500));

  ASSERT_TRUE(parse_fault("estop@4.0", ev, error)) << error;
  EXPECT_EQ(ev.kind, FaultEvent::Kind::kEmergencyStop);
  EXPECT_EQ(ev.start_ns, seconds(4));
  EXPECT_EQ(ev.stop_ns, inproc::kForever);
  ASSERT_TRUE(parse_fault("estop@4.0:0.5", ev, error)) << error;
  EXPECT_EQ(ev.stop_ns, seconds(4) + ms(500));

  ASSERT_TRUE(parse_fault("delay:tool.ft@1.5-2.5:0.002", ev, error)) << error;
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kDelay);
  EXPECT_EQ(ev.spec.delay_ns, ms(2));
  EXPECT_EQ(ev.spec.start_ns, ms(1500));
  EXPECT_EQ(ev.spec.stop_ns, ms(2500));
  ASSERT_TRUE(parse_fault("burst:hand@2:0.05", ev, error)) << error;
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kBurstLoss);
  EXPECT_EQ(ev.spec.stop_ns, ms(2050));
  ASSERT_TRUE(parse_fault("babble:arm@1e-3:0x123", ev, error)) << error;
  EXPECT_EQ(ev.spec.babble_id, 0x123u);
  EXPECT_EQ(ev.spec.start_ns, ms(1));
  ASSERT_TRUE(parse_fault("errors:arm.node5@0:0.25", ev, error)) << error;
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kErrorFrames);
  EXPECT_EQ(ev.target, "node5");
  ASSERT_TRUE(parse_fault("duplicate:arm@0", ev, error)) << error;
  EXPECT_EQ(ev.spec.probability, 1.0);
  ASSERT_TRUE(parse_fault("corrupt:arm@0:0.5", ev, error)) << error;
  EXPECT_EQ(ev.spec.kind, inproc::FaultKind::kCorrupt);

  for (const char* bad : {"drop:arm", "drop@1", "melt:arm@1", "drop:arm@x", "drop:arm@-1", "drop:arm@1:2",
                          "busoff:tool@1:x", "burst:hand@1", "delay:arm@1", "estop:arm@1", "drop:arm.@1",
                          "drop:arm@2-1", "silent:arm@1-2:0.5", "babble:arm@1:zz"}) {
    EXPECT_FALSE(parse_fault(bad, ev, error)) << bad;
    EXPECT_EQ(error.rfind("fault '", 0), 0u) << error;
  }
}

TEST(SimScenario, ExploreSectionGivesBoxBudgetAndRelease) {
  const Scenario s = parse_scenario(R"({
    "objects": [{"name": "ball", "sphere": 0.04, "pose": {"xyz": [0.5, 0.1, 0.0]}, "fixed": true}],
    "explore": {"object": "ball", "box": {"xyz": [0.5, 0.1, 0.04], "rpy": [0, 0, 1.5707963], "size": [0.1, 0.09, 0.08]},
                "steps": 500, "step_s": 0.02, "interval_steps": 50, "release_after_explore": true, "hold_s": 1.5}
  })",
                                    "x.json");
  ASSERT_TRUE(s.explore.present);
  EXPECT_DOUBLE_EQ(s.explore.step_s, 0.02);
  EXPECT_EQ(s.explore.object, "ball");
  EXPECT_NEAR(s.explore.box.translation().z(), 0.04, 1e-12);
  EXPECT_NEAR((s.explore.box.linear() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-6);
  EXPECT_NEAR(s.explore.box_size_m.y(), 0.09, 1e-12);
  EXPECT_EQ(s.explore.steps, 500u);
  EXPECT_EQ(s.explore.interval_steps, 50u);
  EXPECT_TRUE(s.explore.release_after_explore);
  EXPECT_DOUBLE_EQ(s.explore.hold_s, 1.5);
  EXPECT_FALSE(parse_scenario("{}", "y.json").explore.present);
  EXPECT_DOUBLE_EQ(
      parse_scenario(R"({"explore": {"box": {"size": [0.1, 0.1, 0.1]}}})", "z.json").explore.step_s, 0.04);
  EXPECT_NE(
      error_of(R"({"explore": {"box": {"size": [0.1, 0.1, 0.1]}, "step_s": 0}})").find("explore.step_s"),
      std::string::npos);

  EXPECT_NE(error_of(R"({"explore": {"steps": 10}})").find("explore: needs a box"), std::string::npos);
  EXPECT_NE(error_of(R"({"explore": {"box": {"size": [0.1, 0, 0.1]}}})").find("explore.box.size: edges"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"explore": {"object": "cup", "box": {"size": [0.1, 0.1, 0.1]}}})")
                .find("no object named 'cup'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"explore": {"box": {"size": [0.1, 0.1, 0.1]}, "steps": 0}})").find("explore.steps"),
            std::string::npos);
}

TEST(SimScenario, CameraObjectMarkersAreOptionalAndChecked) {
  const Scenario s = parse_scenario(R"({
    "objects": [{"name": "ball", "sphere": 0.04, "pose": {"xyz": [0.5, 0.1, 0.0]}}],
    "grasp": {"object": "ball", "pre_grasp": {}, "grasp": {}},
    "camera": {"object_markers": [[0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.06]], "object_marker_radius_m": 0.015}
  })",
                                    "x.json");
  ASSERT_EQ(s.camera.object_markers.size(), 3u);
  EXPECT_NEAR(s.camera.object_markers[2].z(), 0.06, 1e-12);
  EXPECT_DOUBLE_EQ(s.camera.object_marker_radius_m, 0.015);
  EXPECT_TRUE(parse_scenario(R"({"camera": {}})", "y.json").camera.object_markers.empty());
  EXPECT_FALSE(parse_scenario(R"({"camera": {}})", "y.json").camera.draw_arm);
  EXPECT_TRUE(parse_scenario(R"({"camera": {"draw_arm": true}})", "y.json").camera.draw_arm);
  EXPECT_NE(error_of(R"({"camera": {"draw_arm": 1}})").find("camera.draw_arm"), std::string::npos);
  EXPECT_EQ(error_of(R"({"camera": {"object_markers": [[0, 0, 0], [0, 0, 1], [1, 0, 0]]}})"),
            "x.json: camera.object_markers: needs grasp.object (the markers sit on the grasp object)");
  EXPECT_NE(
      error_of(
          R"({"objects": [{"name": "b", "sphere": 0.04}], "grasp": {"object": "b", "pre_grasp": {}, "grasp": {}},
                        "camera": {"object_markers": [[0, 0, 0], [0, 0, 1]]}})")
          .find("camera.object_markers: expected 3 offsets"),
      std::string::npos);
}

}  // namespace
}  // namespace gk::sim
