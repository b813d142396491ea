#pragma once
// Schunk Motion Protocol gripper driver (PG70 class; hal/protocol/smp.hpp). Shares the tool bus with
// the F/T sensor: routes 0x700|module and 0x300|module only.
//
// Bring-up: GET_STATE(period = state_period, position mode) subscribes to periodic state frames;
// running once the first state frame arrives (retried every command_timeout, command_retries times,
// then kFailed). The module must be referenced (reference()) before motion: move_pos()/move_grip()
// return kFault until the state byte reports "referenced", and while a module error is pending.
// Commands: one motion slot (REFERENCE, MOVE_POS, MOVE_GRIP; a newer one replaces the older) plus
// independent STOP and ACK slots, so a stop is never queued behind a motion. Each command is sent at
// the next step and retried on a missing acknowledgement ("OK", the MOVE_POS time, or a failure reply).
// Replies: state frames (position, state bits, error byte), impulses MOVE_BLOCKED / POS_REACHED
// (counted; flags until the next motion command), error impulses on 0x300|id (latched: error_code,
// health kFault) until ACK and its "error acknowledged" impulse.
// Limits of one-frame SMP: MOVE_POS carries only the position (a velocity needs SMP fragmentation),
// so the module moves at its configured profile speed; the requested speed is only range-checked.
// GET_STATE in one frame carries no current, so force_n is the commanded grip force while the jaws
// are blocked in MOVE_GRIP, else 0.
// Stale: no state frame for stale_timeout; the subscription is then re-sent every stale_timeout.
// Reboot: a state frame without "referenced" from a module that was referenced (and is not referencing)
// means the module restarted and lost its grip and its reference: latched as kRebooted (health kFault,
// feedback error) until ack(). The module is not re-referenced here; the firmware does it after a reset.
// Real-time: configure() is configure-time; everything else is allocation-free and bounded.

#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/devices/gripper.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/devices/device_link.hpp"
#include "hal/devices/frame_dispatcher.hpp"

namespace gk::hal {

// Defaults are the firmware parameters' (gripper.*, hal/base/param_defaults.hpp).
struct SmpGripperConfig {
  std::uint8_t module = param_defaults::gripper::module_id;
  DurationNs state_period_ns = ms(param_defaults::gripper::state_period_ms);
  DurationNs stale_timeout_ns = ms(param_defaults::gripper::stale_timeout_ms);
  DurationNs command_timeout_ns = ms(param_defaults::gripper::command_timeout_ms);
  std::uint8_t command_retries = param_defaults::gripper::command_retries;
  double force_constant_n_per_a = param_defaults::gripper::force_constant_n_per_a;
  double max_current_a = param_defaults::gripper::max_current_a;
  double max_opening_m = param_defaults::gripper::max_opening_m;
  double max_speed_m_s = param_defaults::gripper::max_speed_m_s;
};

enum class GripperFault : std::uint8_t { kNone = 0, kNoState, kModuleError, kRebooted };
const char* to_string(GripperFault f);

// What became of the last command of a slot.
enum class CommandResult : std::uint8_t { kNone, kPending, kAccepted, kRejected, kTimeout };

class SmpGripper final : public Gripper, public FrameSink {
 public:
  Status configure(const SmpGripperConfig& config, CanBus& bus);
  Status add_routes(FrameDispatcher& dispatcher);

  void step(TimeNs now_ns);
  void on_frame(const CanFrame& frame, TimeNs now_ns) override;

  Status reference() override;
  Status move_pos(double opening_m, double speed_m_s) override;
  Status move_grip(double force_n) override;
  Status stop() override;
  Status ack() override;
  const GripperFeedback& feedback() const override { return feedback_; }
  const DeviceHealth& health() const override { return health_; }

  GripperFault fault() const { return fault_; }
  bool running() const { return running_; }
  CommandResult motion_result() const { return motion_.result; }
  std::uint8_t last_reject_code() const { return last_reject_code_; }
  double last_move_time_s() const { return last_move_time_s_; }
  double commanded_current_a() const { return grip_current_a_; }

 private:
  struct Slot {
    std::uint8_t command = 0;
    double value = 0.0;
    bool queued = false;
    bool in_flight = false;
    TimeNs deadline_ns = 0;
    std::uint8_t tries = 0;
    CommandResult result = CommandResult::kNone;
  };
  void queue(Slot& slot, std::uint8_t command, double value);
  void service(Slot& slot, TimeNs now);
  bool transmit(const Slot& slot, TimeNs now);
  void complete(std::uint8_t command, CommandResult result);
  void refresh(TimeNs now);

  SmpGripperConfig config_;
  CanBus* bus_ = nullptr;
  bool running_ = false;
  bool started_ = false;
  Slot subscribe_;
  Slot stop_;
  Slot ack_;
  Slot motion_;
  GripperFault fault_ = GripperFault::kNone;
  bool error_latched_ = false;
  bool rebooted_ = false;
  bool referencing_ = false;  // reference() sent, module not yet reporting referenced
  bool grip_active_ = false;
  double grip_force_n_ = 0.0;
  double grip_current_a_ = 0.0;
  double requested_speed_m_s_ = 0.0;
  std::uint8_t last_reject_code_ = 0;
  double last_move_time_s_ = 0.0;
  Freshness state_;
  TimeNs last_state_ns_ = 0;
  TimeNs next_resubscribe_ns_ = 0;
  bool have_state_ = false;
  GripperFeedback feedback_;
  DeviceHealth health_;
};

}  // namespace gk::hal
