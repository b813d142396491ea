#pragma once
// The firmware workload of `gripkit bench loop`: a lockstep run of a scenario (plant, emulated devices,
// the real Firmware, a host script that resets and sends the scenario's grasp, as HilSession does) records
// what every firmware bus port returned, tick by tick; ReplayFirmware then ticks a second, identically
// configured Firmware against that stream on a real-time thread, without the plant.
//
// Why a replay: gripkit-fw runs only the firmware (the plant is another process), and a Simbody step in
// the periodic thread would measure the plant, not the firmware. The firmware is deterministic and sees
// only its buses and the tick time, so fed the recorded frames, send statuses and bus error states at
// the recorded tick times it does exactly the work it did in the lockstep run (every module, the same
// grasp sequence). Each frame it sends is compared with the recorded one: tx_mismatches() == 0 proves
// the replay is faithful.
// At the end of the stream the firmware is configured again and the stream restarts (wraps()).
//
// Recording is not real-time code (it allocates, runs the plant). ReplayFirmware::tick() is real-time
// safe: no allocation, bounded by the recorded frames of the tick.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/runtime/cost_stats.hpp"
#include "firmware/runtime/firmware.hpp"
#include "firmware/runtime/params.hpp"
#include "firmware/runtime/time_source.hpp"
#include "hal/api/can_bus.hpp"
#include "hal/base/time.hpp"

namespace gk::tools::bench {

inline constexpr std::size_t kPortCount = 4;  // arm, hand, tool, host (FirmwareBuses order)
const char* port_name(std::size_t port);

// What one firmware port saw. Tick k's frames are rx[rx_begin[k] .. rx_begin[k+1]) (the same for tx);
// configure-time traffic belongs to tick 0.
struct PortTrack {
  bool present = false;
  std::vector<hal::CanFrame> rx;
  std::vector<std::uint32_t> rx_begin{0};
  std::vector<hal::CanFrame> tx;
  std::vector<Status> tx_status;
  std::vector<std::uint32_t> tx_begin{0};
  std::vector<hal::BusErrorCounters> state;  // per tick, before the firmware's tick
};

struct Recording {
  std::string scenario;
  std::string firmware_config;  // parameter file used ("" = defaults)
  fw::Params params;            // as configured (firmware_params_for applied)
  std::vector<TimeNs> tick_ns;
  std::array<PortTrack, kPortCount> ports;
  // The run as the host script saw it.
  std::string outcome = "incomplete";
  double outcome_time_s = 0.0;
  std::uint32_t grasp_attempts = 0;
  double wall_s = 0.0;  // recording time
  std::uint64_t frames() const;
};

struct RecordOptions {
  std::string scenario = "pick-box";
  std::string firmware_config;  // "" = the cell's default (tools/gripkit/cell_config.hpp)
  double duration_s = 0.0;      // virtual seconds; 0 = the scenario's
};

// Loads `path` (or the cell's default, tools/gripkit/cell_config.hpp) into params; throws UsageError
// (tools/gripkit/command.hpp) when the file is missing or refused.
fw::Params load_firmware_params(const std::string& path, std::string* used = nullptr);

// Runs the scenario in lockstep and records it. Throws UsageError / Failure with one line.
Recording record_scenario(const RecordOptions& options);

// A TimeSource that also keeps every reading of the current tick, so that a tick's module costs can be
// recovered even across re-configurations (which reset the executive's own statistics).
class LoggingClock final : public fw::TimeSource {
 public:
  static constexpr std::size_t kMaxReads = 2 + 2 * fw::Executive::kMaxModules;
  TimeNs now_ns() override;
  void clear() { n_ = 0; }
  std::size_t reads() const { return n_; }
  TimeNs read(std::size_t i) const { return log_[i]; }

 private:
  std::array<TimeNs, kMaxReads> log_{};
  std::size_t n_ = 0;
};

class ReplayPort final : public hal::CanBus {
 public:
  ReplayPort() = default;
  void bind(const PortTrack* track, const char* name) {
    track_ = track;
    name_ = name;
  }
  void begin_tick(std::size_t k);
  Status send(const hal::CanFrame& frame, TimeNs deadline_ns) override;
  Status receive(hal::CanFrame& out) override;
  Status set_filters(std::span<const hal::CanFilter>) override { return Status::kOk; }
  hal::BusErrorCounters error_state() const override { return state_; }
  const hal::CanBusCounters& counters() const override { return counters_; }
  const char* name() const override { return name_; }
  std::uint64_t tx_mismatches() const { return mismatches_; }

 private:
  const PortTrack* track_ = nullptr;
  const char* name_ = "";
  std::size_t rx_pos_ = 0, rx_end_ = 0, tx_pos_ = 0, tx_end_ = 0;
  hal::BusErrorCounters state_{};
  hal::CanBusCounters counters_{};
  std::uint64_t mismatches_ = 0;
};

class ReplayFirmware {
 public:
  explicit ReplayFirmware(const Recording& recording);
  ReplayFirmware(const ReplayFirmware&) = delete;
  ReplayFirmware& operator=(const ReplayFirmware&) = delete;

  // Configures the firmware on the replay ports (tick 0). Throws Failure when it is refused.
  void configure();
  // One base tick: the next recorded tick (at its recorded time); at the end of the stream the firmware
  // is configured again first. Records per-module and total costs (fw::CostStats, as the executive does).
  void tick();

  const fw::Firmware& firmware() const { return *fw_; }
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t wraps() const { return wraps_; }
  std::uint64_t tx_mismatches() const;
  std::size_t module_count() const { return modules_; }
  const char* module_name(std::size_t i) const { return names_[i]; }
  const fw::CostStats& module_cost(std::size_t i) const { return module_cost_[i]; }
  std::uint64_t module_runs(std::size_t i) const { return module_cost_[i].count(); }
  const fw::CostStats& tick_cost() const { return tick_cost_; }

 private:
  void configure_firmware();

  const Recording& rec_;
  std::unique_ptr<fw::Firmware> fw_;
  std::array<ReplayPort, kPortCount> ports_{};
  LoggingClock clock_;
  std::size_t k_ = 0;  // next recorded tick
  std::uint64_t ticks_ = 0;
  std::uint64_t wraps_ = 0;
  std::size_t modules_ = 0;
  std::array<const char*, fw::Executive::kMaxModules> names_{};
  std::array<fw::CostStats, fw::Executive::kMaxModules> module_cost_{};
  fw::CostStats tick_cost_;
};

}  // namespace gk::tools::bench
