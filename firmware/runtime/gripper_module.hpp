#pragma once
// Module shell of the gripper force-stop logic (firmware/control/force_stop.hpp) on the SMP Gripper
// device. Inputs from Gripper::feedback() (opening, jaw velocity, force, impulses detected as changes of
// the impulse counters, valid while the device is operational and referenced); the force-stop intent
// becomes exactly one device command per intent change (kMoveGrip -> move_grip, kOpen -> move_pos,
// kStop -> stop, kHold -> nothing: the module holds after MOVE_BLOCKED). A command the device refuses
// (not referenced yet, error pending) is retried at the next run.
// With auto_reference the module references the gripper when it first reports operational and
// unreferenced, and again after it lost its reference (a module reboot, which the driver latches as a
// fault): then only once the supervisor allows motion again, after the host's reset.
// Rate: the gripper rate group, before the gripper driver's step. Real-time safe, O(1).

#include <cstdint>

#include "firmware/control/force_stop.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/devices/gripper.hpp"

namespace gk::fw {

class GripperModule final : public Module {
 public:
  Status configure(const ForceStopConfig& config, hal::Gripper& gripper, Topics& topics, bool auto_reference);
  const char* name() const override { return "gripper"; }
  void run(const Tick& tick) override;

  const ForceStop& force_stop() const { return force_stop_; }
  std::uint32_t commands_sent() const { return commands_sent_; }
  std::uint32_t commands_refused() const { return commands_refused_; }
  bool reference_requested() const { return reference_requested_; }
  std::uint32_t references_sent() const { return references_sent_; }

 private:
  Status apply(const GripperIntent& intent);

  ForceStop force_stop_;
  hal::Gripper* gripper_ = nullptr;
  Topics* topics_ = nullptr;
  bool auto_reference_ = true;
  bool reference_requested_ = false;  // sent, module not yet referenced
  bool was_referenced_ = false;
  std::uint32_t references_sent_ = 0;
  std::uint32_t applied_seq_ = 0;
  std::uint32_t blocked_events_ = 0;
  std::uint32_t reached_events_ = 0;
  std::uint32_t commands_sent_ = 0;
  std::uint32_t commands_refused_ = 0;
};

}  // namespace gk::fw
