#pragma once
// Steps shared by the gripper trial (grasp_trial.cpp) and the hand trial (hand_trial.cpp): the record's
// inputs, the cost budget and the shake test on a running session. Internal to sim/trials; not real-time
// code.

#include <Eigen/Geometry>
#include <cstdint>

#include "host/dataset/trial_record.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/plant/plant.hpp"
#include "sim/trials/grasp_trial.hpp"
#include "sim/trials/shake_test.hpp"

namespace gk::sim::trials::detail {

host::dataset::Pose to_record_pose(const Eigen::Isometry3d& t);

// A record with the identity, object and grasp inputs of a trial filled in (labels at their defaults).
host::dataset::TrialRecord start_record(const TrialObject& object, const TrialGrasp& grasp,
                                        std::uint64_t seed, host::dataset::Effector effector);

// The plant's force evaluations since construction against the trial's cap (TrialOptions::max_realizations).
class CostBudget {
 public:
  CostBudget(const Plant& plant, long long max_realizations)
      : plant_(plant), start_(plant.stats().realizations), max_(max_realizations) {}
  bool over() const { return used() > max_; }
  long long used() const { return plant_.stats().realizations - start_; }

 private:
  const Plant& plant_;
  long long start_;
  long long max_;
};

// Runs the shake test on the session while the firmware holds (the plant's gravity along the TCP axes at
// the start), then restores the gravity. Returns a bit per stage whose end found held() true.
template <class Held>
std::uint8_t run_shake_test(HilSession& session, const ShakeConfig& config, const Held& held,
                            const CostBudget& budget) {
  Plant& plant = session.sim().plant();
  const Eigen::Vector3d g0 = plant.gravity();
  const Eigen::Matrix3d axes = plant.tcp_pose().linear();
  const TimeNs start = session.sim().now();
  TimeNs next_update = start;
  std::uint8_t bits = 0;
  for (int stage = 0; stage < kShakeStages && !budget.over();) {
    const TimeNs now = session.sim().now();
    if (now >= next_update) {
      plant.set_gravity(shake_gravity(config, axes, g0, to_seconds(now - start)));
      next_update += from_seconds(config.update_s);
    }
    session.step();
    if (to_seconds(session.sim().now() - start) >= shake_stage_end_s(config, stage)) {
      if (held()) bits = static_cast<std::uint8_t>(bits | (1u << stage));
      ++stage;
    }
  }
  plant.set_gravity(g0);
  return bits;
}

}  // namespace gk::sim::trials::detail
