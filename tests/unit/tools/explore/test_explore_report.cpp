// sim/scenarios/explore: the object surface (ground truth and kinematic surface), the wire form of the flow's
// actions, and the exploration report's JSON and PNG on kinematic runs of the explore scenarios.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "sim/lockstep/scenario.hpp"
#include "sim/plant/objects.hpp"
#include "sim/scenarios/explore/explore_plot.hpp"
#include "sim/scenarios/explore/explore_report.hpp"
#include "sim/scenarios/explore/explore_session.hpp"
#include "sim/scenarios/explore/explore_task.hpp"
#include "sim/scenarios/explore/object_surface.hpp"

namespace gk::explore {
namespace {

using json = nlohmann::json;
const std::string kDir = std::string(GK_SOURCE_DIR) + "/config/scenarios";

TEST(ObjectSurface, DistancesOfSphereBoxAndReceiverParts) {
  const Eigen::Isometry3d at(Eigen::Translation3d(0.5, 0.1, 0.0));
  sim::ObjectConfig ball =
      sim::make_builtin_object(sim::BuiltinObject::kBall, at);  // r 32.5 mm, centre z 32.5 mm
  const ObjectSurface s(ball, ball.pose, Eigen::Isometry3d::Identity());
  Eigen::Vector3d c, n;
  EXPECT_NEAR(s.distance(Eigen::Vector3d(0.55, 0.1, 0.0325), &c, &n), 0.05 - 0.0325, 1e-12);
  EXPECT_NEAR(n.x(), 1.0, 1e-12);
  EXPECT_NEAR(c.x(), 0.5325, 1e-12);
  EXPECT_NEAR(s.distance(Eigen::Vector3d(0.5, 0.1, 0.0325), &c, &n), -0.0325, 1e-12);
  // A frame shift: the same point in a frame 1 m along x.
  const ObjectSurface shifted(ball, ball.pose, Eigen::Isometry3d(Eigen::Translation3d(-1.0, 0.0, 0.0)));
  EXPECT_NEAR(shifted.distance(Eigen::Vector3d(-0.45, 0.1, 0.0325), &c, &n), 0.0175, 1e-12);

  const sim::ObjectConfig box = sim::make_box_object("b", Eigen::Vector3d(0.06, 0.1, 0.08), 0.2, at);
  const ObjectSurface bs(box, box.pose, Eigen::Isometry3d::Identity());
  EXPECT_NEAR(bs.distance(Eigen::Vector3d(0.5, 0.1, 0.1), &c, &n), 0.02, 1e-12);  // above the top face
  EXPECT_NEAR(n.z(), 1.0, 1e-12);
  EXPECT_NEAR(bs.distance(Eigen::Vector3d(0.52, 0.1, 0.04), &c, &n), -0.01,
              1e-12);  // inside, nearest +x face
  EXPECT_NEAR(n.x(), 1.0, 1e-12);
  EXPECT_NEAR(bs.bounds().max().z(), 0.08, 1e-12);

  // Receiver: the handle's top at z = 0.06, the cups' far ends at x = +-0.112.
  const sim::ObjectConfig rec = sim::make_builtin_object(sim::BuiltinObject::kReceiver, at);
  const ObjectSurface rs(rec, rec.pose, Eigen::Isometry3d::Identity());
  EXPECT_NEAR(rs.distance(Eigen::Vector3d(0.5, 0.1, 0.07), &c, &n), 0.01, 1e-9);
  EXPECT_NEAR(rs.distance(Eigen::Vector3d(0.5 + 0.112, 0.1, 0.022), &c, &n), 0.0, 1e-9);
  EXPECT_GT(rs.distance(Eigen::Vector3d(0.5 + 0.122, 0.1, 0.022), &c, &n), 0.009);
}

TEST(ExploreTask, FlowActionsBecomeExploreCommands) {
  host::ExploreAction start;
  start.kind = host::ExploreAction::Kind::kStart;
  start.id = 4;
  start.box.centre_m = Eigen::Vector3d(0.5, 0.1, 0.05);
  start.box.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  start.box.size_m = Eigen::Vector3d(0.1, 0.2, 0.3);
  hal::ExploreCommand c = to_explore_command(start);
  EXPECT_EQ(c.id, 4u);
  EXPECT_EQ(c.mode, hal::ExploreMode::kStart);
  EXPECT_DOUBLE_EQ(c.box.pose.position_m[2], 0.05);
  EXPECT_NEAR(c.box.pose.orientation_wxyz[0], std::cos(0.25), 1e-12);
  EXPECT_NEAR(c.box.pose.orientation_wxyz[3], std::sin(0.25), 1e-12);
  EXPECT_DOUBLE_EQ(c.box.size_m[1], 0.2);

  host::ExploreAction att;
  att.kind = host::ExploreAction::Kind::kAttractors;
  for (int i = 0; i < 40; ++i) att.attractors.emplace_back(0.001 * i, 0.0, 0.1);
  c = to_explore_command(att);
  EXPECT_EQ(c.mode, hal::ExploreMode::kAttractors);
  EXPECT_EQ(c.count, hal::kMaxAttractors);  // clipped to the message's capacity
  EXPECT_DOUBLE_EQ(c.attractors_m[31][0], 0.031);

  host::ExploreAction ex;
  ex.kind = host::ExploreAction::Kind::kExecute;
  ex.affordance.fingers[0] = {Eigen::Vector3d(0.5, 0.14, 0.05), true};
  ex.affordance.fingers[2] = {Eigen::Vector3d(0.5, 0.06, 0.05), false};
  ex.affordance.fingers[3] = {Eigen::Vector3d(0.53, 0.1, 0.05), true};
  ex.affordance.approach = Eigen::Vector3d(0.0, 0.0, -2.0);
  ex.lift_height_m = 0.08;
  c = to_explore_command(ex);
  EXPECT_EQ(c.mode, hal::ExploreMode::kExecute);
  EXPECT_TRUE(c.affordance.fingers[0].used);
  EXPECT_FALSE(c.affordance.fingers[2].used);
  EXPECT_DOUBLE_EQ(c.affordance.fingers[3].position_m[0], 0.53);
  EXPECT_DOUBLE_EQ(c.affordance.approach[2], -1.0);  // unit
  EXPECT_DOUBLE_EQ(c.affordance.lift_height_m, 0.08);

  host::ExploreAction stop;
  stop.kind = host::ExploreAction::Kind::kStop;
  EXPECT_EQ(to_explore_command(stop).mode, hal::ExploreMode::kStop);
}

void check_report_shape(const json& j, const ExploreRunResult& r) {
  EXPECT_EQ(j["mode"], "kinematic");
  ASSERT_TRUE(j["contacts"].is_object());
  EXPECT_EQ(j["contacts"]["count"].get<std::size_t>(), r.flow->contacts().size());
  ASSERT_EQ(j["contacts"]["points"].size(), r.flow->contacts().size());
  for (const auto& p : j["contacts"]["points"]) {
    ASSERT_EQ(p.size(), 7u);
    const double nn = std::hypot(p[3].get<double>(), p[4].get<double>(), p[5].get<double>());
    EXPECT_NEAR(nn, 1.0, 0.1);
    EXPECT_LE(p[6].get<int>(), 3);
  }
  ASSERT_TRUE(j["faces"].is_array());
  for (const auto& f : j["faces"]) {
    EXPECT_GT(f["area_m2"].get<double>(), 0.0);
    EXPECT_GE(f["points"].get<int>(), 6);
  }
  ASSERT_TRUE(j["affordances"].is_array());
  for (const auto& a : j["affordances"]) {
    const auto& f = a["filters"];
    const double sum = f["parallelism"].get<double>() + f["size"].get<double>() +
                       f["visibility"].get<double>() + f["distance"].get<double>();
    EXPECT_NEAR(a["score"].get<double>(), sum, 1e-9);
    EXPECT_EQ(a["valid"].get<bool>(), sum >= 4.0);
    ASSERT_EQ(a["fingers"].size(), 4u);
    EXPECT_EQ(a["fingers"][3]["name"], "thumb");
    EXPECT_LT(a["thumb_face"].get<std::size_t>(), j["faces"].size());
  }
  EXPECT_TRUE(j["reconfigurations"].contains("small"));
  EXPECT_TRUE(j["reconfigurations"].contains("large"));
  ASSERT_FALSE(j["commands"].empty());
  EXPECT_EQ(j["commands"][0]["kind"], "start");
  EXPECT_EQ(j["commands"][0]["step"], 0);
  for (const auto& u : j["attractor_updates"]) {
    EXPECT_EQ(u["step"].get<std::uint64_t>() % 100, 0u);
    EXPECT_LE(u["attractors"].size(), 10u);
  }
  const std::set<std::string> results{"not-executed", "no-affordance", "rejected"};
  EXPECT_TRUE(results.count(j["outcome"]["result"].get<std::string>())) << j["outcome"]["result"];
  EXPECT_FALSE(j["outcome"]["success"].get<bool>());  // nothing is lifted without the plant
}

TEST(ExploreReport, KinematicSphereRunGivesContactsOnTheSurfaceAndAWellFormedReport) {
  sim::Scenario s = sim::load_scenario_file(kDir + "/explore-sphere.json");
  ExploreRunOptions o;
  o.mode = ExploreMode::kKinematic;
  o.steps = 1200;
  const ExploreRunResult r = run_exploration(s, o);
  EXPECT_EQ(r.steps, 1200u);
  EXPECT_EQ(r.steps_run, 1200u);
  ASSERT_GE(r.flow->contacts().size(), 50u);
  EXPECT_EQ(r.ground_truth.checked, r.flow->contacts().size());
  EXPECT_LT(r.ground_truth.max_abs_m, 1e-6);  // the kinematic contacts are surface points
  const json j = explore_json(r);
  check_report_shape(j, r);
  // Every contact lies on the 40 mm sphere (centre 40 mm above the table at the scenario's position).
  for (const auto& p : j["contacts"]["points"]) {
    const Eigen::Vector3d x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    EXPECT_NEAR((x - Eigen::Vector3d(0.487, 0.09, 0.04)).norm(), 0.04, 1e-6);
  }
  const json small = explore_json(r, ReportOptions{false, 3});
  EXPECT_TRUE(small["contacts"]["points"].empty());
  EXPECT_LE(small["affordances"].size(), 3u);
}

TEST(ExploreReport, KinematicBoxRunChoosesAnExecutableAffordance) {
  sim::Scenario s = sim::parse_scenario(R"({
    "robot": {"tool": "hand", "initial_q": [3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0]},
    "objects": [{"name": "carton", "box": [0.06, 0.1, 0.08], "pose": {"xyz": [0.487, 0.09, 0.0]}, "fixed": true}],
    "explore": {"object": "carton", "box": {"xyz": [0.495, 0.085, 0.045], "size": [0.08, 0.12, 0.09]}}
  })",
                                        "box.json");
  ExploreRunOptions o;
  o.mode = ExploreMode::kKinematic;
  const ExploreRunResult r = run_exploration(s, o);
  const json j = explore_json(r);
  check_report_shape(j, r);
  ASSERT_NE(r.flow->executed(), nullptr) << j["analysis"].dump();
  const int best = j["best_affordance"].get<int>();
  ASSERT_GE(best, 0);
  const auto& a = j["affordances"][static_cast<std::size_t>(best)];
  EXPECT_TRUE(a["executable"].get<bool>());
  EXPECT_GE(a["score"].get<double>(), 4.0);
  EXPECT_EQ(j["outcome"]["result"], "not-executed");
  EXPECT_EQ(j["commands"].back()["kind"], "execute");

  const std::string png = (std::filesystem::temp_directory_path() / "gk_test_explore.png").string();
  std::string error;
  ASSERT_TRUE(write_explore_png(r, png, "box", &error)) << error;
  EXPECT_GT(std::filesystem::file_size(png), 5000u);
  std::filesystem::remove(png);
  EXPECT_FALSE(write_explore_png(r, "/nonexistent-dir/x.png", "box", &error));
  EXPECT_NE(error.find("/nonexistent-dir/x.png"), std::string::npos);
}

TEST(ExploreSession, PlacingTheObjectMovesItsBoxAndAScenarioWithoutExploreIsRefused) {
  sim::Scenario s = sim::load_scenario_file(kDir + "/explore-receiver.json");
  const Eigen::Vector3d box0 = s.explore.box.translation();
  const Eigen::Vector3d obj0 = s.plant.objects[0].pose.translation();
  Eigen::Isometry3d to = Eigen::Isometry3d::Identity();
  to.translation() = obj0 + Eigen::Vector3d(0.0, 0.05, 0.0);
  to.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  place_explored_object(s, to);
  const Eigen::Vector3d d0 = box0 - obj0;
  const Eigen::Vector3d d1 = s.explore.box.translation() - s.plant.objects[0].pose.translation();
  EXPECT_NEAR(d1.x(), -d0.y(), 1e-12);
  EXPECT_NEAR(d1.y(), d0.x(), 1e-12);
  EXPECT_NEAR((s.explore.box.linear() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);

  const sim::Scenario none = sim::load_scenario_file(kDir + "/pick-box.json");
  EXPECT_THROW(run_exploration(none, ExploreRunOptions{}), sim::ScenarioError);
}

}  // namespace
}  // namespace gk::explore
