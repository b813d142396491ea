#pragma once
// Shared rig of the lockstep HIL tests (tests/hil/*): a HilSession (real firmware + emulated devices +
// Simbody plant, the host script commanding over the host link) with the allocation guard armed around
// every firmware tick after configure, the cell's firmware parameters (config/firmware/sim-cell.json,
// as gripkit run uses them), and ground-truth probes of the plant.
// Every run is at least 10,000 ticks (kMinTicks): runs continue after the outcome (holding) to get there.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "firmware/runtime/config/config_loader.hpp"
#include "firmware/runtime/fault_codes.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/session/tick_alloc_counter.hpp"
#include "tests/support/alloc_guard.hpp"

namespace gk::hiltest {

inline constexpr std::uint64_t kMinTicks = 10'000;

// The allocation guard in every firmware tick.
using GuardHooks = sim::TickAllocationCounter;

inline fw::Params cell_params() {
  fw::Params p;
  const std::string path = std::string(GK_SOURCE_DIR) + "/config/firmware/sim-cell.json";
  const fw::LoadResult r = fw::load_params_file(path.c_str(), p);
  EXPECT_TRUE(r.ok) << r.message.data();
  return p;
}

struct Rig {
  // `faults`: gripkit run fault specs added to the scenario.
  explicit Rig(const std::string& scenario_name, std::initializer_list<const char*> faults = {},
               double duration_s = 10.0, bool grasp = true,
               std::optional<std::uint64_t> seed = std::nullopt) {
    scenario = sim::load_scenario(scenario_name);
    sim::HilOptions o;
    o.params = cell_params();
    for (const char* f : faults) {
      std::string error;
      std::vector<std::string> reserved;
      EXPECT_TRUE(sim::add_fault(scenario, f, o.corruptions, reserved, error)) << error;
    }
    o.duration_s = duration_s;
    o.stop_at_outcome = false;  // hold on to the end: every run is >= kMinTicks
    o.grasp = grasp;
    o.hooks = &hooks;
    o.sim.seed = seed;
    session = std::make_unique<sim::HilSession>(scenario, o);
  }

  void step() { session->step(); }
  // Steps until `pred` or the end; true when `pred` held.
  template <typename Pred>
  bool run_until(Pred pred) {
    while (!session->done()) {
      step();
      if (pred()) return true;
    }
    return false;
  }
  sim::HilResult finish() {
    while (!session->done()) step();
    return session->result();
  }

  sim::Simulator& sim() { return session->sim(); }
  const fw::Firmware& fw() { return session->firmware(); }
  double t() { return to_seconds(sim().now()); }
  fw::SequencerPhase phase() { return fw().topics().sequencer.latest().phase; }
  fw::SafetyState safety() { return fw().topics().safety.latest().state; }
  double object_z(const char* name) {
    const auto p = sim().plant().object_pose(name);
    return p ? p->translation().z() : NAN;
  }
  Eigen::Vector3d tcp() { return sim().plant().tcp_pose().translation(); }
  double joint_sum_abs_velocity() {
    double s = 0;
    for (int j = 0; j < 6; ++j) s += std::fabs(sim().plant().joint_velocity(j));
    return s;
  }

  sim::Scenario scenario;
  GuardHooks hooks;
  std::unique_ptr<sim::HilSession> session;
};

// The common end-of-run checks: enough ticks, every firmware tick counted, no heap use in any.
inline void expect_long_clean_run(const Rig& rig, const sim::HilResult& r) {
  EXPECT_GE(r.ticks, kMinTicks);
  EXPECT_EQ(rig.hooks.ticks(), r.ticks);
  EXPECT_EQ(rig.hooks.allocations(), 0u) << "heap allocations inside firmware ticks";
  EXPECT_TRUE(test::malloc_is_counted() || rig.hooks.allocations() == 0u);
}

}  // namespace gk::hiltest
