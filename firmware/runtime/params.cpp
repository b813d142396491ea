#include "firmware/runtime/params.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#include "firmware/control/visual_servo.hpp"
#include "hal/protocol/ati_ft.hpp"

namespace gk::fw {
namespace {

template <typename T>
struct ParamTraits;
template <>
struct ParamTraits<double> {
  static constexpr ParamType kType = ParamType::kFloat;
  static constexpr std::uint8_t kCount = 1;
};
template <>
struct ParamTraits<std::int32_t> {
  static constexpr ParamType kType = ParamType::kInt;
  static constexpr std::uint8_t kCount = 1;
};
template <>
struct ParamTraits<bool> {
  static constexpr ParamType kType = ParamType::kBool;
  static constexpr std::uint8_t kCount = 1;
};
template <>
struct ParamTraits<std::uint8_t> {
  static constexpr ParamType kType = ParamType::kHex;
  static constexpr std::uint8_t kCount = 1;
};
template <typename T, std::size_t N>
struct ParamTraits<std::array<T, N>> {
  static constexpr ParamType kType = ParamTraits<T>::kType;
  static constexpr std::uint8_t kCount = static_cast<std::uint8_t>(N);
};

#define GK_PARAM(path, unit, lo, hi, help)                                                              \
  ParamDesc {                                                                                           \
#path, unit, help,                                                                                  \
        ParamTraits < std::remove_cvref_t < decltype(std::declval <Params&>().path)>> ::kType,          \
        ParamTraits < std::remove_cvref_t < decltype(std::declval <Params&>().path)>> ::kCount, lo, hi, \
        offsetof(Params, path)                                                                          \
  }

constexpr double kBig = 1e9;

constexpr ParamDesc kTable[] = {
    GK_PARAM(executive.base_rate_hz, "Hz", 100, 4000, "base tick rate of the executive"),

    GK_PARAM(arm.enabled, "", 0, 1, "drive the CiA 402 arm on the arm bus"),
    GK_PARAM(arm.first_node, "", 1, 122, "node id of joint 0; joints use consecutive ids"),
    GK_PARAM(arm.sync_rate_hz, "Hz", 10, 1000, "SYNC producer / CSP set-point rate"),
    GK_PARAM(arm.boot_timeout_ms, "ms", 100, 60000, "time allowed for every drive's boot-up message"),
    GK_PARAM(arm.sdo_timeout_ms, "ms", 5, 1000, "SDO response timeout"),
    GK_PARAM(arm.sdo_retries, "", 0, 10, "SDO retries after a timeout"),
    GK_PARAM(arm.heartbeat_producer_ms, "ms", 10, 10000,
             "heartbeat period configured in each drive (0x1017)"),
    GK_PARAM(arm.heartbeat_timeout_ms, "ms", 20, 30000, "heartbeat consumer timeout (drive stale)"),
    GK_PARAM(arm.master_heartbeat_ms, "ms", 0, 10000,
             "master heartbeat period watched by the drives (0 = off)"),
    GK_PARAM(arm.master_node, "", 1, 127, "node id of the master's heartbeat"),
    GK_PARAM(arm.tpdo_timeout_ms, "ms", 2, 1000, "position feedback timeout (drive stale)"),
    GK_PARAM(arm.enable_timeout_ms, "ms", 10, 10000, "time allowed to reach Operation Enabled"),
    GK_PARAM(arm.max_target_step_rad, "rad", 1e-4, 0.5, "largest CSP target change per SYNC (clamped)"),
    GK_PARAM(arm.joint_min_rad, "rad", -6.3, 6.3, "lower joint limits"),
    GK_PARAM(arm.joint_max_rad, "rad", -6.3, 6.3, "upper joint limits"),

    GK_PARAM(gripper.enabled, "", 0, 1, "drive the SMP gripper on the tool bus"),
    GK_PARAM(gripper.module_id, "", 1, 255, "SMP module id"),
    GK_PARAM(gripper.rate_hz, "Hz", 10, 1000, "gripper driver and force-stop rate"),
    GK_PARAM(gripper.state_period_ms, "ms", 1, 1000, "GET_STATE subscription period"),
    GK_PARAM(gripper.stale_timeout_ms, "ms", 5, 5000, "state frame timeout (gripper stale)"),
    GK_PARAM(gripper.command_timeout_ms, "ms", 5, 5000, "command acknowledgement timeout"),
    GK_PARAM(gripper.command_retries, "", 0, 10, "command retries after a timeout"),
    GK_PARAM(gripper.force_constant_n_per_a, "N/A", 0.1, 1000, "grip force per motor ampere"),
    GK_PARAM(gripper.max_current_a, "A", 0.05, 30, "MOVE_GRIP current limit"),
    GK_PARAM(gripper.max_opening_m, "m", 0.001, 1, "largest jaw opening"),
    GK_PARAM(gripper.max_speed_m_s, "m/s", 0.001, 2, "largest jaw speed"),
    GK_PARAM(gripper.auto_reference, "", 0, 1,
             "reference the gripper at start-up and after a reboot (after the reset)"),
    GK_PARAM(gripper.closing_speed_m_s, "m/s", 0.001, 2, "force-stop closing speed"),
    GK_PARAM(gripper.opening_speed_m_s, "m/s", 0.001, 2, "force-stop opening speed"),
    GK_PARAM(gripper.force_limit_max_n, "N", 1, 2000, "largest grip force a command may ask for"),
    GK_PARAM(gripper.closed_width_m, "m", 0, 0.05, "opening at/below which the jaws count as fully closed"),
    GK_PARAM(gripper.contact_force_n, "N", 0, 500, "force that shows an object between the jaws"),
    GK_PARAM(gripper.close_timeout_s, "s", 0.1, 60, "force-stop close timeout"),

    GK_PARAM(hand.enabled, "", 0, 1, "drive the Allegro hand on the hand bus"),
    GK_PARAM(hand.device_id, "", 0, 3, "Allegro device id"),
    GK_PARAM(hand.period_ms, "ms", 1, 100, "position broadcast period (SET_PERIOD)"),
    GK_PARAM(hand.stale_timeout_ms, "ms", 2, 1000, "position frames timeout (hand stale)"),
    GK_PARAM(hand.tactile_stale_timeout_ms, "ms", 2, 5000, "tactile frame timeout per fingertip"),
    GK_PARAM(hand.init_timeout_ms, "ms", 10, 10000, "INFO reply timeout during bring-up"),
    GK_PARAM(hand.torque_limit, "N*m", 0, 1, "joint torque clamp (nominal units, PWM / scale)"),

    GK_PARAM(ft.enabled, "", 0, 1, "read the F/T sensor on the tool bus"),
    GK_PARAM(ft.base_id, "", 0, 127, "CAN base id (ids base << 4 | opcode)"),
    GK_PARAM(ft.rate_hz, "Hz", 10, 4000, "gauge request rate"),
    GK_PARAM(ft.stale_timeout_ms, "ms", 1, 1000, "sample timeout (sensor stale)"),
    GK_PARAM(ft.tare_samples, "", 1, 4096, "samples averaged by tare()"),
    GK_PARAM(ft.read_calibration, "", 0, 1, "read the calibration from the sensor at bring-up"),
    GK_PARAM(ft.calibration_timeout_ms, "ms", 5, 5000, "per calibration request"),
    GK_PARAM(ft.matrix, "", -kBig, kBig,
             "calibration matrix, row-major Fx..Tz x SG0..SG5 (no read_calibration)"),
    GK_PARAM(ft.counts_per_force, "1/N", 1e-6, kBig, "counts per newton (no read_calibration)"),
    GK_PARAM(ft.counts_per_torque, "1/(N*m)", 1e-6, kBig, "counts per newton-metre (no read_calibration)"),

    GK_PARAM(host.enabled, "", 0, 1, "serve the host link on the host bus"),
    GK_PARAM(host.rx_id, "", 0, 0x7FF, "ISO-TP id host -> firmware"),
    GK_PARAM(host.tx_id, "", 0, 0x7FF, "ISO-TP id firmware -> host"),
    GK_PARAM(host.status_rate_hz, "Hz", 5, 100,
             "Status and Telemetry rate (hosts call 1 s without a status a lost firmware)"),
    GK_PARAM(host.watchdog_ms, "ms", 0, 60000, "host silence that latches a fault (0 = off)"),
    GK_PARAM(host.key, "", 0, 255, "128-bit host-link key, 32 hex digits (the default is public)"),
    GK_PARAM(host.boot_nonce, "", 0, 2147483647, "this boot's host-link session; must differ per boot"),

    GK_PARAM(safety.require_reset_at_start, "", 0, 1, "nothing moves before a first Reset"),
    GK_PARAM(safety.arm_timeout_ms, "ms", 5, 10000,
             "arm staleness (worst drive heartbeat/TPDO age; above the heartbeat period)"),
    GK_PARAM(safety.gripper_timeout_ms, "ms", 5, 10000, "gripper staleness"),
    GK_PARAM(safety.ft_timeout_ms, "ms", 2, 10000, "F/T staleness"),
    GK_PARAM(safety.hand_timeout_ms, "ms", 5, 10000, "hand staleness"),
    GK_PARAM(safety.qd_max_rad_s, "rad/s", 0.01, 20, "joint speed limits"),
    GK_PARAM(safety.limit_debounce_samples, "", 1, 100, "samples beyond a joint limit before a fault"),
    GK_PARAM(safety.ft_force_limit_n, "N", 1, 5000, "hard force limit"),
    GK_PARAM(safety.ft_torque_limit_nm, "N*m", 0.1, 500, "hard torque limit"),
    GK_PARAM(safety.ft_debounce_samples, "", 1, 100, "samples above the F/T limit before a fault"),
    GK_PARAM(safety.bus_passive_is_fault, "", 0, 1, "error-passive bus latches a fault (else a warning)"),
    GK_PARAM(safety.max_stop_time_s, "s", 0.05, 30, "controlled stop must reach rest within this"),
    GK_PARAM(safety.reset_settle_ms, "ms", 0, 10000, "wait for device fault latches to clear on Reset"),

    GK_PARAM(motion.joint_speed_max_rad_s, "rad/s", 0.01, 10, "trajectory joint speed limits"),
    GK_PARAM(motion.joint_accel_max_rad_s2, "rad/s^2", 0.01, 100, "trajectory joint acceleration limits"),
    GK_PARAM(motion.linear_speed_max_m_s, "m/s", 0.001, 3, "TCP speed limit"),
    GK_PARAM(motion.linear_accel_max_m_s2, "m/s^2", 0.01, 30, "TCP acceleration limit"),
    GK_PARAM(motion.angular_speed_max_rad_s, "rad/s", 0.01, 10, "TCP angular speed limit"),
    GK_PARAM(motion.angular_accel_max_rad_s2, "rad/s^2", 0.01, 100, "TCP angular acceleration limit"),

    GK_PARAM(collision.force_threshold_n, "N", 0.1, 1000, "approach contact force threshold (bias removed)"),
    GK_PARAM(collision.torque_threshold_nm, "N*m", 0.01, 100, "approach contact torque threshold"),
    GK_PARAM(collision.debounce_samples, "", 1, 64, "consecutive samples above threshold"),
    GK_PARAM(collision.tare_samples, "", 1, 10000, "samples averaged into the bias"),

    GK_PARAM(sequencer.home_joints_rad, "rad", -6.3, 6.3, "home posture after a grasp"),
    GK_PARAM(sequencer.lift_height_m, "m", 0, 1, "lift after closing"),
    GK_PARAM(sequencer.approach_speed_scale, "", 0.01, 1, "approach speed, fraction of the TCP limits"),
    GK_PARAM(sequencer.power_overtravel_m, "m", 0, 0.2, "power grasp: approach beyond the grasp pose"),
    GK_PARAM(sequencer.power_backoff_m, "m", 0, 0.1, "power grasp: back-off after contact"),
    GK_PARAM(sequencer.pre_grasp_timeout_s, "s", 0.1, 120, "pre-grasp step timeout"),
    GK_PARAM(sequencer.approach_timeout_s, "s", 0.1, 120, "approach step timeout"),
    GK_PARAM(sequencer.close_timeout_s, "s", 0.1, 120, "close step timeout"),

    GK_PARAM(servo.enabled, "", 0, 1, "refine the grasp pose with the visual servo before closing"),
    GK_PARAM(servo.refine_timeout_s, "s", 0.1, 120, "refine step timeout"),
    GK_PARAM(servo.refine_standoff_m, "m", 0, 0.2,
             "pinch: the approach stops this short of the grasp pose; the refine aligns there, then goes in "
             "(0: refine at the grasp pose)"),
    GK_PARAM(servo.gain_at_goal, "1/s", 0.01, 50, "servo gain at zero error"),
    GK_PARAM(servo.gain_far, "1/s", 0.01, 50, "servo gain far from the goal"),
    GK_PARAM(servo.gain_slope, "1/(s m)", 0, 10000, "gain slope at zero error"),
    GK_PARAM(servo.rotation_length_m, "m", 0.001, 10, "metres per radian in the error norm"),
    GK_PARAM(servo.max_linear_m_s, "m/s", 0.001, 1, "TCP speed limit while servoing"),
    GK_PARAM(servo.max_angular_rad_s, "rad/s", 0.001, 3, "TCP angular speed limit while servoing"),
    GK_PARAM(servo.min_quality, "", 0, 1, "vision measurements of lower quality are ignored"),
    GK_PARAM(servo.max_measurement_age_s, "s", 0.001, 2, "older captures are ignored on arrival"),
    GK_PARAM(servo.future_tolerance_s, "s", 0, 0.1, "a capture this far in the future counts as now"),
    GK_PARAM(servo.hold_age_s, "s", 0.001, 10, "no fresh measurement for this long: hold still"),
    GK_PARAM(servo.vision_timeout_s, "s", 0.002, 60,
             "no fresh measurement for this long: fault (vision lost)"),
    GK_PARAM(servo.converge_position_m, "m", 1e-5, 0.1, "converged below this position error"),
    GK_PARAM(servo.converge_angle_rad, "rad", 1e-5, 1, "converged below this orientation error"),
    GK_PARAM(servo.converge_ticks, "", 1, 10000, "arm-rate ticks inside the tolerance to converge"),
    GK_PARAM(servo.jacobian_damping, "", 1e-5, 1, "damping of the twist -> joint velocity least squares"),

    GK_PARAM(explore.workspace_min_m, "m", -5, 5, "explore workspace, lower corner (base frame)"),
    GK_PARAM(explore.workspace_max_m, "m", -5, 5, "explore workspace, upper corner (base frame)"),
    GK_PARAM(explore.grid_spacing_m, "m", 0.002, 0.1, "initial attractor grid spacing"),
    GK_PARAM(explore.max_grid_attractors, "", 8, 4096, "most attractors of the initial grid"),
    GK_PARAM(explore.softening_m, "m", 0.001, 0.1, "softening of the 1/r sources"),
    GK_PARAM(explore.fingertip_gain, "", 0, 1, "fingertip RCP gain on -grad(Phi)"),
    GK_PARAM(explore.fingertip_max_speed_m_s, "m/s", 0.001, 0.5, "fingertip RCP speed limit"),
    GK_PARAM(explore.contact_charge, "", 1e-6, 1, "charge of the repulsive source a contact inserts"),
    GK_PARAM(explore.min_contact_force_n, "N", 0, 10, "pad contacts below this force are ignored"),
    GK_PARAM(explore.arm_enabled, "", 0, 1, "stream the arm part of the VMC solution (0: hand only)"),
    GK_PARAM(explore.arm_weight, "", 1e-6, 100, "VMC joint weight of the arm joints (hand joints: 1)"),
    GK_PARAM(explore.joint_kp_nm_per_rad, "N*m/rad", 0, 10, "hand joint PD: stiffness"),
    GK_PARAM(explore.joint_kd_nm_s_per_rad, "N*m*s/rad", 0, 1, "hand joint PD: damping"),
    GK_PARAM(explore.tcp_field_gain, "m/s per charge/m^2", 0, 0.1,
             "exploring: TCP gain on the field gradient"),
    GK_PARAM(explore.tcp_follow, "", 0, 2,
             "exploring: TCP follows this x the fingertips' mean field velocity"),
    GK_PARAM(explore.tcp_floor_height_m, "m", 0, 1, "exploring: TCP floor above the box bottom"),
    GK_PARAM(explore.tip_floor_height_m, "m", 0, 1, "exploring: fingertip-centre floor above the box bottom"),
    GK_PARAM(explore.tcp_gain_per_s, "1/s", 0, 20, "TCP P gain towards its station or approach pose"),
    GK_PARAM(explore.tcp_max_speed_m_s, "m/s", 0.001, 0.5, "TCP speed limit"),
    GK_PARAM(explore.arm_windup_gain_per_s, "1/s", 0, 100,
             "exploring: arm stream gain pulling the trajectory target to the measured joints"),
    GK_PARAM(explore.stall_speed_m_s, "m/s", 0, 0.1,
             "stall when the TCP and the mean fingertip speed are both below this"),
    GK_PARAM(explore.stall_time_s, "s", 0.01, 60, "stall time before a reconfiguration"),
    GK_PARAM(explore.stall_window_s, "s", 0, 5,
             "window of the displacement speeds of the stall test (0: per step)"),
    GK_PARAM(explore.small_duration_s, "s", 0.01, 60, "duration of a small reconfiguration"),
    GK_PARAM(explore.max_small_failures, "", 0, 100, "failed small reconfigurations before a large one"),
    GK_PARAM(explore.batch_period_ms, "ms", 1, 10000, "ContactStream batch period"),
    GK_PARAM(explore.stream_spacing_m, "m", 0, 0.1, "least spacing of streamed contacts per fingertip"),
    GK_PARAM(explore.status_period_ms, "ms", 10, 10000, "ExploreStatus period"),
    GK_PARAM(explore.approach_clearance_m, "m", 0, 0.2,
             "approach pose: clearance of the fingertips along the approach"),
    GK_PARAM(explore.preshape_offset_m, "m", 0, 0.2, "fingertip pre-shape offset outside the targets"),
    GK_PARAM(explore.approach_tolerance_m, "m", 0.001, 0.1, "approach reached within this"),
    GK_PARAM(explore.approach_timeout_s, "s", 0.1, 120, "approach step timeout"),
    GK_PARAM(explore.close_speed_m_s, "m/s", 0.001, 0.2, "fingertip closing speed"),
    GK_PARAM(explore.squeeze_depth_m, "m", 0, 0.05, "closing aims this far inside the target"),
    GK_PARAM(explore.close_timeout_s, "s", 0.1, 120, "close step timeout"),
    GK_PARAM(explore.contact_debounce_ticks, "", 1, 1000, "hand ticks of touch that count as contact"),
    GK_PARAM(explore.lift_speed_m_s, "m/s", 0.001, 0.2, "lift speed"),
    GK_PARAM(explore.lift_timeout_s, "s", 0.1, 120, "lift step timeout"),
    GK_PARAM(explore.hold_time_s, "s", 0, 60, "hold time after the lift that makes a success"),
    GK_PARAM(explore.grip_force_n, "N", 0, 20, "execute: thumb squeeze once in contact (fingers share it)"),
    GK_PARAM(explore.approach_standoff_m, "m", 0, 0.3,
             "execute: descent start, back along the approach from the grasp pose"),
    GK_PARAM(explore.reshape_rise_m, "m", 0, 0.2, "execution: TCP rise before the reshape"),
    GK_PARAM(explore.reshape_speed_rad_s, "rad/s", 0, 3,
             "execution: hand joint rate back to the kStart shape (0: off)"),
    GK_PARAM(explore.reshape_tolerance_rad, "rad", 0.01, 1,
             "execution: reshape done within this of the kStart shape"),
};

#undef GK_PARAM

std::size_t element_size(ParamType t) {
  switch (t) {
    case ParamType::kFloat:
      return sizeof(double);
    case ParamType::kInt:
      return sizeof(std::int32_t);
    case ParamType::kBool:
      return sizeof(bool);
    case ParamType::kHex:
      return sizeof(std::uint8_t);
  }
  return 1;
}

ParamError error(const char* field, const char* reason, double value = 0.0, int index = -1) {
  ParamError e;
  e.field = field;
  e.reason = reason;
  e.value = value;
  e.index = index;
  return e;
}

}  // namespace

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::kFloat:
      return "float";
    case ParamType::kInt:
      return "int";
    case ParamType::kBool:
      return "bool";
    case ParamType::kHex:
      return "hex";
  }
  return "unknown";
}

std::span<const ParamDesc> param_table() {
  return std::span<const ParamDesc>(kTable);
}

const ParamDesc* find_param(std::string_view name) {
  for (const ParamDesc& d : kTable) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

double get_param(const Params& params, const ParamDesc& desc, std::size_t index) {
  if (index >= desc.count) return 0.0;
  const auto* base =
      reinterpret_cast<const unsigned char*>(&params) + desc.offset + index * element_size(desc.type);
  switch (desc.type) {
    case ParamType::kFloat: {
      double v;
      std::memcpy(&v, base, sizeof v);
      return v;
    }
    case ParamType::kInt: {
      std::int32_t v;
      std::memcpy(&v, base, sizeof v);
      return static_cast<double>(v);
    }
    case ParamType::kBool: {
      bool v;
      std::memcpy(&v, base, sizeof v);
      return v ? 1.0 : 0.0;
    }
    case ParamType::kHex:
      return static_cast<double>(*base);
  }
  return 0.0;
}

Status set_param(Params& params, const ParamDesc& desc, std::size_t index, double value, ParamError* err) {
  const int idx = desc.count > 1 ? static_cast<int>(index) : -1;
  auto fail = [&](const char* reason) {
    if (err) *err = error(desc.name, reason, value, idx);
    return Status::kInvalid;
  };
  if (index >= desc.count) return fail("array index beyond the parameter's length");
  if (!std::isfinite(value)) return fail("not a finite number");
  auto* base = reinterpret_cast<unsigned char*>(&params) + desc.offset + index * element_size(desc.type);
  switch (desc.type) {
    case ParamType::kFloat: {
      std::memcpy(base, &value, sizeof value);
      break;
    }
    case ParamType::kInt: {
      if (value != std::floor(value)) return fail("not an integer");
      if (value < -2147483648.0 || value > 2147483647.0) return fail("outside the 32-bit integer range");
      const auto v = static_cast<std::int32_t>(value);
      std::memcpy(base, &v, sizeof v);
      break;
    }
    case ParamType::kBool: {
      if (value != 0.0 && value != 1.0) return fail("not a boolean");
      const bool v = value != 0.0;
      std::memcpy(base, &v, sizeof v);
      break;
    }
    case ParamType::kHex: {
      if (value != std::floor(value) || value < 0.0 || value > 255.0) return fail("not a byte");
      *base = static_cast<unsigned char>(value);
      break;
    }
  }
  return Status::kOk;
}

Expected<std::uint32_t> rate_divider(std::int32_t base_rate_hz, double rate_hz) {
  if (base_rate_hz <= 0 || !(rate_hz > 0.0) || !std::isfinite(rate_hz)) return Status::kInvalid;
  const double ratio = static_cast<double>(base_rate_hz) / rate_hz;
  const double d = std::round(ratio);
  if (d < 1.0) return Status::kOutOfRange;
  const double achieved = static_cast<double>(base_rate_hz) / d;
  if (std::fabs(achieved - rate_hz) > 0.02 * rate_hz) return Status::kOutOfRange;
  return static_cast<std::uint32_t>(d);
}

ParamError validate(const Params& p) {
  for (const ParamDesc& d : kTable) {
    for (std::size_t i = 0; i < d.count; ++i) {
      const double v = get_param(p, d, i);
      const int idx = d.count > 1 ? static_cast<int>(i) : -1;
      if (!std::isfinite(v)) return error(d.name, "not a finite number", v, idx);
      if (v < d.min) return error(d.name, "below minimum", v, idx);
      if (v > d.max) return error(d.name, "above maximum", v, idx);
    }
  }
  const std::int32_t base = p.executive.base_rate_hz;
  auto rate_ok = [&](double hz) { return rate_divider(base, hz).has_value(); };
  if (p.arm.enabled && !rate_ok(p.arm.sync_rate_hz))
    return error("arm.sync_rate_hz", "not within 2% of base_rate_hz / an integer", p.arm.sync_rate_hz);
  if (p.gripper.enabled && !rate_ok(p.gripper.rate_hz))
    return error("gripper.rate_hz", "not within 2% of base_rate_hz / an integer", p.gripper.rate_hz);
  if (p.ft.enabled && !rate_ok(p.ft.rate_hz))
    return error("ft.rate_hz", "not within 2% of base_rate_hz / an integer", p.ft.rate_hz);
  if (p.host.enabled && !rate_ok(p.host.status_rate_hz))
    return error("host.status_rate_hz", "not within 2% of base_rate_hz / an integer", p.host.status_rate_hz);

  for (std::size_t j = 0; j < hal::kArmJoints; ++j) {
    if (!(p.arm.joint_min_rad[j] < p.arm.joint_max_rad[j]))
      return error("arm.joint_min_rad", "not below arm.joint_max_rad", p.arm.joint_min_rad[j],
                   static_cast<int>(j));
  }
  if (p.arm.heartbeat_timeout_ms <= p.arm.heartbeat_producer_ms)
    return error("arm.heartbeat_timeout_ms", "not above arm.heartbeat_producer_ms",
                 static_cast<double>(p.arm.heartbeat_timeout_ms));
  if (p.arm.master_heartbeat_ms > 0 && p.arm.master_node >= p.arm.first_node &&
      p.arm.master_node < p.arm.first_node + static_cast<std::int32_t>(hal::kArmJoints))
    return error("arm.master_node", "collides with a drive's node id",
                 static_cast<double>(p.arm.master_node));
  if (p.arm.tpdo_timeout_ms * p.arm.sync_rate_hz < 1000.0)
    return error("arm.tpdo_timeout_ms", "shorter than one SYNC period",
                 static_cast<double>(p.arm.tpdo_timeout_ms));

  if (p.gripper.stale_timeout_ms <= p.gripper.state_period_ms)
    return error("gripper.stale_timeout_ms", "not above gripper.state_period_ms",
                 static_cast<double>(p.gripper.stale_timeout_ms));
  if (p.hand.stale_timeout_ms <= p.hand.period_ms)
    return error("hand.stale_timeout_ms", "not above hand.period_ms",
                 static_cast<double>(p.hand.stale_timeout_ms));
  if (p.ft.enabled && p.gripper.enabled &&
      !proto::ati_ft::is_base_clear_of_smp(static_cast<std::uint8_t>(p.ft.base_id)))
    return error("ft.base_id", "ids overlap the SMP gripper's 0x3xx/0x5xx/0x7xx",
                 static_cast<double>(p.ft.base_id));
  if (p.ft.stale_timeout_ms * p.ft.rate_hz < 1000.0)
    return error("ft.stale_timeout_ms", "shorter than one request period",
                 static_cast<double>(p.ft.stale_timeout_ms));
  if (p.host.rx_id == p.host.tx_id)
    return error("host.tx_id", "equal to host.rx_id", static_cast<double>(p.host.tx_id));
  if (p.gripper.closing_speed_m_s > p.gripper.max_speed_m_s)
    return error("gripper.closing_speed_m_s", "above gripper.max_speed_m_s", p.gripper.closing_speed_m_s);
  if (p.gripper.opening_speed_m_s > p.gripper.max_speed_m_s)
    return error("gripper.opening_speed_m_s", "above gripper.max_speed_m_s", p.gripper.opening_speed_m_s);
  if (p.gripper.closed_width_m >= p.gripper.max_opening_m)
    return error("gripper.closed_width_m", "not below gripper.max_opening_m", p.gripper.closed_width_m);
  if (p.arm.enabled && p.safety.arm_timeout_ms <= p.arm.heartbeat_producer_ms)
    return error("safety.arm_timeout_ms",
                 "not above arm.heartbeat_producer_ms (the heartbeat age reaches one period)",
                 static_cast<double>(p.safety.arm_timeout_ms));
  if (p.collision.force_threshold_n >= p.safety.ft_force_limit_n)
    return error("collision.force_threshold_n", "not below safety.ft_force_limit_n",
                 p.collision.force_threshold_n);
  for (std::size_t j = 0; j < hal::kArmJoints; ++j) {
    const double h = p.sequencer.home_joints_rad[j];
    if (h < p.arm.joint_min_rad[j] || h > p.arm.joint_max_rad[j])
      return error("sequencer.home_joints_rad", "outside the arm joint limits", h, static_cast<int>(j));
  }
  if (p.servo.hold_age_s >= p.servo.vision_timeout_s)
    return error("servo.hold_age_s", "not below servo.vision_timeout_s", p.servo.hold_age_s);
  if (p.servo.max_measurement_age_s * p.arm.sync_rate_hz >= static_cast<double>(kServoHistory))
    return error("servo.max_measurement_age_s",
                 "beyond the servo's odometry history (ticks) at arm.sync_rate_hz",
                 p.servo.max_measurement_age_s);
  for (std::size_t k = 0; k < 3; ++k) {
    if (!(p.explore.workspace_min_m[k] < p.explore.workspace_max_m[k]))
      return error("explore.workspace_min_m", "not below explore.workspace_max_m",
                   p.explore.workspace_min_m[k], static_cast<int>(k));
  }
  return ParamError{};
}

}  // namespace gk::fw
