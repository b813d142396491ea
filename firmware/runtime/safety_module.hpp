#pragma once
// Module shell of the safety supervisor (firmware/control/safety_supervisor.hpp).
// Each run (1 kHz, before every module it gates) it builds the supervisor's input from every device's
// health and feedback, the collision detector's bias-compensated wrench, the host link, the buses and
// the trajectory's rest state, steps the supervisor and publishes its output.
//  - Staleness: one watch slot per present device (DeviceSlot), fed with the time of the device's
//    liveness input (now - health.rx_age_ns: for the arm the worst drive's heartbeat/TPDO).
//  - A device whose health is kFault (EMCY, module error, failed bring-up, sensor status) is the
//    supervisor's external fault with the device slot as index; an F/T overload (saturated gauges) is
//    external fault kExternalFtSaturated.
//  - Reset (topic `reset`): first the device latches are cleared (arm.fault_reset(), gripper.ack(),
//    hand.fault_reset(): a rebooted hand is brought up again), then, once no device reports kFault and a
//    hand restarted by it runs again, or after reset_settle, the supervisor gets a new reset id.
//  - A grasp that ends failed for a device or input reason (GraspReason gripper fault/timeout, vision lost,
//    refinement failed, trajectory failed, step timeout) while nothing is latched, and with no fault latched
//    within unexplained_grace after it, is latched as external fault kExternalGrasp* (FaultReport
//    device_error = the GraspReason): every failed grasp comes with a fault report. Likewise an affordance
//    execution that ends lost or failed after a disturbance of the arm's or the hand's link
//    (Topics::execution_end) is latched as kExternalGraspArm / kExternalGraspHand (device_error = the
//    ExploreReason).
//  - Every newly latched supervisor fault is sent once as a FaultReport on the host link.
// Real-time safe, bounded.

#include <array>
#include <cstdint>

#include "firmware/control/safety_supervisor.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/can_bus.hpp"
#include "hal/api/devices/arm.hpp"
#include "hal/api/devices/ft_sensor.hpp"
#include "hal/api/devices/gripper.hpp"
#include "hal/api/devices/hand.hpp"
#include "hal/api/devices/host_link.hpp"

namespace gk::fw {

struct SafetyDevices {
  hal::Arm* arm = nullptr;
  hal::Gripper* gripper = nullptr;
  hal::FtSensor* ft = nullptr;
  hal::Hand* hand = nullptr;
  hal::HostLink* host = nullptr;
  std::array<hal::CanBus*, kMaxBuses> buses{};  // 0 arm, 1 hand, 2 tool, 3 host
};

class SafetyModule final : public Module {
 public:
  Status configure(const SafetyConfig& config, const SafetyDevices& devices, Topics& topics,
                   DurationNs reset_settle_ns = ms(500), DurationNs unexplained_grace_ns = ms(200));
  const char* name() const override { return "safety"; }
  void run(const Tick& tick) override;

  const SafetySupervisor& supervisor() const { return supervisor_; }
  std::uint32_t fault_reports_sent() const { return reports_sent_; }
  std::uint32_t fault_reports_dropped() const { return reports_dropped_; }

 private:
  int faulted_device(std::uint16_t* device_error) const;
  void watch_grasp_outcome(TimeNs now, std::size_t latched);
  void expect_explanation(TimeNs now, std::uint8_t index, std::uint16_t reason);

  SafetySupervisor supervisor_;
  SafetyDevices dev_;
  Topics* topics_ = nullptr;
  Subscription<ResetRequest> reset_sub_;
  Subscription<ExecutionEnd> execution_end_sub_;
  DurationNs reset_settle_ns_ = ms(500);
  bool reset_pending_ = false;
  bool hand_restarting_ = false;
  DurationNs unexplained_grace_ns_ = ms(200);
  std::uint32_t outcome_seen_id_ = 0;  // last grasp whose outcome was looked at
  bool unexplained_pending_ = false;   // a failed grasp waiting for a fault that explains it
  TimeNs unexplained_deadline_ns_ = 0;
  std::uint32_t unexplained_fault_total_ = 0;
  std::uint8_t unexplained_index_ = 0;
  std::uint16_t unexplained_reason_ = 0;
  TimeNs reset_deadline_ns_ = 0;
  std::uint32_t supervisor_reset_id_ = 0;
  std::size_t reported_ = 0;  // latched faults already reported
  std::uint32_t last_fault_total_ = 0;
  std::uint32_t reports_sent_ = 0;
  std::uint32_t reports_dropped_ = 0;
};

}  // namespace gk::fw
