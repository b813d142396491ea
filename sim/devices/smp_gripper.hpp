#pragma once
// An emulated Schunk PG70-class gripper speaking SMP (the device side of hal/protocol/smp) on the
// plant's parallel gripper. Module id 12 by default: requests on 0x50C, replies and impulses on 0x70C,
// error impulses on 0x30C. Position = jaw opening (m on the API, mm on the wire), 0 = closed.
//
//  - REFERENCE: "OK", the jaws open at the referencing speed to the open end; then referenced and a
//    POS_REACHED impulse. Every motion command before that fails with error 0xE0 (ERROR_INITIALIZE,
//    "not initialised/referenced"), as do motions while an error is latched (with that error's code).
//  - MOVE_POS p: soft limits 0..max_opening (0xD5 soft low / 0xD6 soft high); reply = time to reach
//    (trapezoid at the configured speed and acceleration); POS_REACHED impulse on arrival, MOVE_BLOCKED
//    if the jaws stall on the way.
//  - MOVE_VEL v (m/s, > 0 opens; |v| above the rated speed fails with 0xE4 too fast): "OK"; stops at
//    the soft limits 0 and max_opening, or when the jaws stall, with MOVE_BLOCKED. MOVE_CUR i (A,
//    > 0 closes, clamped to the rated current): "OK"; MOVE_BLOCKED when the jaws stall (an object or
//    an end stop), then it keeps the current.
//  - MOVE_GRIP i (A, > 0 closes inwards, < 0 grips outwards): "OK"; the jaws move at the grip speed
//    with the current limit |i| until blocked, then MOVE_BLOCKED with the position: the object width,
//    or the end stop (about 0) when nothing was gripped. The module keeps squeezing with |i| until STOP
//    or a new motion command.
//  - STOP: "OK", hold where the jaws are. ACK: "OK" then the 0x8A impulse; clears a latched error
//    (refused with 0xD9 while the emergency stop is active). EMERGENCY_STOP (0x90): latches 0xD9.
//  - GET_STATE period mode: one reply (period 0) or one every `period` s, [07 95 pos state err];
//    only the position fits one frame, so other mode bits are ignored.
//  - A latched error sends the error impulse [02 88 err] on 0x300|id at once and every
//    error_repeat_s. Unknown commands and wrong parameter lengths fail with 0xD4 (invalid phrase);
//    frames with broken SMP framing are counted and ignored.
// State byte: referenced, moving, error, brake (idle, no current), move end, position reached.

#include <cstdint>

#include "hal/protocol/smp.hpp"
#include "sim/devices/emulated_device.hpp"
#include "sim/devices/noise.hpp"

namespace gk::sim {

class Plant;

struct SmpGripperConfig {
  std::uint8_t module = 12;
  double max_velocity_m_s = 0.082;  // MOVE_POS speed (PG70 rated) and MOVE_VEL limit
  double acceleration_m_s2 = 0.32;  // MOVE_POS trapezoid (for the reply time)
  double reference_velocity_m_s = 0.04;
  double grip_velocity_m_s = 0.05;  // MOVE_GRIP approach speed
  double nominal_current_a = 2.0;   // current limit of MOVE_POS / MOVE_VEL
  double max_current_a = 3.5;       // MOVE_CUR / MOVE_GRIP clamp
  double blocked_velocity_m_s =
      0.002;  // below this for blocked_time_s (with the current at its limit) = blocked
  double blocked_time_s = 0.03;
  double position_tolerance_m = 0.0003;  // arrival
  double error_repeat_s = 15.0;
  bool start_referenced = false;
  double position_noise_m = 0.0;
  std::uint64_t seed = 0;
};

class SmpGripper final : public EmulatedDevice {
 public:
  enum class Motion : std::uint8_t { kIdle, kReference, kPosition, kVelocity, kCurrent, kGrip, kHold };

  SmpGripper(hal::CanBus& port, Plant& plant, const SmpGripperConfig& config = {});

  void power_on(TimeNs now) override;
  void step(const Tick& tick) override;
  void publish(const Tick& tick) override;
  void set_emergency_stop(bool active, TimeNs now) override;

  bool referenced() const { return referenced_; }
  Motion motion() const { return motion_; }
  std::uint8_t error() const { return error_; }
  std::uint8_t state_bits() const;
  double position_m() const;
  const SmpGripperConfig& config() const { return config_; }

 private:
  void handle(const hal::CanFrame& f, TimeNs now);
  void on_request(const proto::smp::Request& r, TimeNs now);
  bool refuse_motion(std::uint8_t command);
  void start(Motion m, TimeNs now);
  void hold_here();
  void latch_error(std::uint8_t code, TimeNs now);
  void supervise(const Tick& tick);
  void reply_ok(std::uint8_t command);
  void reply_failed(std::uint8_t command, std::uint8_t code);
  void send_state();
  void impulse_blocked();
  void impulse_reached();

  Plant& plant_;
  SmpGripperConfig config_;
  NoiseSource noise_;
  double max_opening_ = 0.069;
  bool powered_ = false;
  bool referenced_ = false;
  bool estop_ = false;
  std::uint8_t error_ = 0;
  TimeNs next_error_impulse_ = 0;
  Motion motion_ = Motion::kIdle;
  TimeNs motion_since_ = 0;
  double target_ = 0.0;        // kPosition / kReference: opening; kVelocity: rate; kCurrent/kGrip: current
  double hold_current_ = 0.0;  // kHold after a grip: keep squeezing with this current (A, > 0 closes)
  TimeNs slow_since_ = -1;
  bool move_end_ = false, position_reached_ = false;
  DurationNs state_period_ = 0;
  TimeNs next_state_ = 0;
};

}  // namespace gk::sim
