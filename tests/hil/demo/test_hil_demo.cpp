// gripkit demo's path for the zwieback box, end to end in lockstep HIL: the plant's box seen by the head
// camera (noise), decomposed, planned (pick, PG70 69 mm, UR5 reachability), sent as a GraspCommand over the
// host link, executed by the real firmware against the emulated devices and the Simbody plant.
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "firmware/runtime/config/config_loader.hpp"
#include "sim/scenarios/demo/demo_session.hpp"
#include "sim/session/tick_alloc_counter.hpp"

namespace {

using GuardHooks = gk::sim::TickAllocationCounter;  // the allocation guard in every firmware tick

TEST(HilDemo, ZwiebackBoxIsPlannedFromTheSensorViewLiftedAndStable) {
  gk::demo::DemoOptions o;
  const std::string cell = std::string(GK_SOURCE_DIR) + "/config/firmware/sim-cell.json";
  const gk::fw::LoadResult loaded = gk::fw::load_params_file(cell.c_str(), o.params);
  ASSERT_TRUE(loaded.ok) << loaded.message.data();
  GuardHooks hooks;
  o.hooks = &hooks;
  const gk::demo::DemoObject* box = gk::demo::find_demo_object("zwieback");
  ASSERT_NE(box, nullptr);

  const gk::demo::DemoResult r = gk::demo::run_demo_object(*box, o);
  SCOPED_TRACE(gk::demo::summary_line(r));
  SCOPED_TRACE(r.report.dump());

  // Perception and planning produced a plan from the view (not from the scenario).
  EXPECT_GT(r.points, 1000u);
  EXPECT_GE(r.leaves, 1u);
  EXPECT_GT(r.hypotheses, 0u);
  EXPECT_GT(r.valid, 0u);
  ASSERT_FALSE(r.commands.empty());
  const auto& best = r.report["plan"]["best"];
  ASSERT_TRUE(best.is_object());
  // The 55 mm side goes between the jaws (the 105 mm height and the 175 mm length do not fit 69 mm).
  EXPECT_NEAR(best["object_width"].get<double>(), 0.055, 0.008);

  // The command sent is a hypothesis whose replayed motion (pre-grasp joint move, approach) is clear.
  bool sent_clear = false;
  for (const auto& c : r.report["path_checks"]) {
    if (c["hypothesis"].get<int>() == r.commands.front().hypothesis) sent_clear = c["clear"].get<bool>();
  }
  EXPECT_TRUE(sent_clear);

  // The firmware executed the host's command: the outcome it reports over the host link, and the plant's
  // ground truth (lifted by the sequencer's 0.10 m, still held after home).
  EXPECT_EQ(r.outcome, "stable") << r.reason;
  EXPECT_TRUE(r.picked) << r.failure;
  EXPECT_GT(r.lift_m, 0.08);
  EXPECT_GT(r.final_rise_m, gk::demo::kMinFinalRiseM);

  // The convention host/grasp -> GraspCommand -> firmware -> plant: at the close the plant's TCP is on the
  // planned grasp and its jaw axis along the planned closing direction.
  const auto& hil = r.report["hil"];
  ASSERT_TRUE(hil["tcp_error_at_close_m"].is_number());
  EXPECT_LT(hil["tcp_error_at_close_m"].get<double>(), 0.01);
  EXPECT_LT(hil["jaw_axis_error_at_close_deg"].get<double>(), 3.0);

  // The firmware never allocated in a tick.
  EXPECT_GT(hooks.ticks(), 5000u);
  EXPECT_EQ(hooks.allocations(), 0u);
}

}  // namespace
