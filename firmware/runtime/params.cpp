#include "firmware/runtime/params.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>

#include "firmware/control/visual_servo.hpp"
#include "hal/protocol/ati_ft.hpp"

namespace gk::fw {
namespace {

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

const ParamDesc* find_param(std::string_view name) {
  for (const ParamDesc& d : param_table()) {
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
  const ParamError range = validate_ranges(p);
  if (!range.ok()) return range;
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
