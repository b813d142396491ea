// Lockstep HIL, host side of tactile exploration: sim/scenarios/explore's ExploreHostTask runs the
// exploration supervisor over the host link against the real firmware (HandModule explorer), the emulated
// Allegro hand and the Simbody plant. The allocation guard is armed around every firmware tick.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

#include "firmware/runtime/config/config_loader.hpp"
#include "hal/protocol/candump.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/scenarios/explore/explore_report.hpp"
#include "sim/scenarios/explore/explore_session.hpp"
#include "sim/session/tick_alloc_counter.hpp"

namespace gk::explore {
namespace {

const std::string kSource = GK_SOURCE_DIR;

using AllocationCounter = sim::TickAllocationCounter;  // the allocation guard in every firmware tick

ExploreRunOptions cell_options(AllocationCounter* hooks) {
  ExploreRunOptions o;
  o.mode = ExploreMode::kFirmware;
  const fw::LoadResult lr =
      fw::load_params_file((kSource + "/config/firmware/sim-cell.json").c_str(), o.params);
  EXPECT_TRUE(lr.ok) << lr.message.data();
  o.hooks = hooks;
  o.step_s =
      0.003;  // one hand tick per control step: these runs are short (the scenarios' 0.04 s is the bench's)
  return o;
}

TEST(HilExploreHost, SphereContactsFromTheStreamLieOnTheSurfaceAndGiveFaces) {
  const sim::Scenario s = sim::load_scenario_file(kSource + "/config/scenarios/explore-sphere.json");
  AllocationCounter allocations;
  ExploreRunOptions o = cell_options(&allocations);
  const ExploreRunResult r = run_exploration(s, o);
  const nlohmann::json j = explore_json(r);

  // The sphere: radius 40 mm standing on the table at the scenario's position (world = base here).
  ASSERT_TRUE(s.plant.arm.base_pose.isApprox(Eigen::Isometry3d::Identity()));
  const Eigen::Vector3d centre = s.plant.objects[0].pose.translation() + Eigen::Vector3d(0, 0, 0.04);
  const auto& pts = r.flow->contacts().points();
  ASSERT_GE(pts.size(), 10u) << j["outcome"].dump();
  std::set<int> fingertips;
  for (const auto& c : pts) {
    EXPECT_NEAR((c.position - centre).norm(), 0.04, 0.002);
    EXPECT_GT(c.normal.dot((c.position - centre).normalized()), 0.8);  // outward
    fingertips.insert(c.fingertip);
  }
  EXPECT_GE(fingertips.size(), 2u);
  EXPECT_LT(r.ground_truth.max_abs_m, 0.002);
  // Every streamed contact up to the Stop went into the host's set (later ones are ignored).
  EXPECT_LE(r.flow->contacts().counters().received, r.contacts_streamed);
  EXPECT_GE(r.flow->contacts().counters().received, pts.size());

  // The supervisor's schedule on the link: Start at step 0, attractor updates at the interval, Stop at the
  // budget.
  ASSERT_GE(r.sent.size(), 3u);
  EXPECT_EQ(r.sent.front().kind, host::ExploreAction::Kind::kStart);
  EXPECT_EQ(r.sent.front().control_step, 0u);
  std::size_t updates = 0;
  for (const SentCommand& c : r.sent) {
    if (c.kind != host::ExploreAction::Kind::kAttractors) continue;
    ++updates;
    EXPECT_EQ(c.control_step % s.explore.interval_steps, 0u);
    EXPECT_GE(c.attractors, 1u);
    EXPECT_LE(c.attractors, 10u);
  }
  EXPECT_GE(updates, 1u);
  const auto stop = std::find_if(r.sent.begin(), r.sent.end(), [](const SentCommand& c) {
    return c.kind == host::ExploreAction::Kind::kStop;
  });
  ASSERT_NE(stop, r.sent.end());
  EXPECT_EQ(stop->control_step, s.explore.steps);
  // The firmware acted on them: it explored, and the Stop ended it.
  bool explored = false;
  for (const auto& c : r.status_changes) explored = explored || c.phase == hal::ExplorePhase::kExploring;
  EXPECT_TRUE(explored);

  // Faces from the streamed cloud; the sphere was released after exploration.
  EXPECT_GE(j["faces"].size(), 1u);
  EXPECT_FALSE(r.flow->analyses().empty());
  EXPECT_TRUE(r.outcome.released);
  EXPECT_TRUE(r.faults.empty()) << r.faults.front();
  EXPECT_EQ(allocations.allocations(), 0u);
}

TEST(HilExploreHost, BoxAffordanceIsSentForExecutionAndTheFirmwareRunsIt) {
  // A 60 x 100 x 80 mm carton; the host's set starts with a kinematic exploration of it (the firmware
  // explorer alone touches only the top face within the budget), so a valid pair exists.
  const sim::Scenario s = sim::parse_scenario(R"({
    "seed": 8,
    "robot": {"tool": "hand", "initial_q": [3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0]},
    "objects": [{"name": "carton", "box": [0.06, 0.1, 0.08], "mass_kg": 0.15, "pose": {"xyz": [0.487, 0.09, 0.0]},
                 "fixed": true}],
    "sensors": {"ft": {"force_noise_n": 0.05, "torque_noise_n_m": 0.002}, "tactile": {"force_noise_n": 0.01}},
    "devices": {"hand": {"comm_timeout_periods": 10}},
    "explore": {"object": "carton", "box": {"xyz": [0.49, 0.09, 0.045], "size": [0.08, 0.12, 0.09]},
                "steps": 600, "interval_steps": 100, "release_after_explore": true, "hold_s": 2.0}
  })",
                                              "carton.json");
  AllocationCounter allocations;
  ExploreRunOptions o = cell_options(&allocations);
  o.kinematic_prior = true;
  o.execute_timeout_s = 3.0;
  const ExploreRunResult r = run_exploration(s, o);
  const nlohmann::json j = explore_json(r, ReportOptions{false, 100});

  EXPECT_GT(r.prior_contacts, 100u);
  ASSERT_NE(r.flow->executed(), nullptr) << j["analysis"].dump();
  const host::GraspAffordance& a = *r.flow->executed();
  EXPECT_TRUE(a.valid);
  EXPECT_GE(a.score, 4.0);
  EXPECT_GE(a.fingers_used, 1);
  EXPECT_TRUE(a.fingers[3].used);  // the thumb
  // The pair is a pair of opposite side faces (x: 60 mm, or y: 100 mm apart).
  EXPECT_TRUE(std::abs(a.width_m - 0.06) < 0.006 || std::abs(a.width_m - 0.10) < 0.006) << a.width_m;
  ASSERT_GE(j["best_affordance"].get<int>(), 0);

  // Execute went out after the Stop and the settle steps, and the firmware took it up (a phase of the
  // execution, or an outcome for that command).
  const auto exec = std::find_if(r.sent.begin(), r.sent.end(), [](const SentCommand& c) {
    return c.kind == host::ExploreAction::Kind::kExecute;
  });
  ASSERT_NE(exec, r.sent.end());
  EXPECT_EQ(exec->control_step, s.explore.steps + r.flow->config().settle_steps);
  bool acted = false;
  for (const auto& c : r.status_changes) {
    acted = acted || (c.command_id == exec->id &&
                      (c.phase == hal::ExplorePhase::kApproach || c.phase == hal::ExplorePhase::kClose ||
                       c.outcome != hal::ExploreOutcome::kNone));
  }
  EXPECT_TRUE(acted) << j["status_changes"].dump();
  EXPECT_TRUE(r.outcome.released);
  const std::set<std::string> results{"held", "lost", "dropped", "not-lifted", "timeout"};
  EXPECT_TRUE(results.count(r.outcome.result)) << r.outcome.result;
  EXPECT_EQ(r.outcome.success, r.outcome.result == "held");
  EXPECT_EQ(allocations.allocations(), 0u);
}

TEST(HilExploreHost, FirmwareExplorationOfTheCartonAloneGivesSideContactsAndAValidPair) {
  // explore-box with the firmware's own contacts only (no prior), 600 control steps of 40 ms (24 s): the hand
  // slides down both x side faces without a safety fault and the host finds the +-x pair (60 mm).
  const sim::Scenario s = sim::load_scenario_file(kSource + "/config/scenarios/explore-box.json");
  AllocationCounter allocations;
  ExploreRunOptions o = cell_options(&allocations);
  o.step_s = 0.04;
  o.steps = 600;
  o.execute_timeout_s = 0.5;  // the grasp itself is tests/hil/explore_exec's
  const ExploreRunResult r = run_exploration(s, o);
  const nlohmann::json j = explore_json(r, ReportOptions{false, 100});
  EXPECT_TRUE(r.faults.empty()) << r.faults.front();
  ASSERT_TRUE(s.plant.arm.base_pose.isApprox(Eigen::Isometry3d::Identity()));
  const Eigen::Vector3d c0 =
      s.plant.objects[0].pose.translation();  // carton 60 x 100 x 80 mm on its bottom centre
  std::size_t plus_x = 0, minus_x = 0, low = 0;
  for (const auto& c : r.flow->contacts().points()) {
    const Eigen::Vector3d d = c.position - c0;
    if (std::abs(std::abs(d.x()) - 0.03) < 0.004 && std::abs(c.normal.x()) > 0.9) {
      ++(d.x() > 0 ? plus_x : minus_x);
      if (d.z() < 0.055) ++low;  // 25 mm or more down a side (the 80 mm carton)
    }
  }
  std::printf(
      "carton, firmware alone, %u steps: %zu contacts (+x %zu, -x %zu, %zu of them >= 25 mm below the top), "
      "%zu faces, "
      "reconfigurations %u/%u\n",
      r.steps, r.flow->contacts().size(), plus_x, minus_x, low, j["faces"].size(), r.small_reconfigurations,
      r.large_reconfigurations);
  EXPECT_GE(plus_x, 10u);
  EXPECT_GE(minus_x, 10u);
  EXPECT_GE(low, 5u);
  EXPECT_GE(r.small_reconfigurations, 1u);
  ASSERT_NE(r.flow->executed(), nullptr) << j["analysis"].dump();
  const host::GraspAffordance& a = *r.flow->executed();
  EXPECT_TRUE(a.valid);
  EXPECT_GE(a.score, 4.0);
  EXPECT_NEAR(a.width_m, 0.06, 0.006);
  EXPECT_EQ(allocations.allocations(), 0u);
}

TEST(HilExploreHost, LogDirWritesEveryBusAsACandumpLog) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("gk_explore_logs_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const sim::Scenario s = sim::load_scenario_file(kSource + "/config/scenarios/explore-sphere.json");
  AllocationCounter allocations;
  ExploreRunOptions o = cell_options(&allocations);
  o.duration_s = 1.5;  // bring-up and the first exploration steps
  o.log_dir = (dir / "logs").string();
  const ExploreRunResult r = run_exploration(s, o);
  EXPECT_GT(r.firmware_ticks, 0u);
  for (const char* bus : {"arm", "hand", "tool", "host"}) {
    std::ifstream in(dir / "logs" / (std::string(bus) + ".log"));
    ASSERT_TRUE(in) << bus;
    std::string line;
    std::size_t lines = 0;
    TimeNs last = 0;
    while (std::getline(in, line)) {
      proto::LogLine l;
      ASSERT_EQ(proto::parse_log_line(line, l), Status::kOk) << bus << ": " << line;
      EXPECT_STREQ(l.iface, bus);
      EXPECT_GE(l.frame.timestamp_ns, last) << line;
      last = l.frame.timestamp_ns;
      ++lines;
    }
    // The arm and the hand are driven every cycle; the host link carries at least the hand's reports.
    if (std::string(bus) != "tool") {
      EXPECT_GE(lines, 10u) << bus;
    }
  }
  EXPECT_EQ(allocations.allocations(), 0u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gk::explore
