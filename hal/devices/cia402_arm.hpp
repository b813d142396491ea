#pragma once
// CANopen master for the 6-joint arm: CiA 301 bring-up and CiA 402 cyclic synchronous position.
//
// Per drive (node first_node + j, j = 0..5), each independently:
//   kWaitBoot   wait for the boot-up message (or any heartbeat: a drive that is already up). After half
//               the boot timeout without a word, send NMT Reset Communication once to provoke a
//               boot-up. Boot timeout -> kFailed (kBootTimeout).
//   kConfigure  expedited SDOs, one outstanding per drive, response matched by index/sub, a timeout
//               retried sdo_retries times, an abort fatal unless the step is optional:
//                 0x6060 = 8 (CSP), read 0x6061 == 8 (optional), 0x1017 = heartbeat_producer_ms,
//                 [0x1016:1 = master node / 3 x master period]  when master_heartbeat_ms > 0,
//                 [0x60C2:1/2 interpolation period = SYNC period] (optional),
//                 [RPDO1/TPDO1 mapping 0x1400/0x1600/0x1800/0x1A00]  when write_pdo_mapping.
//   kStart      NMT Start; running once the drive reports Operational (heartbeat 0x05) or sends a TPDO.
//   kRunning    cyclic: RPDO1 every step (controlword + CSP target), TPDO1 consumed (statusword +
//               position), heartbeat consumer (timeout -> stale), EMCY recorded.
// step() is called at the SYNC rate; each call is one cycle: SYNC first, then the RPDOs, which the
// drives apply at the next SYNC (one cycle of set-point latency, independent of the bus's TX order).
//
// Power state machine, walked from statuswords (never assumed): with enable() requested,
//   SwitchOnDisabled -0x06-> ReadyToSwitchOn -0x07-> SwitchedOn -0x0F-> OperationEnabled;
//   QuickStopActive/Fault/NotReady/FaultReaction get 0x00 (no automatic fault reset).
// disable() sends 0x06, quick_stop() 0x02. fault_reset() sends 0x00 then 0x80 (a rising edge of bit 7)
// to each faulted drive, clears the latch, restarts failed bring-ups and leaves the arm disabled.
// Targets: a drive not in Operation Enabled gets its actual position as target; on entering it the
// command is reset to the actual position (hold), then CSP targets are clamped to the joint limits and
// to max_target_step_rad per cycle.
// Faults latched (health().fault_reason = ArmFault): boot/SDO/start failure, a drive in Fault, an EMCY,
// a drive rebooting or leaving Operational, the enable walk timing out. A latch blocks enable() and the
// enable walk: while latched, no drive that is not Operation Enabled is sent beyond Shutdown (0x06), so a
// rebooted or faulted drive stays de-energised until fault_reset(). Drives still enabled keep holding;
// the latch does not stop the arm by itself (the safety supervisor decides the stop).
// Real-time: configure() is configure-time; step()/on_frame()/commands are allocation-free and bounded.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/devices/arm.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/static_vector.hpp"
#include "hal/devices/device_link.hpp"
#include "hal/devices/frame_dispatcher.hpp"
#include "hal/protocol/cia301.hpp"

namespace gk::hal {

// Defaults are the firmware parameters' (arm.*, hal/base/param_defaults.hpp).
struct Cia402ArmConfig {
  std::uint8_t first_node = param_defaults::arm::first_node;
  DurationNs sync_period_ns = ms(4);
  DurationNs boot_timeout_ns = ms(param_defaults::arm::boot_timeout_ms);
  DurationNs sdo_timeout_ns = ms(param_defaults::arm::sdo_timeout_ms);
  std::uint8_t sdo_retries = param_defaults::arm::sdo_retries;
  std::uint16_t heartbeat_producer_ms = param_defaults::arm::heartbeat_producer_ms;
  DurationNs heartbeat_timeout_ns = ms(param_defaults::arm::heartbeat_timeout_ms);
  std::uint16_t master_heartbeat_ms = param_defaults::arm::master_heartbeat_ms;  // 0: no master heartbeat
  std::uint8_t master_node = param_defaults::arm::master_node;
  DurationNs tpdo_timeout_ns = ms(param_defaults::arm::tpdo_timeout_ms);
  DurationNs enable_timeout_ns = ms(param_defaults::arm::enable_timeout_ms);
  double max_target_step_rad = param_defaults::arm::max_target_step_rad;
  ArmJoints joint_min_rad = param_defaults::arm::joint_min_rad;
  ArmJoints joint_max_rad = param_defaults::arm::joint_max_rad;
  bool write_interpolation_period = true;
  bool write_pdo_mapping = false;
};

enum class ArmFault : std::uint8_t {
  kNone = 0,
  kBootTimeout,
  kSdoTimeout,
  kSdoAbort,
  kSdoMismatch,   // a verified read-back differed
  kStartTimeout,  // NMT start not confirmed
  kDriveFault,    // statusword Fault / Fault Reaction Active
  kEmcy,
  kNodeReset,  // boot-up message while running
  kNmtLost,    // heartbeat other than Operational while running
  kEnableTimeout,
};
const char* to_string(ArmFault f);

enum class ArmNodePhase : std::uint8_t { kWaitBoot, kConfigure, kStart, kRunning, kFailed };
const char* to_string(ArmNodePhase p);

// Per-drive diagnostics (read-only view for tools and tests).
struct ArmNodeStatus {
  std::uint8_t node = 0;
  ArmNodePhase phase = ArmNodePhase::kWaitBoot;
  proto::canopen::NmtState nmt = proto::canopen::NmtState::kBootUp;
  bool heartbeat_seen = false;
  bool reset_sent = false;           // NMT Reset Communication sent during bring-up
  std::uint8_t sdo_step = 0;         // configuration progress
  std::uint32_t last_sdo_abort = 0;  // abort code of the last aborted SDO (0: none)
  std::uint16_t controlword = 0;     // last sent
  double target_rad = 0.0;           // last sent
  std::uint32_t tpdo_count = 0;
  std::uint32_t heartbeat_count = 0;
  std::uint32_t emcy_count = 0;
  std::uint32_t sdo_timeouts = 0;
};

class Cia402Arm final : public Arm, public FrameSink {
 public:
  static constexpr std::size_t kMaxSdoSteps = 24;

  // Resets the driver and prepares the SDO list; bring-up starts at the first step(). kInvalid for a bad
  // config (nodes beyond 127, non-positive periods, limits not ordered).
  Status configure(const Cia402ArmConfig& config, CanBus& bus);
  // Dispatcher route covering every frame of the arm bus (the arm owns its bus).
  Status add_routes(FrameDispatcher& dispatcher) { return dispatcher.add_route(0, 0, *this); }

  // One cycle at the SYNC rate.
  void step(TimeNs now_ns);
  void on_frame(const CanFrame& frame, TimeNs now_ns) override;

  // Arm.
  Status enable() override;
  Status disable() override;
  Status quick_stop() override;
  Status fault_reset() override;
  Status set_position_targets(const ArmJoints& q_rad) override;
  const ArmFeedback& feedback() const override { return feedback_; }
  const DeviceHealth& health() const override { return health_; }

  ArmFault fault() const { return fault_; }
  const ArmNodeStatus& node_status(std::size_t joint) const { return nodes_[joint].status; }
  std::uint64_t cycles() const { return cycle_; }
  std::uint32_t targets_clamped() const { return targets_clamped_; }
  const Cia402ArmConfig& config() const { return config_; }

 private:
  enum class Request : std::uint8_t { kDisabled, kEnabled, kQuickStop };

  struct SdoStep {
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;   // download value / expected upload value
    std::uint8_t size = 0;     // download bytes
    bool add_node_id = false;  // value += node id (COB-IDs)
    bool optional = false;     // an abort skips the step
    bool verify = false;       // upload: compare with value
  };

  struct Node {
    ArmNodeStatus status;
    TimeNs phase_started_ns = 0;
    bool boot_seen = false;
    bool alive = false;
    // SDO in flight.
    bool sdo_outstanding = false;
    TimeNs sdo_deadline_ns = 0;
    std::uint8_t sdo_tries = 0;
    // Feedback.
    Freshness heartbeat;
    Freshness tpdo;
    bool have_position = false;
    std::uint64_t tpdo_cycle = 0;
    double position_rad = 0.0;
    DriveState state = DriveState::kUnknown;
    bool was_enabled = false;
    // Command.
    double target_cmd_rad = 0.0;
    double target_sent_rad = 0.0;
    std::uint8_t fault_reset_phase = 0;  // 1: send 0x00, 2: send 0x80
  };

  void bring_up(std::size_t j, TimeNs now);
  void send_sdo(std::size_t j, TimeNs now);
  void on_sdo(std::size_t j, const proto::canopen::Sdo& sdo, TimeNs now);
  void advance_sdo(std::size_t j, TimeNs now);
  void fail_node(std::size_t j, ArmFault reason, TimeNs now);
  void latch(ArmFault reason, std::size_t j);
  void cyclic(std::size_t j, TimeNs now);
  std::uint16_t controlword_for(Node& n);
  void refresh(TimeNs now);
  Status send(const CanFrame& frame, TimeNs now);
  std::uint8_t node_id(std::size_t j) const { return static_cast<std::uint8_t>(config_.first_node + j); }

  Cia402ArmConfig config_;
  CanBus* bus_ = nullptr;
  StaticVector<SdoStep, kMaxSdoSteps> sdo_steps_;
  std::array<Node, kArmJoints> nodes_{};
  Request request_ = Request::kDisabled;
  TimeNs enable_requested_ns_ = 0;
  bool enable_pending_ = false;
  ArmFault fault_ = ArmFault::kNone;
  TimeNs now_ns_ = 0;
  bool started_ = false;
  std::uint64_t cycle_ = 0;
  TimeNs next_master_heartbeat_ns_ = 0;
  std::uint32_t targets_clamped_ = 0;
  ArmFeedback feedback_;
  DeviceHealth health_;
};

}  // namespace gk::hal
