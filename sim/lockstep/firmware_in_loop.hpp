#pragma once
// The real firmware (firmware/runtime's Firmware, the very code gripkit-fw runs) plugged into the
// lockstep harness as its LockstepController, plus a host-side client on the host bus.
//
//   Simulator sim(scenario, options);
//   FirmwareInLoop loop(sim, firmware_params_for(scenario));   // attaches, configures, set_controller
//   while (...) sim.step();
//
// Endpoints: "firmware" on arm, tool, host (and hand when the hand is enabled), "host" on the host bus
// for the HostLinkClient. All buses must be in-process (lockstep is the point).
// One controller tick at t, after the buses delivered the frames due at t:
//   1. the host task (optional; a script that reads the client's reports and queues commands);
//   2. the host client's poll(t) (frames in, ISO-TP, frames out);
//   3. hooks->before_firmware_tick(), Firmware::tick(t), hooks->after_firmware_tick().
// The hooks bracket exactly the firmware's tick (the allocation guard counts only firmware work; the
// plant and the host allocate and are not firmware).
// Value corruption (corrupt faults with PARAM nan or range, see add_value_corruption()) is applied to
// the frames on their way into the firmware: the firmware sees implausible values, the bus log shows the
// frames as the devices sent them.
// Errors: the constructor throws SimError (one line) when the parameters are refused (field: reason) or a
// bus the firmware needs is external. Not thread-safe. Not real-time code (the firmware tick inside is).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/runtime/firmware.hpp"
#include "firmware/runtime/params.hpp"
#include "hal/api/can_bus.hpp"
#include "hal/base/time.hpp"
#include "host/link/host_link_client.hpp"
#include "sim/lockstep/lockstep_controller.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"

namespace gk::sim {

class FirmwareTickHooks {
 public:
  virtual ~FirmwareTickHooks() = default;
  virtual void before_firmware_tick(const Tick& tick) = 0;
  virtual void after_firmware_tick(const Tick& tick) = 0;
};

// Something host-side that runs every tick before the host client polls (HilSession's host script).
class HostTask {
 public:
  virtual ~HostTask() = default;
  virtual void tick(const Tick& tick, host::link::HostLinkClient& host) = 0;
};

// `base` adjusted to what the scenario builds: gripper or hand enabled by the tool, CiA 402 first node,
// SMP module id, F/T base id, gripper stroke, speed, current and force constant from the plant's gripper.
fw::Params firmware_params_for(const Scenario& scenario, const fw::Params& base = fw::Params{});

// `params` with host.boot_nonce derived from the simulator seed when it is 0 (the firmware boots once per
// run: runs with the same seed are one boot replayed exactly, a different seed is another boot). The
// FirmwareInLoop applies it; the HostLinkClient gets params.host.key.
fw::Params with_boot_nonce(const fw::Params& params, std::uint64_t seed);

// What a corrupt fault with a value PARAM does to the frames of one device on their way into the firmware.
struct ValueCorruption {
  enum class Mode : std::uint8_t { kNan, kRange };
  std::string text;  // as written
  std::string bus;   // arm or tool
  std::string
      target;  // arm: node number or "nodeN"; tool: "gripper" or "ft" (or its id); empty: every device
  Mode mode = Mode::kRange;
  TimeNs start_ns = 0;
  TimeNs stop_ns = INT64_MAX;
};

class FirmwareInLoop final : public LockstepController {
 public:
  FirmwareInLoop(Simulator& sim, const fw::Params& params);
  ~FirmwareInLoop() override;
  FirmwareInLoop(const FirmwareInLoop&) = delete;
  FirmwareInLoop& operator=(const FirmwareInLoop&) = delete;

  void tick(const Tick& tick) override;

  void set_hooks(FirmwareTickHooks* hooks) { hooks_ = hooks; }
  void set_host_task(HostTask* task) { task_ = task; }
  HostTask* host_task() const { return task_; }
  // Throws SimError for a target that is not on the bus.
  void add_value_corruption(const ValueCorruption& c);

  fw::Firmware& firmware() { return *fw_; }
  const fw::Firmware& firmware() const { return *fw_; }
  host::link::HostLinkClient& host() { return *host_; }
  const host::link::HostLinkClient& host() const { return *host_; }
  Simulator& simulator() { return sim_; }
  std::uint64_t firmware_ticks() const { return fw_ticks_; }
  std::uint64_t corrupted_frames() const;

 private:
  class TamperPort;

  Simulator& sim_;
  std::unique_ptr<fw::Firmware> fw_;
  std::unique_ptr<TamperPort> arm_port_;
  std::unique_ptr<TamperPort> tool_port_;
  std::unique_ptr<host::link::HostLinkClient> host_;
  FirmwareTickHooks* hooks_ = nullptr;
  HostTask* task_ = nullptr;
  std::uint64_t fw_ticks_ = 0;
};

}  // namespace gk::sim
