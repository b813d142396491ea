// Scenario and fault-spec values outside their range: one "FILE: FIELD: problem" line each.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "sim/lockstep/scenario.hpp"
#include "tests/unit/sim/lockstep/scenario_error.hpp"

namespace gk::sim {
namespace {

using test::error_of;

std::string fault_error(const char* spec) {
  FaultEvent ev;
  std::string error;
  return parse_fault(spec, ev, error) ? std::string() : error;
}

TEST(ScenarioBadInput, FaultTimesBeyondTheLongestScenarioAreRefused) {
  EXPECT_EQ(fault_error("estop@1e20"), "fault 'estop@1e20': start time beyond 1e6 s");
  EXPECT_EQ(fault_error("drop:arm@1-1e20"), "fault 'drop:arm@1-1e20': stop time beyond 1e6 s");
  EXPECT_EQ(fault_error("busoff:tool@1:1e20"), "fault 'busoff:tool@1:1e20': duration beyond 1e6 s");
  EXPECT_EQ(fault_error("estop@1:1e7"), "fault 'estop@1:1e7': duration beyond 1e6 s");
  FaultEvent ev;
  std::string error;
  ASSERT_TRUE(parse_fault("estop@1e6", ev, error)) << error;
  EXPECT_EQ(ev.start_ns, 1'000'000'000'000'000);
  // The same check in a scenario file.
  EXPECT_EQ(error_of(R"({"faults": ["estop@1e20"]})"),
            "x.json: faults[0]: fault 'estop@1e20': start time beyond 1e6 s");
}

TEST(ScenarioBadInput, SilentNeedsANode) {
  EXPECT_EQ(fault_error("silent:arm@1"), "fault 'silent:arm@1': silent needs a node: silent:BUS.NODE@TIME");
  EXPECT_EQ(fault_error("silent:arm.5@1"), "");
}

TEST(ScenarioBadInput, BabbleIdentifierWidthFollowsTheDigits) {
  EXPECT_NE(fault_error("babble:arm@1:0x800").find("an 11-bit identifier must be <= 0x7FF"),
            std::string::npos);
  EXPECT_NE(fault_error("babble:arm@1:2048").find("an 11-bit identifier must be <= 0x7FF"),
            std::string::npos);
  EXPECT_NE(fault_error("babble:arm@1:0x3FFFFFFF").find("a 29-bit identifier must be <= 0x1FFFFFFF"),
            std::string::npos);
  FaultEvent ev;
  std::string error;
  ASSERT_TRUE(parse_fault("babble:arm@1:0x7FF", ev, error)) << error;
  EXPECT_FALSE(ev.spec.babble_extended);
  ASSERT_TRUE(parse_fault("babble:arm@1:0x00000800", ev, error)) << error;
  EXPECT_TRUE(ev.spec.babble_extended);
  EXPECT_EQ(ev.spec.babble_id, 0x800u);
}

TEST(ScenarioBadInput, ObjectsMustRestOnOrAboveTheTable) {
  const std::string e =
      error_of(R"({"objects": [{"name": "b", "box": [0.1, 0.1, 0.1], "pose": {"xyz": [0.5, 0, -0.5]}}]})");
  EXPECT_EQ(e,
            "x.json: objects[0]: object 'b' reaches z = -0.5 m, below the table top 0 m (objects must rest "
            "on or above it)");
  EXPECT_NE(
      error_of(R"({"table": {"top_z": 0.2}, "objects": [{"sphere": 0.05, "pose": {"xyz": [0.5, 0, 0.1]}}]})")
          .find("below the table top 0.2 m"),
      std::string::npos);
  // On the table, above it, and a cylinder lying on its side (lowest point = centre - radius) are fine.
  EXPECT_EQ(error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1], "pose": {"xyz": [0.5, 0, 0]}},
                                     {"sphere": 0.05, "pose": {"xyz": [0.5, 0.3, 0.2]}},
                                     {"cylinder": {"radius": 0.03, "length": 0.2}, "pose": {"xyz": [0.5, -0.3, 0.03],
                                      "rpy": [1.5707963, 0, 0]}}]})"),
            "");
  EXPECT_NE(
      error_of(R"({"objects": [{"cylinder": {"radius": 0.03, "length": 0.2}, "pose": {"xyz": [0.5, 0, 0.01],
                                      "rpy": [1.5707963, 0, 0]}}]})")
          .find("below the table top"),
      std::string::npos);
  EXPECT_NE(error_of(R"({"objects": [{"builtin": "zwieback_box", "pose": {"xyz": [0.5, 0, -0.3]}}]})")
                .find("below the table top"),
            std::string::npos);
}

TEST(ScenarioBadInput, MeshFileObjectsAreReadAndCheckedWhenTheScenarioLoads) {
  const std::string wedge = std::string(GK_SOURCE_DIR) + "/config/objects/wedge.obj";
  const std::string ok = R"({"objects": [{"mesh": ")" + wedge + R"(", "mesh_scale": 0.01, "mass_kg": 0.1,
                                          "pose": {"xyz": [0.5, 0, 0.2]}}]})";
  EXPECT_EQ(error_of(ok), "");
  const std::string under = R"({"objects": [{"mesh": ")" + wedge + R"(", "mesh_scale": 0.01, "mass_kg": 0.1,
                                             "pose": {"xyz": [0.5, 0, -0.5]}}]})";
  EXPECT_NE(error_of(under).find("x.json: objects[0]: object 'object0' reaches z = "), std::string::npos)
      << error_of(under);
  // A mesh whose header lies is bad input of the scenario, named with the field.
  const std::string lying = ::testing::TempDir() + "/lying_scenario_mesh.ply";
  std::ofstream(lying) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 200000000\nproperty list uchar int vertex_indices\n"
                          "end_header\n0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_EQ(error_of(R"({"objects": [{"mesh": ")" + lying + R"(", "mass_kg": 0.1}]})"),
            "x.json: objects[0].mesh: mesh '" + lying + "': PLY declares more items than the file holds");
}

TEST(ScenarioBadInput, JointValuesMustBeWithinTheJointLimits) {
  EXPECT_EQ(error_of(R"({"robot": {"initial_q": [0, -1.57, 100, 0, 0, 0]}})"),
            "x.json: robot.initial_q[2]: beyond the joint limit +-6.283 rad");
  EXPECT_NE(
      error_of(R"({"robot": {"tool": "hand", "hand_initial_q": [0,0,0,0, 0,0,0,0, 0,0,0,0, 0.5,0,0,3]}})")
          .find("robot.hand_initial_q[15]: outside the joint limits"),
      std::string::npos);
}

TEST(ScenarioBadInput, MassesFrictionsAndPositionsMustBePhysical) {
  EXPECT_NE(error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1], "mass_kg": 0}]})")
                .find("objects[0].mass_kg: must be in"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1], "friction": 0}]})"),
            "x.json: objects[0].friction: must be > 0");
  EXPECT_EQ(
      error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1], "friction": {"mu_static": 0, "mu_dynamic": 0}}]})"),
      "x.json: objects[0].friction.mu_static: must be > 0");
  EXPECT_EQ(error_of(R"({"objects": [{"box": [0.1, 0.1, 0.1], "pose": {"xyz": [1e300, 0, 0]}}]})"),
            "x.json: objects[0].pose.xyz[0]: must be in [-100, 100] m");
  EXPECT_EQ(error_of(R"({"gravity": [0, 0, -1e300]})"), "x.json: gravity[2]: must be in [-100, 100] m/s^2");
}

}  // namespace
}  // namespace gk::sim
