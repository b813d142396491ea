#pragma once
// Allegro v4 hand driver with the gripkit fingertip tactile extension (hal/protocol/allegro.hpp,
// tactile.hpp).
//
// Bring-up (the ROS v4 driver's sequence): SYSTEM_OFF, INFO request (RTR 0x200; the reply's hardware
// version picks the torque scale 1200/800), SET_PERIOD(period_ms, 0, 0) so the hand broadcasts its four
// position frames every period, then SYSTEM_ON when servo_on_at_start. No INFO reply within
// init_timeout (init_retries times) -> kFailed (HandFault::kNoInfo).
// Running: the four position frames of a cycle are collected; when all four arrived the set is
// published (last_update_ns, velocities) and the four torque frames go out at once, from the frame
// handler, so the hand's own period paces the loop. Torques are clamped to torque_limit and are zero
// while servo is off, the hand is stale or faulted. Tactile frames update one pad each. INFO is polled
// every info_poll (status: servo on, temperature faults, communication timeout).
// Staleness: no complete position set for stale_timeout; per pad, no tactile frame for
// tactile_stale_timeout. A temperature fault in the status byte latches HandFault::kTemperature.
// Reboot: an INFO reply while the position sets are stale that shows servo off although it was commanded
// on, without the communication-timeout bit (the hand answers but has forgotten its period and servo
// state), latches HandFault::kRebooted; torques stay zero and nothing is re-sent until
// fault_reset(), which clears the latch and runs the bring-up again.
// Real-time: configure() is configure-time; everything else is allocation-free and bounded.

#include <array>
#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/devices/hand.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/devices/device_link.hpp"
#include "hal/devices/frame_dispatcher.hpp"
#include "hal/protocol/allegro.hpp"

namespace gk::hal {

// Defaults are the firmware parameters' (hand.*, hal/base/param_defaults.hpp).
struct AllegroHandConfig {
  std::uint8_t device = param_defaults::hand::device_id;
  std::uint16_t period_ms = param_defaults::hand::period_ms;
  DurationNs stale_timeout_ns = ms(param_defaults::hand::stale_timeout_ms);
  DurationNs tactile_stale_timeout_ns = ms(param_defaults::hand::tactile_stale_timeout_ms);
  DurationNs init_timeout_ns = ms(param_defaults::hand::init_timeout_ms);
  std::uint8_t init_retries = 3;
  DurationNs info_poll_ns = ms(100);
  double torque_limit = param_defaults::hand::torque_limit;
  bool servo_on_at_start = true;
};

enum class HandFault : std::uint8_t { kNone = 0, kNoInfo, kTemperature, kRebooted };
const char* to_string(HandFault f);

enum class HandPhase : std::uint8_t { kInit, kWaitInfo, kRunning, kFailed };

class AllegroHand final : public Hand, public FrameSink {
 public:
  Status configure(const AllegroHandConfig& config, CanBus& bus);
  // The hand owns its bus.
  Status add_routes(FrameDispatcher& dispatcher) { return dispatcher.add_route(0, 0, *this); }

  void step(TimeNs now_ns);
  void on_frame(const CanFrame& frame, TimeNs now_ns) override;

  Status servo_on() override;
  Status servo_off() override;
  Status set_torques(const HandJoints& tau) override;
  Status fault_reset() override;
  const HandFeedback& feedback() const override { return feedback_; }
  const DeviceHealth& health() const override { return health_; }

  HandPhase phase() const { return phase_; }
  HandFault fault() const { return fault_; }
  const proto::allegro::HandInfo& info() const { return info_; }
  std::uint32_t cycles() const { return cycles_; }  // complete position sets
  std::uint32_t torque_sets_sent() const { return torque_sets_; }
  std::uint32_t partial_sets() const { return partial_sets_; }  // a finger repeated before the set completed

 private:
  void send_torques(TimeNs now);
  void on_info(const proto::allegro::HandInfo& info);
  void refresh(TimeNs now);
  Status send(const CanFrame& frame, TimeNs now);

  AllegroHandConfig config_;
  CanBus* bus_ = nullptr;
  HandPhase phase_ = HandPhase::kInit;
  HandFault fault_ = HandFault::kNone;
  TimeNs deadline_ns_ = 0;
  std::uint8_t tries_ = 0;
  bool have_info_ = false;
  proto::allegro::HandInfo info_;
  proto::allegro::TorqueScaling scaling_;
  TimeNs next_info_poll_ns_ = 0;
  bool servo_cmd_ = false;
  bool servo_pending_ = false;
  std::uint8_t mask_ = 0;
  HandJoints pending_{};  // positions of the set being collected
  HandJoints torque_cmd_{};
  Freshness positions_;
  std::array<Freshness, kHandFingers> pads_{};
  TimeNs last_set_ns_ = 0;
  bool have_set_ = false;
  bool started_ = false;
  std::uint32_t cycles_ = 0;
  std::uint32_t torque_sets_ = 0;
  std::uint32_t partial_sets_ = 0;
  HandFeedback feedback_;
  DeviceHealth health_;
};

}  // namespace gk::hal
