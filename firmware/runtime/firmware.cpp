#include "firmware/runtime/firmware.hpp"

#include <cmath>

#include "firmware/runtime/fault_codes.hpp"
#include "firmware/runtime/params_configs.hpp"

namespace gk::fw {
namespace {

DurationNs period_of(double hz) {
  return static_cast<DurationNs>(std::llround(1e9 / hz));
}

// Driver and module configs: the parameter fields come from the generated builders
// (firmware/runtime/params_configs.hpp); what is derived from several parameters is set here.
hal::Cia402ArmConfig arm_config(const Params& p, DurationNs sync_period_ns) {
  hal::Cia402ArmConfig c = arm_driver_config(p);
  c.sync_period_ns = sync_period_ns;
  return c;
}

hal::AtiFtConfig ft_config(const Params& p) {
  hal::AtiFtConfig c = ft_driver_config(p);
  for (std::size_t r = 0; r < 6; ++r) {
    for (std::size_t k = 0; k < 6; ++k)
      c.calibration.matrix[r][k] = static_cast<float>(p.ft.matrix[r * 6 + k]);
  }
  c.calibration.counts_per_unit.force = static_cast<std::uint32_t>(std::llround(p.ft.counts_per_force));
  c.calibration.counts_per_unit.torque = static_cast<std::uint32_t>(std::llround(p.ft.counts_per_torque));
  c.calibration.units.force = static_cast<std::uint8_t>(proto::ati_ft::ForceUnit::kN);
  c.calibration.units.torque = static_cast<std::uint8_t>(proto::ati_ft::TorqueUnit::kNm);
  return c;
}

SafetyConfig safety_config(const Params& p, const FirmwareBuses& b) {
  SafetyConfig c = safety_supervisor_config(p);
  auto watch = [&c](DeviceSlot slot, bool on, DeviceRole role, std::int32_t timeout_ms) {
    c.devices[static_cast<std::size_t>(slot)] =
        DeviceWatchConfig{on, role, static_cast<double>(timeout_ms) * 1e-3};
  };
  watch(DeviceSlot::kArm, p.arm.enabled, DeviceRole::kArmDrive, p.safety.arm_timeout_ms);
  watch(DeviceSlot::kGripper, p.gripper.enabled, DeviceRole::kGripper, p.safety.gripper_timeout_ms);
  watch(DeviceSlot::kFtSensor, p.ft.enabled, DeviceRole::kFtSensor, p.safety.ft_timeout_ms);
  watch(DeviceSlot::kHand, p.hand.enabled, DeviceRole::kHand, p.safety.hand_timeout_ms);
  c.host_watchdog_enabled = p.host.enabled && p.host.watchdog_ms > 0;
  c.host_timeout_s =
      p.host.watchdog_ms > 0 ? static_cast<double>(p.host.watchdog_ms) * 1e-3 : 1.0;  // > 0 always
  c.bus_enabled = {p.arm.enabled && b.arm, p.hand.enabled && b.hand,
                   (p.gripper.enabled || p.ft.enabled) && b.tool, p.host.enabled && b.host};
  return c;
}

// Configures one driver on `bus` and routes the frames `rx` receives to it (a full route table fails too).
template <typename Driver, typename Config>
bool attach_driver(Driver& driver, const Config& config, hal::CanBus& bus, hal::FrameDispatcher& rx) {
  return driver.configure(config, bus) == Status::kOk && driver.add_routes(rx) == Status::kOk;
}

HandModuleConfig hand_module_config(const Params& p) {
  const ExploreParams& e = p.explore;
  HandModuleConfig h;
  PotentialFieldControllerConfig& c = h.controller;
  c.field.softening_m = e.softening_m;
  c.field.grid_spacing_m = e.grid_spacing_m;
  c.field.max_grid_attractors = static_cast<std::uint32_t>(e.max_grid_attractors);
  c.field.contact_charge = e.contact_charge;
  c.field.workspace_min_m = to_vec3(e.workspace_min_m);
  c.field.workspace_max_m = to_vec3(e.workspace_max_m);
  for (std::size_t k = 0; k < static_cast<std::size_t>(kRcpFingertips); ++k) {
    c.field.gain[k] = e.fingertip_gain;
    c.field.max_speed_m_s[k] = e.fingertip_max_speed_m_s;
  }
  // The TCP is a control point of the field (explore.tcp_field_gain), carries the fingers (follows their mean
  // velocity) and stays above its floor; the fingertips stay above theirs.
  c.field.gain[kRcpTcp] = e.tcp_field_gain;
  c.field.tcp_follow = e.tcp_follow;
  c.field.tcp_tangential_to_tips = false;
  c.field.max_speed_m_s[kRcpTcp] = e.tcp_max_speed_m_s;
  c.field.reconfiguration.stall_tcp_speed_m_s = e.stall_speed_m_s;
  c.field.reconfiguration.stall_rcp_speed_m_s = e.stall_speed_m_s;
  c.field.reconfiguration.stall_time_s = e.stall_time_s;
  c.field.reconfiguration.small_duration_s = e.small_duration_s;
  c.field.speed_window_s = e.stall_window_s;
  c.field.reconfiguration.max_small_failures = e.max_small_failures;
  c.vmc.arm_q_min = to_joint_vec(p.arm.joint_min_rad);
  c.vmc.arm_q_max = to_joint_vec(p.arm.joint_max_rad);
  c.vmc.torque_limit_n_m = p.hand.torque_limit;
  c.vmc.arm_weight = e.arm_weight;
  c.vmc.kp_n_m_per_rad = HandJointVec::Constant(e.joint_kp_n_m_per_rad);
  c.vmc.kd_n_m_s_per_rad = HandJointVec::Constant(e.joint_kd_n_m_s_per_rad);
  c.min_contact_force_n = e.min_contact_force_n;

  AffordanceExecutionConfig& x = h.execution;
  x.workspace_min_m = to_vec3(e.workspace_min_m);
  x.workspace_max_m = to_vec3(e.workspace_max_m);
  x.arm_enabled = e.arm_enabled;
  x.tcp_gain_per_s = e.tcp_gain_per_s;
  x.tcp_max_speed_m_s = e.tcp_max_speed_m_s;
  x.fingertip_max_speed_m_s = e.fingertip_max_speed_m_s;
  x.approach_tolerance_m = e.approach_tolerance_m;
  x.approach_timeout_s = e.approach_timeout_s;
  x.approach_standoff_m = e.approach_standoff_m;
  x.close_speed_m_s = e.close_speed_m_s;
  x.close_timeout_s = e.close_timeout_s;
  x.lift_speed_m_s = e.lift_speed_m_s;
  x.lift_timeout_s = e.lift_timeout_s;
  x.hold_time_s = e.hold_time_s;
  x.grip_force_n = e.grip_force_n;
  x.reshape_rise_m = e.reshape_rise_m;
  x.reshape_speed_rad_s = e.reshape_speed_rad_s;
  x.reshape_tolerance_rad = e.reshape_tolerance_rad;
  x.plan.opening_m = e.preshape_offset_m;
  x.plan.squeeze_m = e.squeeze_depth_m;
  x.plan.clearance_m = e.approach_clearance_m;

  h.arm_enabled = e.arm_enabled;
  h.tcp_floor_height_m = e.tcp_floor_height_m;
  h.tip_floor_height_m = e.tip_floor_height_m;
  h.arm_windup_gain_per_s = e.arm_windup_gain_per_s;
  h.contact_debounce_ticks = e.contact_debounce_ticks;
  h.stream_spacing_m = e.stream_spacing_m;
  h.batch_period_ns = ms(e.batch_period_ms);
  h.status_period_ns = ms(e.status_period_ms);
  h.arm_feedback_gap_ns = static_cast<DurationNs>(std::llround(2.5e9 / p.arm.sync_rate_hz));
  h.hand_feedback_gap_ns = static_cast<DurationNs>(std::llround(2.5e6 * p.hand.period_ms));
  return h;
}

}  // namespace

Firmware::Firmware()
    : host_step_("host-link", host_),
      ft_step_("ft-driver", ft_),
      arm_step_("arm-driver", arm_),
      gripper_step_("gripper-driver", gripper_),
      hand_step_("hand-driver", hand_) {}

Status Firmware::fail(ParamError* out, const char* field, const char* reason) {
  if (out) {
    *out = ParamError{};
    out->field = field;
    out->reason = reason;
  }
  configured_ = false;
  return Status::kInvalid;
}

Status Firmware::configure(const Params& params, const FirmwareBuses& buses, ParamError* error) {
  configured_ = false;
  const ParamError e = validate(params);
  if (!e.ok()) {
    if (error) *error = e;
    return Status::kInvalid;
  }
  if (params.arm.enabled && !buses.arm) return fail(error, "arm.enabled", "no arm bus given");
  if (params.hand.enabled && !buses.hand) return fail(error, "hand.enabled", "no hand bus given");
  if (params.gripper.enabled && !buses.tool) return fail(error, "gripper.enabled", "no tool bus given");
  if (params.ft.enabled && !buses.tool) return fail(error, "ft.enabled", "no tool bus given");
  if (params.host.enabled && !buses.host) return fail(error, "host.enabled", "no host bus given");
  params_ = params;
  const Status s = build(buses, error);
  configured_ = s == Status::kOk;
  return s;
}

Status Firmware::build(const FirmwareBuses& buses, ParamError* error) {
  const Params& p = params_;
  const std::int32_t base = p.executive.base_rate_hz;
  if (executive_.configure(period_of(base)) != Status::kOk)
    return fail(error, "executive.base_rate_hz", "invalid");
  topics_ = Topics{};
  pump_.clear();
  host_commands_ = HostCommandModule{};
  collision_module_ = CollisionModule{};
  safety_module_ = SafetyModule{};
  sequencer_module_ = SequencerModule{};
  servo_module_ = ServoModule{};
  arm_module_ = ArmModule{};
  gripper_module_ = GripperModule{};
  status_module_ = StatusModule{};

  const std::uint32_t arm_div = p.arm.enabled ? rate_divider(base, p.arm.sync_rate_hz).value() : 1;
  const std::uint32_t gripper_div = p.gripper.enabled ? rate_divider(base, p.gripper.rate_hz).value() : 1;
  const std::uint32_t ft_div = p.ft.enabled ? rate_divider(base, p.ft.rate_hz).value() : 1;
  const std::uint32_t status_div = p.host.enabled ? rate_divider(base, p.host.status_rate_hz).value() : 1;
  const std::uint32_t hand_div = rate_divider(base, 1000.0 / p.hand.period_ms).value_or(1);

  // Drivers and their routes: one dispatcher per bus, pumped every base tick.
  auto open_rx = [this](hal::FrameDispatcher& rx, hal::CanBus& bus) {
    rx.bind(bus);
    rx.clear_routes();
    return pump_.add(rx) == Status::kOk;
  };
  if (p.arm.enabled && !(open_rx(arm_rx_, *buses.arm) &&
                         attach_driver(arm_, arm_config(p, base_period_ns() * arm_div), *buses.arm, arm_rx_)))
    return fail(error, "arm", "rejected by the CiA 402 driver");
  if (p.hand.enabled &&
      !(open_rx(hand_rx_, *buses.hand) && attach_driver(hand_, hand_driver_config(p), *buses.hand, hand_rx_)))
    return fail(error, "hand", "rejected by the Allegro driver");
  if ((p.gripper.enabled || p.ft.enabled) && !open_rx(tool_rx_, *buses.tool))
    return fail(error, "tool", "no room for the tool bus");
  if (p.gripper.enabled && !attach_driver(gripper_, gripper_driver_config(p), *buses.tool, tool_rx_))
    return fail(error, "gripper", "rejected by the SMP driver");
  if (p.ft.enabled && !attach_driver(ft_, ft_config(p), *buses.tool, tool_rx_))
    return fail(error, "ft", "rejected by the F/T driver (calibration?)");
  if (p.host.enabled) {
    if (!(open_rx(host_rx_, *buses.host) && attach_driver(host_, host_link_config(p), *buses.host, host_rx_)))
      return fail(error, "host", "rejected by the host link");
  }

  // Modules.
  SafetyDevices sd;
  sd.arm = arm();
  sd.gripper = gripper();
  sd.ft = ft_sensor();
  sd.hand = hand();
  sd.host = host_link();
  sd.buses = {p.arm.enabled ? buses.arm : nullptr, p.hand.enabled ? buses.hand : nullptr,
              (p.gripper.enabled || p.ft.enabled) ? buses.tool : nullptr,
              p.host.enabled ? buses.host : nullptr};
  if (safety_module_.configure(safety_config(p, buses), sd, topics_, ms(p.safety.reset_settle_ms)) !=
      Status::kOk)
    return fail(error, "safety", "rejected by the safety supervisor");
  if (p.ft.enabled && collision_module_.configure(collision_config(p), ft_, topics_) != Status::kOk)
    return fail(error, "collision", "rejected by the collision detector");
  if (p.arm.enabled) {
    // Two lost SYNC cycles and more: a gap in the arm's feedback.
    const DurationNs arm_gap = static_cast<DurationNs>(std::llround(2.5e9 / p.arm.sync_rate_hz));
    if (sequencer_module_.configure(sequencer_config(p), topics_, arm_, arm_gap) != Status::kOk)
      return fail(error, "sequencer", "rejected by the grasp sequencer");
    if (servo_module_.configure(servo_config(p), topics_) != Status::kOk)
      return fail(error, "servo", "rejected by the visual servo");
    if (arm_module_.configure(trajectory_config(p), arm_, topics_) != Status::kOk)
      return fail(error, "motion", "rejected by the trajectory generator");
  }
  if (p.gripper.enabled && gripper_module_.configure(force_stop_config(p), gripper_, topics_,
                                                     p.gripper.auto_reference) != Status::kOk)
    return fail(error, "gripper", "rejected by the force-stop logic");
  if (p.host.enabled) {
    host_commands_.configure(host_, topics_);
    status_module_.configure(host_, StatusSources{arm(), gripper(), ft_sensor()}, topics_);
  }
  if (p.hand.enabled &&
      hand_module_.configure(hand_module_config(p), hand_, host_link(), arm(), topics_) != Status::kOk)
    return fail(error, "explore", "rejected by the potential-field controller");

  // Schedule: registration order is run order within a tick. The first refusal is kept.
  Status s = Status::kOk;
  auto add = [this, &s](Module& m, std::uint32_t div, std::uint32_t phase) {
    if (s == Status::kOk) s = executive_.add(m, div, div > 1 ? phase % div : 0);
  };
  add(pump_, 1, 0);
  if (p.host.enabled) {
    add(host_step_, 1, 0);
    add(host_commands_, 1, 0);
  }
  if (p.ft.enabled) {
    add(ft_step_, ft_div, 0);
    add(collision_module_, ft_div, 0);
  }
  add(safety_module_, 1, 0);
  if (p.arm.enabled) {
    add(sequencer_module_, arm_div, 0);
    add(servo_module_, arm_div, 0);
    add(arm_module_, arm_div, 0);
    add(arm_step_, arm_div, 0);
  }
  if (p.gripper.enabled) {
    add(gripper_module_, gripper_div, 1);
    add(gripper_step_, gripper_div, 1);
  }
  if (p.hand.enabled) {
    add(hand_module_, hand_div, 2);
    add(hand_step_, hand_div, 2);
  }
  if (p.host.enabled) add(status_module_, status_div, 3);
  if (s != Status::kOk) return fail(error, "executive", "schedule does not fit");
  return Status::kOk;
}

void Firmware::tick(TimeNs now_ns) {
  if (!configured_) return;
  executive_.tick(now_ns);
}

}  // namespace gk::fw
