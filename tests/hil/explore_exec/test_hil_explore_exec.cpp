// Lockstep HIL of affordance execution (firmware/runtime/affordance_execution.hpp): the real firmware's
// HandModule on the Allegro plant, a known affordance on the explore-box carton (60 x 100 x 80 mm,
// 0.15 kg, free on the table) sent as ExploreCommand kExecute over the host link. Judged by the plant's
// ground truth as gripkit run judges it: the carton rose >= 20 mm and stayed with the hand (drift of the
// carton in the TCP frame <= 10 mm) for 2 s. Allocation guard in every firmware tick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sim/lockstep/host_link_client.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

constexpr double kLiftThresholdM = 0.02;
constexpr double kDriftM = 0.01;
constexpr double kHoldS = 2.0;

hal::Vec3 h(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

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

TEST(HilExploreExec, CartonIsLiftedAndHeldFor2s) {
  Rig rig("explore-box", {}, 25.0, false);
  ASSERT_EQ(rig.sim().plant().set_object_fixed("carton", false), Status::kOk);
  ASSERT_TRUE(rig.run_until([&] { return rig.fw().topics().safety.latest().allow_motion && rig.t() > 1.0; }));
  const Eigen::Isometry3d base_inv = rig.scenario.plant.arm.base_pose.inverse();
  const Eigen::Isometry3d obj0 = *rig.sim().plant().object_pose("carton");
  const Eigen::Vector3d centre = base_inv * (obj0 * Eigen::Vector3d(0.0, 0.0, 0.04));
  ASSERT_TRUE(rig.session->host().send(carton_affordance(centre, 50)));

  const double z0 = obj0.translation().z();
  double held_s = 0.0;
  double max_rise = 0.0;
  double held_since = -1.0;
  Eigen::Vector3d obj_in_tcp0 = Eigen::Vector3d::Zero();
  bool firmware_held = false;
  double t_held_fw = -1.0;
  while (!rig.session->done()) {
    rig.step();
    const Eigen::Isometry3d obj = *rig.sim().plant().object_pose("carton");
    const double rise = obj.translation().z() - z0;
    max_rise = std::fmax(max_rise, rise);
    const Eigen::Vector3d in_tcp = rig.sim().plant().tcp_pose().inverse() * obj.translation();
    if (rise >= kLiftThresholdM) {
      if (held_since < 0.0) {
        held_since = rig.t();
        obj_in_tcp0 = in_tcp;
      } else if ((in_tcp - obj_in_tcp0).norm() > kDriftM) {
        held_since = -1.0;
      } else {
        held_s = std::fmax(held_s, rig.t() - held_since);
      }
    } else {
      held_since = -1.0;
    }
    const auto& st = rig.session->host().last_explore_status();
    if (st && st->command_id == 50 && st->outcome == hal::ExploreOutcome::kHeld && !firmware_held) {
      firmware_held = true;
      t_held_fw = rig.t();
    }
    if (firmware_held && held_s >= kHoldS && rig.hooks.ticks() >= kMinTicks) break;
  }
  const hal::ExploreStatus st = *rig.session->host().last_explore_status();
  const auto& plan = rig.fw().hand_module().execution().plan();
  std::printf("carton: firmware %s (%s) at %.2f s, lift %.3f m; ground truth rise %.3f m, held %.2f s; used %d%d%d%d "
              "(dropped %x), residuals %.4f %.4f %.4f %.4f\n",
              sim::to_string(st.outcome), sim::to_string(st.reason), t_held_fw, st.lift_height_m, max_rise, held_s,
              plan.used[0], plan.used[1], plan.used[2], plan.used[3], plan.dropped, plan.residual_m[0], plan.residual_m[1],
              plan.residual_m[2], plan.residual_m[3]);
  EXPECT_EQ(st.command_id, 50u);
  EXPECT_EQ(st.outcome, hal::ExploreOutcome::kHeld);
  EXPECT_TRUE(plan.used[3]) << "the thumb takes part";
  EXPECT_GE(max_rise, kLiftThresholdM);
  EXPECT_GE(held_s, kHoldS);
  EXPECT_EQ(rig.hooks.allocations(), 0u) << "heap allocations inside firmware ticks";
}

}  // namespace
}  // namespace gk::hiltest
