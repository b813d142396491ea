#pragma once
// A lockstep HIL run: the scenario's plant and emulated devices, the real Firmware in the loop
// (firmware_in_loop.hpp) and a host script that commands it over the host link as a real host would.
// `gripkit run` and the tests in tests/hil drive it.
//
// Host script (HostLinkClient on the host bus, keyed with params.host.key; only what arrives over the
// link is used; from the first StatusReport on the client authenticates every command under the
// firmware's session and sends a Heartbeat every 100 ms; the firmware's boot nonce derives from the
// seed, with_boot_nonce()):
//   1. wait for the firmware's first StatusReport, then for Telemetry with arm positions (the drives
//      stream TPDOs: bring-up done), at most reset_fallback_s;
//   2. send a ResetCommand (the firmware moves nothing before a first reset), wait reset_wait_s;
//   3. send the scenario's grasp as a GraspCommand (grasp_command_for());
//   4. wait for the StatusReport of that command with a final outcome. A rejection because the arm or the
//      safety supervisor was not ready yet is retried from step 2 (at most max_attempts in all).
// Without a grasp block (or with HilOptions::grasp false) the script stops after step 2.
// The run ends settle_s after the final outcome, or at the duration.
//
// Ground truth (from the plant, for the result only; the firmware never sees it): a LiftProbe
// (ground_truth.hpp) on the grasped object, its window open while the firmware's sequencer is in lift or
// verify, and any probe added with add_probe(), all sampled after every step.
// Errors: the constructor throws SimError / ScenarioError (one line). Not real-time code.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware/runtime/params.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/lockstep/grasp_script.hpp"
#include "sim/lockstep/ground_truth.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"

namespace gk::sim {

// The scenario's grasp block as the host sends it: world TCP poses (the plant's TCP between the pads)
// converted to the firmware's arm base frame and tool point (the flange: the firmware's kinematics carry
// no tool offset), approach along pre-grasp -> grasp, opening = width + opening_margin_m (at most the
// stroke; the full stroke for width 0), force = force_n (default 40 N).
hal::GraspCommand grasp_command_for(const Scenario& scenario, const Plant& plant, std::uint32_t id,
                                    double opening_margin_m = 0.012);

// Faults a value corruption stands for (corrupt:BUS[.NODE]@T:nan|range); parse_fault handles the rest.
// Returns false when `text` is not such a fault (it may still be a bus corrupt with a probability).
bool parse_value_corruption(const std::string& text, ValueCorruption& out, std::string& error);

// Fault kinds accepted by gripkit run, with a line of help each (drop ... vision-stale).
struct FaultKindInfo {
  const char* name;
  const char* syntax;
  const char* help;
};
const std::vector<FaultKindInfo>& fault_kinds();

// Adds `spec` to the scenario (bus and device faults) or to `corruptions` (value corruption); reserved
// kinds (vision-stale) are accepted and listed in `reserved`. False with `error` for a bad spec.
bool add_fault(Scenario& scenario, const std::string& spec, std::vector<ValueCorruption>& corruptions,
               std::vector<std::string>& reserved, std::string& error);

struct HilOptions {
  fw::Params params;                 // firmware parameters before firmware_params_for() adapts them
  SimulatorOptions sim;              // seed, log directory (buses are always in-process here)
  std::optional<double> duration_s;  // virtual-time limit (default: the scenario's)
  bool grasp = true;                 // send the scenario's grasp (when it has one)
  std::vector<ValueCorruption> corruptions;
  double reset_fallback_s = 3.0;  // reset even without arm telemetry after this long
  double reset_wait_s = 0.6;      // after a reset, before the grasp
  int max_attempts = 6;
  double settle_s = 0.3;  // keep running after the final outcome
  bool stop_at_outcome = true;
  FirmwareTickHooks* hooks = nullptr;
};

struct HilFault {
  std::uint16_t code = 0;
  std::string name;  // supervisor fault code name ("device-stale", ...)
  hal::DeviceId device = hal::DeviceId::kFirmware;
  std::uint8_t detail = 0;
  std::uint16_t device_error = 0;
  double time_s = 0.0;  // firmware time of the fault
};

struct HilBus {
  std::string name;
  std::uint64_t digest = 0;
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  double load = 0.0;
  std::string log_path;  // empty without a log directory
};

struct HilResult {
  bool finished = false;  // a final outcome arrived
  hal::GraspOutcome outcome = hal::GraspOutcome::kNone;
  hal::GraspReason reason = hal::GraspReason::kNone;  // of the final status
  std::string reason_name;
  double outcome_time_s = 0.0;
  double grasp_sent_s = 0.0;   // when the (last) GraspCommand was queued
  std::uint32_t attempts = 0;  // GraspCommands sent
  std::uint32_t resets = 0;    // ResetCommands sent
  std::vector<HilFault> faults;
  std::vector<HilPhase> phases;         // phase changes seen in StatusReports
  double lift_height_m = 0.0;           // ground truth: highest rise of the object during lift and verify
  double final_rise_m = 0.0;            // ground truth: object rise at the end of the run
  double reported_lift_height_m = 0.0;  // highest StatusReport::lift_height_m
  double duration_s = 0.0;
  std::uint64_t ticks = 0;
  double wall_s = 0.0;
  double real_time_factor = 0.0;
  double plant_wall_s = 0.0;
  std::vector<HilBus> buses;
  std::uint64_t corrupted_frames = 0;
};

// A FaultReport as the host received it, with its names.
HilFault to_hil_fault(const hal::FaultReport& f);

// The outcome name for reports: the wire outcome, or "incomplete" when none arrived.
std::string outcome_name(const HilResult& r);

class HilSession {
 public:
  HilSession(const Scenario& scenario, const HilOptions& options);
  ~HilSession();
  HilSession(const HilSession&) = delete;
  HilSession& operator=(const HilSession&) = delete;

  // One tick. kFault once the plant failed (the run goes on with the plant frozen).
  Status step();
  // True once the run should end (outcome + settle, or the duration).
  bool done() const;
  // Steps until done(); `progress` (optional) is called every progress_s of virtual time.
  HilResult run(const std::function<void(const HilSession&)>& progress = {}, double progress_s = 1.0);
  HilResult result() const;

  Simulator& sim() { return *sim_; }
  const Simulator& sim() const { return *sim_; }
  FirmwareInLoop& loop() { return *loop_; }
  const FirmwareInLoop& loop() const { return *loop_; }
  fw::Firmware& firmware() { return loop_->firmware(); }
  const fw::Firmware& firmware() const { return loop_->firmware(); }
  host::link::HostLinkClient& host() { return loop_->host(); }
  const host::link::HostLinkClient& host() const { return loop_->host(); }
  const Scenario& scenario() const { return scenario_; }
  TimeNs end_ns() const { return end_ns_; }
  // The GraspCommand the script sends (valid when the scenario has a grasp).
  const hal::GraspCommand& grasp_command() const { return command_; }
  // The latest phase the host saw.
  hal::SequencerPhase host_phase() const;
  // The grasped object's lift (null without a grasp block naming a plant object).
  const LiftProbe* lift_probe() const { return lift_ ? &*lift_ : nullptr; }
  // `probe` is sampled after every step from now on. It must outlive the session (or the last step).
  void add_probe(GroundTruthProbe& probe) { probes_.push_back(&probe); }

 private:
  Scenario scenario_;
  HilOptions options_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<FirmwareInLoop> loop_;
  std::unique_ptr<GraspScript> script_;
  hal::GraspCommand command_{};
  std::optional<LiftProbe> lift_;
  std::vector<GroundTruthProbe*> probes_;
  TimeNs end_ns_ = 0;
};

}  // namespace gk::sim
