// Lockstep HIL of affordance execution (firmware/runtime/affordance_execution.hpp): the real firmware's
// HandModule on the Allegro plant, a known affordance on the explore-box carton (60 x 100 x 80 mm,
// 0.15 kg, free on the table) sent as ExploreCommand kExecute over the host link. Judged by the plant's
// ground truth as gripkit run judges it: the carton rose >= 20 mm and stayed with the hand (drift of the
// carton in the TCP frame <= 10 mm) for 2 s. Allocation guard in every firmware tick.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "host/link/vocabulary.hpp"
#include "host/tactile/affordances.hpp"
#include "sim/scenarios/explore/explore_session.hpp"

#include "host/link/host_link_client.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

constexpr double kLiftThresholdM = 0.02;
constexpr double kDriftM = 0.01;
constexpr double kHoldS = 2.0;

hal::Vec3 h(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// The host's affordance for the carton's x-face pair (as host/tactile makes it): thumb at the centre of the
// +x face, index/middle/ring spread along y on the -x face, approach from above, lift 0.1 m. Base frame
// (the arm base is the world origin in this scenario).
hal::ExploreCommand carton_affordance(const Eigen::Vector3d& centre, std::uint32_t id) {
  hal::ExploreCommand c;
  c.id = id;
  c.mode = hal::ExploreMode::kExecute;
  c.affordance.fingers[0] = {h(centre + Eigen::Vector3d(-0.03, -0.03, 0.0)), true};
  c.affordance.fingers[1] = {h(centre + Eigen::Vector3d(-0.03, 0.0, 0.0)), true};
  c.affordance.fingers[2] = {h(centre + Eigen::Vector3d(-0.03, 0.03, 0.0)), true};
  c.affordance.fingers[3] = {h(centre + Eigen::Vector3d(0.03, 0.0, 0.0)), true};
  c.affordance.approach = {0.0, 0.0, -1.0};
  c.affordance.lift_height_m = 0.1;
  return c;
}

// Sends `cmd` on the (unfixed) carton and judges it by the plant's ground truth.
struct ExecRun {
  hal::ExploreStatus status{};
  double t_held_fw = -1.0;
  double max_rise = 0.0;
  double held_s = 0.0;
  double max_plan_tick_us = 0.0;  // the hand module's worst run while planning (CostStats, steady clock)
  int plan_ticks = 0;             // hand module runs while planning
  double max_tick_us = 0.0;       // the hand module's worst run after the command (any stage)
  int runs = 0;                   // hand module runs after the command
  int slow_runs = 0;              // of those, longer than 0.5 ms
};

// Steady clock for the executive's per-module cost statistics (test code may read clocks).
struct SteadyClock final : fw::TimeSource {
  TimeNs now_ns() override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

const fw::CostStats& hand_cost(Rig& rig) {
  const fw::Executive& ex = rig.fw().executive();
  for (std::size_t i = 0; i < ex.module_count(); ++i) {
    if (std::string(ex.entry(i).module->name()) == "hand") return ex.entry(i).cost;
  }
  ADD_FAILURE() << "no hand module";
  return ex.entry(0).cost;
}

ExecRun execute_on_carton(Rig& rig,
                          const std::function<hal::ExploreCommand(const Eigen::Vector3d&)>& make_cmd) {
  ExecRun r;
  static SteadyClock clock;
  rig.session->firmware().set_time_source(&clock);
  EXPECT_EQ(rig.sim().plant().set_object_fixed("carton", false), Status::kOk);
  EXPECT_TRUE(rig.run_until([&] { return rig.fw().topics().safety.latest().allow_motion && rig.t() > 1.0; }));
  const Eigen::Isometry3d base_inv = rig.scenario.plant.arm.base_pose.inverse();
  const Eigen::Isometry3d obj0 = *rig.sim().plant().object_pose("carton");
  const Eigen::Vector3d centre = base_inv * (obj0 * Eigen::Vector3d(0.0, 0.0, 0.04));
  const hal::ExploreCommand cmd = make_cmd(centre);
  EXPECT_TRUE(rig.session->host().send(cmd));

  const double z0 = obj0.translation().z();
  double held_since = -1.0;
  Eigen::Vector3d obj_in_tcp0 = Eigen::Vector3d::Zero();
  bool firmware_held = false;
  std::uint8_t last_contacts = 0xff;
  hal::ExplorePhase last_phase = hal::ExplorePhase::kIdle;
  const fw::CostStats& cost = hand_cost(rig);
  std::uint64_t runs = cost.count();
  while (!rig.session->done()) {
    const bool planning = rig.fw().hand_module().execution().approach_stage() == fw::ApproachStage::kPlan;
    rig.step();
    if (cost.count() != runs) {  // the hand module ran in this step
      runs = cost.count();
      const double us = 1e-3 * static_cast<double>(cost.last_ns());
      r.max_tick_us = std::fmax(r.max_tick_us, us);
      ++r.runs;
      r.slow_runs += us > 500.0 ? 1 : 0;
      if (planning) {
        r.max_plan_tick_us = std::fmax(r.max_plan_tick_us, us);
        ++r.plan_ticks;
      }
    }
    const Eigen::Isometry3d obj = *rig.sim().plant().object_pose("carton");
    const double rise = obj.translation().z() - z0;
    r.max_rise = std::fmax(r.max_rise, rise);
    const Eigen::Vector3d in_tcp = rig.sim().plant().tcp_pose().inverse() * obj.translation();
    if (rise >= kLiftThresholdM) {
      if (held_since < 0.0) {
        held_since = rig.t();
        obj_in_tcp0 = in_tcp;
      } else if ((in_tcp - obj_in_tcp0).norm() > kDriftM) {
        held_since = -1.0;
      } else {
        r.held_s = std::fmax(r.held_s, rig.t() - held_since);
      }
    } else {
      held_since = -1.0;
    }
    const auto& st = rig.session->host().last_explore_status();
    if (st && st->command_id == cmd.id) {
      if (st->phase != last_phase || st->fingers_in_contact != last_contacts) {
        std::printf(
            "  t %.2f phase %s (%s) contacts %x rise %.3f\n", rig.t(), host::link::to_string(st->phase),
            fw::to_string(rig.fw().hand_module().execution().approach_stage()), st->fingers_in_contact, rise);
        last_phase = st->phase;
        last_contacts = st->fingers_in_contact;
      }
      if (st->outcome == hal::ExploreOutcome::kHeld && !firmware_held) {
        firmware_held = true;
        r.t_held_fw = rig.t();
      }
    }
    if (firmware_held && r.held_s >= kHoldS && rig.hooks.ticks() >= kMinTicks) break;
  }
  r.status = *rig.session->host().last_explore_status();
  const auto& plan = rig.fw().hand_module().execution().plan();
  std::printf(
      "carton: firmware %s (%s) at %.2f s, lift %.3f m; ground truth rise %.3f m, held %.2f s; used %d%d%d%d "
      "(dropped %x), residuals %.4f %.4f %.4f %.4f\n",
      host::link::to_string(r.status.outcome), host::link::to_string(r.status.reason), r.t_held_fw,
      r.status.lift_height_m, r.max_rise, r.held_s, plan.used[0], plan.used[1], plan.used[2], plan.used[3],
      plan.dropped, plan.residual_m[0], plan.residual_m[1], plan.residual_m[2], plan.residual_m[3]);
  std::printf(
      "hand module while planning: %d runs, worst %.0f us; after the command: %d runs, worst %.0f us, "
      "%d over 0.5 ms\n",
      r.plan_ticks, r.max_plan_tick_us, r.runs, r.max_tick_us, r.slow_runs);
  EXPECT_EQ(r.status.command_id, cmd.id);
  // The palm search is spread over several hand ticks (kPlanCandidatesPerTick candidates a tick).
  EXPECT_GE(r.plan_ticks, fw::kPlanMaxCandidates / fw::AffordanceExecution::kPlanCandidatesPerTick);
  return r;
}

TEST(HilExploreExec, CartonIsLiftedAndHeldFor2s) {
  Rig rig("explore-box", {}, 25.0, false);
  const ExecRun r = execute_on_carton(rig, [](const Eigen::Vector3d& c) { return carton_affordance(c, 50); });
  const auto& plan = rig.fw().hand_module().execution().plan();
  EXPECT_EQ(r.status.outcome, hal::ExploreOutcome::kHeld);
  EXPECT_TRUE(plan.used[3]) << "the thumb takes part";
  EXPECT_GE(r.max_rise, kLiftThresholdM);
  EXPECT_GE(r.held_s, kHoldS);
  EXPECT_EQ(rig.hooks.allocations(), 0u) << "heap allocations inside firmware ticks";
}

// The HOST's own affordance (host/tactile find_affordances on a kinematic exploration of the carton, as
// gripkit run --explore-prior kinematic starts its contact set) executed by the firmware.
TEST(HilExploreExec, HostAffordanceOnTheCartonIsHeld) {
  const sim::Scenario s = sim::load_scenario("explore-box");
  explore::ExploreRunOptions o;
  o.mode = explore::ExploreMode::kKinematic;
  const explore::ExploreRunResult k = explore::run_exploration(s, o);
  const host::GraspAffordance* a = k.flow->executed();
  ASSERT_NE(a, nullptr) << "the kinematic exploration gives an executable pair";
  std::printf("host affordance: %d fingers on the larger face, approach %.2f %.2f %.2f\n", a->fingers_used,
              a->approach.x(), a->approach.y(), a->approach.z());
  EXPECT_GE(a->fingers_used, 2) << "at least two fingers on the larger face";
  const host::GraspAffordance aff = *a;
  Rig rig("explore-box", {}, 25.0, false);
  const ExecRun r = execute_on_carton(rig, [&aff](const Eigen::Vector3d&) {
    hal::ExploreCommand c;
    c.id = 60;
    c.mode = hal::ExploreMode::kExecute;
    for (std::size_t f = 0; f < hal::kHandFingers; ++f) {
      c.affordance.fingers[f] = {h(aff.fingers[f].position), aff.fingers[f].used};
    }
    c.affordance.approach = h(aff.approach.normalized());
    c.affordance.lift_height_m = 0.1;
    return c;
  });
  EXPECT_EQ(r.status.outcome, hal::ExploreOutcome::kHeld);
  EXPECT_GE(r.max_rise, kLiftThresholdM);
  EXPECT_GE(r.held_s, kHoldS);
  EXPECT_EQ(rig.hooks.allocations(), 0u) << "heap allocations inside firmware ticks";
}

}  // namespace
}  // namespace gk::hiltest
