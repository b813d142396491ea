#pragma once
// An emulated CiA 301/402 servo drive on one arm joint (the device side of hal/protocol/cia301 and
// cia402). Nodes 3..8 drive arm joints 0..5 by default (joint 1 = node 3).
//
// CiA 301 (communication):
//  - NMT: power on -> boot-up message (0x700+n, 0x00) -> pre-operational. Start -> operational,
//    stop -> stopped, enter pre-operational, reset node (application + communication objects back to
//    their defaults, 402 state machine restarts, new boot-up), reset communication (communication
//    objects only, new boot-up). Broadcast (node 0) and addressed commands.
//  - Heartbeat producer 0x700+n with the NMT state at the 0x1017 period (default 100 ms, 0 = off).
//  - EMCY 0x080+n on every fault (error code, error register 0x1001) and an "error reset" EMCY (code
//    0) when a fault reset clears it; EMCY 0x8210 for an RPDO that is too short. Not sent when stopped.
//  - Expedited SDO server (pre-operational and operational), see object_dictionary.hpp for the aborts.
//  - RPDO1 0x200+n (controlword u16 + target position i32): latched on reception, applied on the next
//    SYNC (transmission type 0..240; 254/255 apply at once). TPDO1 0x180+n (statusword + position
//    actual) on every n-th SYNC (0x1800 sub 2, default 1), after the RPDO was applied. PDOs only when
//    operational. The mapping (0x1600/0x1A00) is fixed: writing the same entries is accepted (bit 31 of
//    the COB-ID and sub 0 may be toggled as in a remap), other entries abort 0x06040041.
// CiA 402 (device):
//  - Power states NotReadyToSwitchOn -> (self test) SwitchOnDisabled -> ReadyToSwitchOn -> SwitchedOn ->
//    OperationEnabled, QuickStopActive, FaultReactionActive -> Fault; transitions by the device control
//    commands of the controlword (SDO 0x6040 at once, RPDO on SYNC); fault reset on the rising edge of
//    bit 7 (refused while the cause persists, e.g. an emergency stop).
//  - Consumer heartbeat 0x1016:01 (node << 16 | ms, 0 = off): once the first heartbeat of that node
//    arrived, a gap longer than the time gives EMCY 0x8130 and the abort-connection reaction (0x6007).
//  - After its port recovered from bus-off the drive sends EMCY 0x8140.
//  - Modes: 0x6060 accepts 0 (none), 1 (profile position) and 8 (cyclic synchronous position); others
//    abort 0x06090030. 0x6061 shows the active mode.
//  - CSP: the target of each SYNC is interpolated linearly over the interpolation period (0x60C2 when
//    set, else the measured SYNC interval); a PD with velocity feed-forward and gravity compensation
//    runs at the tick rate (the plant step rate) and sets a joint torque clamped to the plant's limit.
//  - PP: a rising edge of controlword bit 4 takes 0x607A (relative to the last target with bit 6) and
//    sets statusword bit 12 until bit 4 falls; a trapezoidal profile (0x6081 velocity, 0x6083/0x6084
//    acceleration/deceleration) runs to it; bit 10 = arrived within 0x6067. A new set-point always
//    replaces the running one (as with bit 5 set).
//  - Brake: whenever the drive is not OperationEnabled (or QuickStopActive), a friction brake: engaged
//    while the joint moves it slips (strong damping) until the joint stands still, then holds it there
//    stiffly (gravity compensated).
//  - Quick stop: the set-point decelerates at 0x6085 to standstill; 0x605A 1..4 then go to
//    SwitchOnDisabled, 5..8 stay in QuickStopActive (EnableOperation resumes), 0 disables at once.
//    Halt (bit 8) ramps down the same way and holds while set.
//  - Faults: following error |set-point - actual| > 0x6065 for longer than 0x6066 (EMCY 0x8611),
//    torque at the limit for longer than saturation_fault_time_s (EMCY 0x2310), emergency stop input
//    (EMCY 0x9000), an aborted connection (leaving NMT operational while enabled: EMCY 0x8100, heartbeat
//    consumer timeout: 0x8130) when 0x6007 = 1 (2: disable voltage, 3: quick stop, 0: nothing).
//  - Statusword: state bits + voltage enabled (bit 4, mains present) + remote (bit 9); CSP: bit 12
//    "drive follows the command value", bit 13 following error, bit 11 internal limit (torque at limit),
//    bit 10 target reached (actual within the window / 10 of the target); PP: bit 12 set-point
//    acknowledge, bit 10 target reached (profile done, actual within 0x6067).
// Position unit on the wire: 0.001 degree per count (cia402.hpp).

#include <array>
#include <cstdint>
#include <optional>

#include "hal/protocol/cia301.hpp"
#include "hal/protocol/cia402.hpp"
#include "sim/devices/emulated_device.hpp"
#include "sim/devices/noise.hpp"
#include "sim/devices/object_dictionary.hpp"

namespace gk::sim {

class Plant;

struct Cia402DriveConfig {
  std::uint8_t node = 3;
  int joint = 0;  // plant arm joint 0..5
  // Object dictionary defaults.
  std::uint16_t heartbeat_ms = 100;               // 0x1017
  double following_error_window_rad = 0.1;        // 0x6065 (stored in counts)
  std::uint16_t following_error_timeout_ms = 20;  // 0x6066
  std::int16_t quick_stop_option = 2;             // 0x605A: 0..8 (see above)
  double quick_stop_decel_rad_s2 = 10.0;          // 0x6085 (stored in counts/s^2)
  std::int16_t abort_connection_option = 1;       // 0x6007: 0 none, 1 fault, 2 disable voltage, 3 quick stop
  double profile_velocity_rad_s = 0.5;            // 0x6081 (PP)
  double profile_acceleration_rad_s2 = 2.0;       // 0x6083 and 0x6084 (PP)
  double position_window_rad = 0.001;             // 0x6067 (PP target reached)
  std::uint32_t device_type = 0x00020192;         // 0x1000: CiA 402 servo drive
  std::uint32_t vendor_id = 0x000000A7;           // 0x1018 sub 1..4
  std::uint32_t product_code = 0x00004020;
  std::uint32_t revision = 0x00010000;
  std::uint32_t serial = 0;  // 0: 1000 + node
  // Drive behaviour.
  double servo_bandwidth_hz = 10.0;  // CSP position loop
  double servo_damping_ratio = 1.0;
  double brake_bandwidth_hz = 15.0;  // brake/hold stiffness
  double saturation_fault_time_s = 0.5;
  double fault_reaction_time_s = 0.01;
  double boot_time_s = 0.0;        // power on -> boot-up message
  double encoder_noise_rad = 0.0;  // added to position actual
  std::uint64_t seed = 0;
};

class Cia402Drive final : public EmulatedDevice {
 public:
  Cia402Drive(hal::CanBus& port, Plant& plant, const Cia402DriveConfig& config);

  void power_on(TimeNs now) override;
  void step(const Tick& tick) override;
  void publish(const Tick& tick) override;
  void set_emergency_stop(bool active, TimeNs now) override;

  // Observers (tests, progress output).
  std::uint8_t node() const { return config_.node; }
  proto::canopen::NmtState nmt_state() const { return nmt_; }
  bool booted() const { return booted_; }
  proto::cia402::State state() const { return state_; }
  std::uint16_t statusword() const;
  std::int8_t mode_display() const { return mode_; }
  double setpoint_rad() const { return setpoint_; }
  std::uint16_t last_error_code() const { return error_code_; }
  std::uint32_t emcy_count() const { return emcy_sent_; }
  std::uint32_t sync_count() const { return syncs_; }
  std::uint32_t sdo_abort_count() const { return sdo_aborts_; }
  const ObjectDictionary& dictionary() const { return od_; }
  const Cia402DriveConfig& config() const { return config_; }

 private:
  using State = proto::cia402::State;

  void build_dictionary();
  void boot(TimeNs now, bool reset_application);
  void handle(const hal::CanFrame& f, TimeNs now);
  void on_nmt(const hal::CanFrame& f, TimeNs now);
  void on_sync(TimeNs now);
  void on_rpdo(const hal::CanFrame& f, TimeNs now);
  void apply_controlword(std::uint16_t cw, TimeNs now);
  void apply_target(std::int32_t counts, TimeNs now);
  void enter(State s, TimeNs now);
  void fault(std::uint16_t code, std::uint8_t error_register_bits, TimeNs now);
  void send_emcy(std::uint16_t code, std::uint8_t error_register);
  void engage_brake(bool force = false);
  void refresh_gains(TimeNs now);
  void servo(const Tick& tick);
  void check_faults(const Tick& tick);
  void leave_operational(TimeNs now);
  void abort_connection(std::uint16_t code, TimeNs now);
  void pp_step(double dt);
  double position_actual() const;
  std::int32_t position_counts() const;
  double interpolated(TimeNs t) const;
  bool quick_stop_stays() const;

  Plant& plant_;
  Cia402DriveConfig config_;
  ObjectDictionary od_;
  NoiseSource noise_;
  double noise_now_ = 0.0;  // encoder noise of this tick
  TimeNs now_ = 0;          // start of the current tick (SDO write hooks use it)

  // CiA 301.
  bool powered_ = false;
  bool booted_ = false;
  TimeNs boot_at_ = 0;
  proto::canopen::NmtState nmt_ = proto::canopen::NmtState::kBootUp;
  TimeNs next_heartbeat_ = 0;
  std::uint32_t syncs_ = 0;
  std::uint32_t tpdo_sync_count_ = 0;
  TimeNs last_sync_ = -1;
  DurationNs sync_interval_ = ms(4);
  bool rpdo_pending_ = false;
  std::uint16_t rpdo_cw_ = 0;
  std::int32_t rpdo_target_ = 0;
  std::uint32_t emcy_sent_ = 0;
  std::uint32_t sdo_aborts_ = 0;
  TimeNs consumer_last_ = 0;     // last heartbeat of the consumed node
  bool consumer_armed_ = false;  // one heartbeat seen: monitoring runs
  bool consumer_lost_ = false;
  bool was_bus_off_ = false;

  // CiA 402.
  State state_ = State::kNotReadyToSwitchOn;
  TimeNs state_since_ = 0;
  std::uint16_t controlword_ = 0;
  std::int8_t mode_ = 0;  // active mode (0x6061)
  std::int32_t target_counts_ = 0;
  bool have_target_ = false;
  std::uint16_t error_code_ = 0;
  std::uint8_t error_register_ = 0;
  bool estop_ = false;

  // Motion.
  bool brake_ = true;
  bool brake_slipping_ = false;  // engaged while moving: decelerating, not yet locked
  double brake_position_ = 0.0;
  double setpoint_ = 0.0;      // set-point at the last servo update (rad)
  double setpoint_vel_ = 0.0;  // rad/s
  double interp_from_ = 0.0, interp_to_ = 0.0;
  TimeNs interp_t0_ = 0;
  DurationNs interp_period_ = ms(4);
  bool interpolating_ = false;
  bool stopping_ = false;                   // ramping the set-point velocity to zero (quick stop, halt)
  double pp_target_ = 0.0;                  // PP: the set-point being approached (rad)
  bool pp_active_ = false;                  // PP: profile running
  bool pp_ack_ = false;                     // PP: statusword bit 12
  double kp_ = 0.0, kd_ = 0.0;              // CSP gains
  double brake_kp_ = 0.0, brake_kd_ = 0.0;  // brake gains
  TimeNs gains_at_ = -1;
  double tau_cmd_ = 0.0;  // unclamped PD torque of this tick
  bool saturated_ = false, following_error_ = false;
  std::optional<TimeNs> saturated_since_, following_since_;
};

}  // namespace gk::sim
