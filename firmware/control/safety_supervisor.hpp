#pragma once
// Safety supervisor: watches devices, joints, the F/T sensor, the host link, the e-stop and the CAN buses;
// latches faults; commands the stop category; gates motion until an explicit, justified reset.
//
// Watches (each tick):
//  - per-device staleness (up to kMaxWatchedDevices, each with its own timeout) from the time of the last
//  frame
//    heard (heartbeat, TPDO, state reply...). A device never heard is stale `timeout` after the first tick,
//    and blocks a reset from the start.
//  - joint position (outside [q_min, q_max]), velocity (|qd| > qd_max) and torque (|tau| > torque_max), each
//    debounced by limit_debounce_samples; non-finite joint data is kInvalidInput.
//  - F/T: |F| > ft_force_limit_n or |T| > ft_torque_limit_n_m (bias-compensated input, e.g. the
//  CollisionDetector
//    output), debounced by ft_debounce_samples. This is the hard collision limit, above the approach watch.
//  - host-link watchdog, e-stop input, bus error state per bus (warning = a warning bit only; error passive =
//  a
//    fault unless bus_passive_is_fault is false; bus-off = a fault), and an external fault input for other
//    modules' invariant violations.
// Faults: each (code, index) is latched once, with the time and a value, into the latched list (cleared by a
// reset) and the fault log (a ring of the last kFaultLogCapacity, never cleared).
// Stop category: on the first latched fault the state goes kNormal -> kStopping (stop_request: the trajectory
// brakes within its limits) -> kHolding when the arm reports rest (hold_request), or after max_stop_time_s
// (logging kStopTimeout). gripper_keep_grip is set whenever not kNormal: the gripper must never release on a
// fault or a communication loss.
// Reset: a new reset_request_id succeeds only when holding (or not ready), and no watched condition is
// present now (the cause is gone); it then clears the latched list and allows motion. Otherwise it is refused
// (reset_status kFault, or kWouldBlock while still stopping) and nothing changes. With require_reset_at_start
// the supervisor starts kNotReady: nothing moves before a first successful reset.
//
// Units: s, rad, rad/s, Nm, N. Ownership: the runtime owns one instance. Not thread-safe.
// Real-time: step() is @rt_safe, bounded by the fixed device/joint/bus counts, no heap.
// Call rate: every tick of the fastest rate group (1 kHz), before the modules it gates.

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/control/math_types.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/base/static_vector.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

inline constexpr int kMaxWatchedDevices = 8;
inline constexpr int kMaxBuses = 4;
inline constexpr std::size_t kFaultLogCapacity = 32;
inline constexpr std::size_t kMaxLatchedFaults = 16;

enum class DeviceRole : std::uint8_t { kNone = 0, kArmDrive, kGripper, kFtSensor, kHand, kOther };
enum class BusState : std::uint8_t { kActive = 0, kWarning, kPassive, kBusOff };

enum class FaultCode : std::uint8_t {
  kNone = 0,
  kDeviceStale,    // index: device slot
  kJointPosition,  // index: joint
  kJointVelocity,
  kJointTorque,
  kFtCollision,  // index 0: force, 1: torque
  kHostWatchdog,
  kEStop,
  kBusPassive,  // index: bus
  kBusOff,
  kInvalidInput,  // index 0: joints, 1: F/T
  kStopTimeout,   // the arm did not report rest within max_stop_time_s
  kExternal,      // raised by another module; index chosen by the shell
};
inline constexpr std::size_t kFaultCodeCount = 13;

enum class SafetyState : std::uint8_t { kNotReady = 0, kNormal, kStopping, kHolding };
const char* to_string(SafetyState s);

struct FaultRecord {
  FaultCode code = FaultCode::kNone;
  std::uint8_t index = 0;
  TimeNs time_ns = 0;
  double value = 0.0;  // what tripped it (age in s, joint value, force...), for the report
};

struct DeviceWatchConfig {
  bool enabled = false;
  DeviceRole role = DeviceRole::kNone;
  double timeout_s = 0.1;
};

// Defaults of fields that are firmware parameters are the parameters' (safety.*).
struct SafetyConfig {
  std::array<DeviceWatchConfig, kMaxWatchedDevices> devices{};
  JointVec q_min = JointVec::Constant(-2.0 * 3.14159265358979323846);
  JointVec q_max = JointVec::Constant(2.0 * 3.14159265358979323846);
  JointVec qd_max = JointVec(Eigen::Map<const JointVec>(
      param_defaults::safety::qd_max_rad_s.data()));  // rad/s, above the trajectory's pi
  JointVec torque_max = (JointVec() << 150.0, 150.0, 150.0, 28.0, 28.0, 28.0).finished();  // Nm, UR5-class
  int limit_debounce_samples = param_defaults::safety::limit_debounce_samples;
  bool ft_enabled = true;
  double ft_force_limit_n = param_defaults::safety::ft_force_limit_n;
  double ft_torque_limit_n_m = param_defaults::safety::ft_torque_limit_n_m;
  int ft_debounce_samples = param_defaults::safety::ft_debounce_samples;
  bool host_watchdog_enabled = true;
  double host_timeout_s = 0.5;
  std::array<bool, kMaxBuses> bus_enabled{true, true, true, true};
  bool bus_passive_is_fault = param_defaults::safety::bus_passive_is_fault;
  double max_stop_time_s = param_defaults::safety::max_stop_time_s;
  bool require_reset_at_start = param_defaults::safety::require_reset_at_start;
};

struct DeviceHeartbeat {
  bool heard = false;
  TimeNs last_rx_ns = 0;
};

struct SafetyInput {
  std::array<DeviceHeartbeat, kMaxWatchedDevices> devices{};
  JointVec q = JointVec::Zero();
  JointVec qd = JointVec::Zero();
  JointVec torque = JointVec::Zero();
  bool joints_valid = false;
  Vec3 ft_force_n = Vec3::Zero();
  Vec3 ft_torque_n_m = Vec3::Zero();
  bool ft_valid = false;
  DeviceHeartbeat host{};
  bool estop = false;  // true = e-stop pressed / chain open
  std::array<BusState, kMaxBuses> buses{};
  bool arm_at_rest = false;            // the trajectory generator holds (TrajectoryPhase::kHolding)
  std::uint32_t reset_request_id = 0;  // a new non-zero id requests a reset
  bool external_fault = false;
  std::uint8_t external_index = 0;
};

using LatchedFaults = StaticVector<FaultRecord, kMaxLatchedFaults>;

struct SafetyOutput {
  SafetyState state = SafetyState::kNotReady;
  bool allow_motion = false;
  bool stop_request = true;
  bool hold_request = true;
  bool gripper_keep_grip = true;
  std::uint32_t active_conditions = 0;  // bit (1 << FaultCode): present this tick
  std::uint32_t latched_codes = 0;      // bit (1 << FaultCode): latched since the last reset
  std::uint8_t bus_warnings = 0;        // bit per bus in the warning state (or passive when not a fault)
  LatchedFaults latched{};              // first kMaxLatchedFaults since the last reset
  std::uint32_t fault_total = 0;        // faults latched since start
  std::uint32_t reset_id = 0;           // last reset request handled
  Status reset_status = Status::kOk;    // kOk, kFault (cause present), kWouldBlock (still stopping)
};

struct SafetyCounters {
  Counter faults;
  Counter latched_overflow;
  Counter resets_accepted;
  Counter resets_refused;
};

class SafetySupervisor {
 public:
  struct State {
    SafetyState state = SafetyState::kNotReady;
    bool started = false;
    TimeNs start_ns = 0;
    TimeNs stop_t0_ns = 0;
    std::array<std::uint16_t, kFaultCodeCount> latched_mask{};
    std::uint32_t latched_codes = 0;
    LatchedFaults latched{};
    std::array<std::uint8_t, kNumJoints> pos_run{}, vel_run{}, torque_run{};
    std::uint8_t ft_force_run = 0, ft_torque_run = 0;
    std::uint32_t last_reset_id = 0;
    std::uint32_t reset_id = 0;
    Status reset_status = Status::kOk;
    std::uint32_t fault_total = 0;
  };

  SafetySupervisor();
  explicit SafetySupervisor(const SafetyConfig& config);
  Status configure(const SafetyConfig& config);  // configure time only; kInvalid keeps the old one
  const SafetyConfig& config() const { return config_; }
  const State& state() const { return state_; }
  const SafetyCounters& counters() const { return counters_; }
  // The last kFaultLogCapacity faults ever latched, oldest first.
  const RingBuffer<FaultRecord, kFaultLogCapacity>& fault_log() const { return log_; }

  SafetyOutput step(const Tick& tick, const SafetyInput& in);  // @rt_safe, bounded

 private:
  std::uint32_t watch(const Tick& tick, const SafetyInput& in, std::uint8_t* bus_warnings);
  void raise(FaultCode code, int index, TimeNs now, double value);

  SafetyConfig config_;
  State state_;
  SafetyCounters counters_;
  RingBuffer<FaultRecord, kFaultLogCapacity> log_;
  std::array<DurationNs, kMaxWatchedDevices> device_timeout_ns_{};
  DurationNs host_timeout_ns_ = 0;
  DurationNs max_stop_ns_ = 0;
};

}  // namespace gk::fw
