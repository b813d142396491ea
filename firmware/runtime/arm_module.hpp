#pragma once
// Module shell of the arm: the trajectory generator (firmware/control/trajectory.hpp, with its DLS IK)
// turns the sequencer's motion requests into CSP targets for the Arm device.
//  - Measured joints from Arm::feedback(); valid once a full TPDO set arrived and not stale.
//  - Streamed joint velocity from Topics::arm_stream (followed only while no move request runs; stale
//    after kStreamFreshPeriods periods).
//  - Trajectory stop (level) = safety stop_request, or drives not operational.
//  - Targets go to the arm only while every drive is Operation Enabled; while not, the generator is
//    re-aligned to the measured position whenever it holds, so enabling never jumps.
//  - Drives are enabled while the supervisor allows motion and the arm device is operational (after
//    the supervisor's reset); they are not disabled on a fault: the controlled stop, then hold, keeps
//    them powered and holding.
// Rate: the arm rate group (SYNC rate), before the arm driver's step. Real-time safe (bounded IK).

#include "firmware/control/trajectory.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/devices/arm.hpp"

namespace gk::fw {

class ArmModule final : public Module {
 public:
  Status configure(const TrajectoryConfig& config, hal::Arm& arm, Topics& topics);
  const char* name() const override { return "arm"; }
  void run(const Tick& tick) override;

  const Trajectory& trajectory() const { return trajectory_; }
  std::uint32_t enable_requests() const { return enable_requests_; }

 private:
  Trajectory trajectory_;
  hal::Arm* arm_ = nullptr;
  Topics* topics_ = nullptr;
  bool was_operational_ = false;
  std::uint32_t enable_requests_ = 0;
};

}  // namespace gk::fw
