#pragma once
// The deterministic one-process harness: the plant, the emulated devices and their buses in virtual
// time, with a hook for the controller (firmware or a scripted master).
//
// Buses: arm, hand, tool, host (simulator_bus_names()), 1 Mbit/s. Each is an in-process bus
// (hal/backends/inproc, the default) or an external bus given by URI (udp://GROUP:PORT,
// socketcan://IFACE) shared by the devices through taps (external_bus.hpp).
// Devices: six CiA 402 drives on arm (nodes first_node..+5 = joints 0..5), the Allegro hand on hand
// (tool "hand"), the SMP gripper (tool "gripper") and the F/T sensor on tool.
//
// One tick (step()), at t = now():
//   1. deliver the frames due at t: every in-process bus advance_to(t); external buses are polled;
//      scheduled device faults switch (estop) or fire (reboot: the devices power-cycle);
//   2. the controller's tick (LockstepController::tick);
//   3. every device's step() (receive, state machines, plant commands);
//   4. the plant steps by the tick period;
//   5. every device's publish() (periodic and sensor frames), then t += period.
// Devices power on (CANopen boot-up) and bus faults are installed on the first step, so controllers
// and endpoints attached before it see everything.
//
// Determinism: a scenario and a seed give bit-identical in-process bus logs (each bus has a digest;
// with a log directory every bus is written as a candump -L file DIR/<bus>.log, virtual time from 0).
// External buses are not deterministic (wall-clock arrival).
//
// Errors: the constructor throws SimError (one line) for a plant that cannot be built or a bus that
// cannot be opened; the first step throws SimError for a fault naming an unknown endpoint or device.
// Not thread-safe. Not real-time code (it measures its own wall time for the real-time factor).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hal/api/can_bus.hpp"
#include "hal/backends/inproc/inproc_bus.hpp"
#include "hal/base/time.hpp"
#include "sim/devices/allegro_hand.hpp"
#include "sim/devices/ati_ft_sensor.hpp"
#include "sim/devices/cia402_drive.hpp"
#include "sim/devices/smp_gripper.hpp"
#include "sim/lockstep/bus_log.hpp"
#include "sim/lockstep/external_bus.hpp"
#include "sim/lockstep/lockstep_controller.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim {

class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimulatorOptions {
  // Bus name -> URI. Missing or "inproc": an in-process bus. Unknown bus names are an error.
  std::map<std::string, std::string> bus_uris;
  std::optional<std::uint64_t> seed;  // overrides the scenario's seed
  std::string log_dir;                // candump -L files DIR/<bus>.log; empty: digests only
  std::uint32_t bitrate = 1'000'000;  // in-process buses
};

struct SimulatorStats {
  std::uint64_t ticks = 0;
  double sim_s = 0.0;         // virtual time advanced
  double wall_s = 0.0;        // wall time inside step()
  double plant_wall_s = 0.0;  // of which in the plant
  double real_time_factor() const { return wall_s > 0.0 ? sim_s / wall_s : 0.0; }
};

class Simulator {
 public:
  explicit Simulator(const Scenario& scenario, const SimulatorOptions& options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // A controller-side endpoint on an in-process bus (owned by the simulator). Throws SimError for an
  // unknown or external bus. Attach before the first step to see the boot-up messages.
  hal::inproc::InprocEndpoint& attach(std::string_view bus, std::string_view endpoint_name = "controller",
                                      const hal::inproc::InprocEndpointConfig* config = nullptr);
  void set_controller(LockstepController* controller) { controller_ = controller; }

  // One tick. kOk, or kFault once the plant's integrator failed (plant_fault() says why; the harness
  // keeps ticking the buses and devices with the plant frozen).
  Status step();
  // Steps until now() >= t (or `seconds` more of virtual time).
  Status run_until(TimeNs t);
  Status run_for(double seconds) { return run_until(now_ + from_seconds(seconds)); }

  TimeNs now() const { return now_; }
  std::uint64_t ticks() const { return tick_index_; }
  DurationNs tick_ns() const { return tick_ns_; }
  const Scenario& scenario() const { return scenario_; }
  std::uint64_t seed() const { return seed_; }
  Plant& plant() { return *plant_; }
  const SimulatorStats& stats() const { return stats_; }
  bool plant_faulted() const { return plant_faulted_; }
  const std::string& plant_fault() const { return plant_fault_; }
  // Things that were accepted but not applied (bus faults on external buses).
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Devices.
  const std::vector<std::unique_ptr<Cia402Drive>>& drives() const { return drives_; }
  Cia402Drive* drive_for_node(std::uint8_t node) const;
  SmpGripper* gripper() const { return gripper_.get(); }
  AllegroHand* hand() const { return hand_.get(); }
  AtiFtSensor* ft() const { return ft_.get(); }

  // Buses.
  std::vector<std::string> bus_names() const;
  hal::inproc::InprocBus* inproc_bus(std::string_view name) const;
  ExternalBus* external_bus(std::string_view name) const;
  std::uint64_t log_digest(std::string_view bus) const;
  std::uint64_t log_lines(std::string_view bus) const;
  // Paths of the log files written (empty without a log directory).
  std::vector<std::string> log_paths() const;

  // The emergency-stop line of every device, now (the scenario's estop faults use it too).
  void set_emergency_stop(bool active);

 private:
  struct Bus {
    std::string name;
    std::unique_ptr<hal::inproc::InprocBus> inproc;
    std::unique_ptr<ExternalBus> external;
    std::vector<std::unique_ptr<hal::inproc::InprocEndpoint>> endpoints;
    std::map<std::string, std::uint8_t> aliases;  // endpoint name or number -> endpoint index
    std::unique_ptr<BusLogWriter> log;
  };
  struct Timed {
    TimeNs at = 0;
    bool active = false;
    bool done = false;
  };
  // A bus-off held for a while: the targets do not recover by themselves and are restarted at `until`.
  struct HeldBusOff {
    std::string bus;
    std::string target;  // empty: every endpoint
    TimeNs until = 0;
    bool done = false;
  };

  Bus& bus(std::string_view name);
  hal::inproc::InprocEndpoint& add_endpoint(Bus& b, hal::inproc::InprocEndpointConfig cfg,
                                            const std::vector<std::string>& aliases);
  bool held_bus_off_target(const Bus& b, const std::vector<std::string>& names) const;
  void release_bus_off(HeldBusOff& held);
  const Bus* find_bus(std::string_view name) const;
  hal::CanBus& device_port(Bus& b, const std::string& name, const std::vector<std::string>& aliases);
  void start();

  Scenario scenario_;
  std::uint64_t seed_ = 0;
  DurationNs tick_ns_ = ms(1);
  std::unique_ptr<Plant> plant_;
  std::vector<std::unique_ptr<Bus>> buses_;
  std::vector<std::unique_ptr<Cia402Drive>> drives_;
  std::unique_ptr<AllegroHand> hand_;
  std::unique_ptr<SmpGripper> gripper_;
  std::unique_ptr<AtiFtSensor> ft_;
  struct DeviceNames {
    std::string bus, name, number;  // as fault targets: reboot:BUS[.NAME|.NUMBER]
  };
  struct Reboot {
    TimeNs at = 0;
    std::vector<std::size_t> devices;  // indices into devices_
    bool done = false;
  };
  std::vector<EmulatedDevice*> devices_;   // in step order
  std::vector<DeviceNames> device_names_;  // parallel to devices_
  std::vector<Reboot> reboots_;
  std::vector<Timed> estop_edges_;
  std::vector<HeldBusOff> held_bus_offs_;
  LockstepController* controller_ = nullptr;
  bool started_ = false;
  TimeNs now_ = 0;
  std::uint64_t tick_index_ = 0;
  bool plant_faulted_ = false;
  std::string plant_fault_;
  std::vector<std::string> warnings_;
  SimulatorStats stats_;
};

}  // namespace gk::sim
