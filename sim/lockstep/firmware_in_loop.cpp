#include "sim/lockstep/firmware_in_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "hal/protocol/ati_ft.hpp"
#include "hal/protocol/smp.hpp"
#include "sim/devices/noise.hpp"

namespace gk::sim {

fw::Params firmware_params_for(const Scenario& scenario, const fw::Params& base) {
  fw::Params p = base;
  p.gripper.enabled = scenario.plant.tool == ToolKind::kGripper;
  p.hand.enabled = scenario.plant.tool == ToolKind::kHand;
  p.arm.first_node = scenario.first_node;
  p.gripper.module_id = scenario.gripper.module;
  p.ft.base_id = scenario.ft.base;
  p.hand.device_id = scenario.hand.device;
  if (p.gripper.enabled) {
    const GripperConfig& g = scenario.plant.gripper;
    p.gripper.max_opening_m = g.max_opening_m;
    p.gripper.max_speed_m_s = g.max_opening_rate_m_s;
    p.gripper.max_current_a = std::min(g.max_current_a, scenario.gripper.max_current_a);
    p.gripper.force_constant_n_per_a = g.force_constant_n_per_a;
    p.gripper.force_limit_max_n =
        std::min(p.gripper.force_limit_max_n, p.gripper.max_current_a * g.force_constant_n_per_a);
  }
  return p;
}

fw::Params with_boot_nonce(const fw::Params& params, std::uint64_t seed) {
  fw::Params p = params;
  if (p.host.boot_nonce == 0) {
    const std::uint64_t d = derive_seed(seed, "firmware-boot-nonce");
    p.host.boot_nonce = static_cast<std::int32_t>(((d >> 32) ^ d) & 0x7FFFFFFFu);
    if (p.host.boot_nonce == 0) p.host.boot_nonce = 1;
  }
  return p;
}

// The firmware's port on a bus: passes everything through, replacing values of selected devices' frames
// while a value corruption is active.
class FirmwareInLoop::TamperPort final : public hal::CanBus {
 public:
  TamperPort(hal::CanBus& inner, bool arm_bus, const fw::Params& params)
      : inner_(inner), arm_bus_(arm_bus), params_(params) {}
  Status send(const hal::CanFrame& frame, TimeNs deadline_ns) override {
    return inner_.send(frame, deadline_ns);
  }
  Status receive(hal::CanFrame& out) override {
    const Status s = inner_.receive(out);
    if (s == Status::kOk && !corruptions_.empty()) tamper(out);
    return s;
  }
  Status set_filters(std::span<const hal::CanFilter> filters) override { return inner_.set_filters(filters); }
  hal::BusErrorCounters error_state() const override { return inner_.error_state(); }
  const hal::CanBusCounters& counters() const override { return inner_.counters(); }
  const char* name() const override { return inner_.name(); }

  void set_now(TimeNs now) { now_ = now; }
  // False for a target this bus does not have.
  bool add(const ValueCorruption& c) {
    Resolved r;
    r.c = c;
    if (arm_bus_) {
      if (!c.target.empty()) {
        const std::string n = c.target.rfind("node", 0) == 0 ? c.target.substr(4) : c.target;
        char* end = nullptr;
        const long v = std::strtol(n.c_str(), &end, 0);
        if (n.empty() || *end != '\0' || v < 1 || v > 127) return false;
        r.node = static_cast<int>(v);
      }
    } else if (!c.target.empty()) {
      if (c.target == "gripper" || c.target == std::to_string(params_.gripper.module_id))
        r.tool_device = 1;
      else if (c.target == "ft" || c.target == std::to_string(params_.ft.base_id))
        r.tool_device = 2;
      else
        return false;
    }
    corruptions_.push_back(r);
    return true;
  }
  std::uint64_t corrupted() const { return corrupted_; }

 private:
  // Targets resolved at add(): arm node (-1: all), tool device (0 all, 1 gripper, 2 F/T).
  struct Resolved {
    ValueCorruption c;
    int node = -1;
    int tool_device = 0;
  };

  bool matches(const Resolved& r, const hal::CanFrame& f) const {
    if (arm_bus_) return r.node < 0 || static_cast<int>(f.id & 0x7F) == r.node;
    const std::uint32_t module = static_cast<std::uint32_t>(params_.gripper.module_id);
    const bool smp = f.id == (0x700u | module) || f.id == (0x300u | module);
    const bool ft = (f.id >> 4) == static_cast<std::uint32_t>(params_.ft.base_id);
    return r.tool_device == 0 ? (smp || ft) : r.tool_device == 1 ? smp : ft;
  }

  void tamper(hal::CanFrame& f) {
    if (f.error || f.rtr) return;
    for (const Resolved& r : corruptions_) {
      const ValueCorruption& c = r.c;
      if (now_ < c.start_ns || now_ >= c.stop_ns || !matches(r, f)) continue;
      bool changed = false;
      if (arm_bus_) {
        // TPDO1 0x180+n: statusword u16, position actual i32 -> far outside any joint range.
        if ((f.id & ~0x7Fu) == 0x180 && f.len >= 6) {
          const std::int32_t v = std::numeric_limits<std::int32_t>::max() - 7;
          std::memcpy(&f.data[2], &v, 4);
          changed = true;
        }
      } else {
        const std::uint32_t module = static_cast<std::uint32_t>(params_.gripper.module_id);
        if (f.id == (0x700u | module) && f.len >= 6 &&
            (f.data[1] == proto::smp::cmd::kGetState || f.data[1] == proto::smp::cmd::kMoveBlocked ||
             f.data[1] == proto::smp::cmd::kPosReached)) {
          // SMP position (f32, mm): NaN, or a position far beyond the stroke.
          const float v =
              c.mode == ValueCorruption::Mode::kNan ? std::numeric_limits<float>::quiet_NaN() : 1.0e6f;
          std::memcpy(&f.data[2], &v, 4);
          changed = true;
        } else if ((f.id >> 4) == static_cast<std::uint32_t>(params_.ft.base_id) && (f.id & 0xF) <= 1 &&
                   f.len >= 6) {
          // F/T gauges (int16): large readings, below the saturation marker (a huge, implausible wrench).
          const std::size_t first = (f.id & 0xF) == 0 ? 2 : 0;
          for (std::size_t i = first; i + 1 < f.len; i += 2) {
            f.data[i] = 0x75;
            f.data[i + 1] = 0x30;
          }
          changed = true;
        }
      }
      if (changed) {
        ++corrupted_;
        return;
      }
    }
  }

  hal::CanBus& inner_;
  bool arm_bus_;
  fw::Params params_;
  TimeNs now_ = 0;
  std::vector<Resolved> corruptions_;
  std::uint64_t corrupted_ = 0;
};

FirmwareInLoop::FirmwareInLoop(Simulator& sim, const fw::Params& params)
    : sim_(sim), fw_(std::make_unique<fw::Firmware>()) {
  for (const char* b : {"arm", "tool", "host", "hand"}) {
    if (sim.inproc_bus(b) == nullptr)
      throw SimError(std::string("firmware in the loop: bus ") + b + " is not in-process");
  }
  hal::CanBus& arm = sim.attach("arm", "firmware");
  hal::CanBus& tool = sim.attach("tool", "firmware");
  hal::CanBus& host_fw = sim.attach("host", "firmware");
  hal::CanBus* hand = params.hand.enabled ? &sim.attach("hand", "firmware") : nullptr;
  host::link::HostLinkClientConfig hc;
  hc.key = params.host.key;
  host_ = std::make_unique<host::link::HostLinkClient>(sim.attach("host", "host"), hc);
  arm_port_ = std::make_unique<TamperPort>(arm, true, params);
  tool_port_ = std::make_unique<TamperPort>(tool, false, params);
  const fw::Params booted = with_boot_nonce(params, sim.seed());
  fw::ParamError err;
  if (fw_->configure(booted, {arm_port_.get(), hand, tool_port_.get(), &host_fw}, &err) != Status::kOk) {
    std::string where = err.field;
    if (err.index >= 0) where += "[" + std::to_string(err.index) + "]";
    throw SimError("firmware parameters refused: " + where + ": " + err.reason);
  }
  sim.set_controller(this);
}

FirmwareInLoop::~FirmwareInLoop() {
  sim_.set_controller(nullptr);
}

void FirmwareInLoop::add_value_corruption(const ValueCorruption& c) {
  if (c.bus == "arm") {
    if (!arm_port_->add(c)) throw SimError("fault '" + c.text + "': no node '" + c.target + "' on bus arm");
  } else if (c.bus == "tool") {
    if (!tool_port_->add(c))
      throw SimError("fault '" + c.text + "': no device '" + c.target + "' on bus tool (gripper, ft)");
  } else {
    throw SimError("fault '" + c.text + "': value corruption applies to bus arm or tool");
  }
}

std::uint64_t FirmwareInLoop::corrupted_frames() const {
  return arm_port_->corrupted() + tool_port_->corrupted();
}

void FirmwareInLoop::tick(const Tick& tick) {
  if (task_) task_->tick(tick, *host_);
  host_->poll(tick.now_ns);
  arm_port_->set_now(tick.now_ns);
  tool_port_->set_now(tick.now_ns);
  if (hooks_) hooks_->before_firmware_tick(tick);
  fw_->tick(tick.now_ns);
  if (hooks_) hooks_->after_firmware_tick(tick);
  ++fw_ticks_;
}

}  // namespace gk::sim
