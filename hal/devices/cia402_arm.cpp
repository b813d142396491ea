#include "hal/devices/cia402_arm.hpp"

#include <cmath>

#include "hal/protocol/cia402.hpp"

namespace gk::hal {
namespace {

namespace co = proto::canopen;
namespace ds = proto::cia402;

DriveState to_drive_state(ds::State s) {
  switch (s) {
    case ds::State::kNotReadyToSwitchOn:
      return DriveState::kNotReadyToSwitchOn;
    case ds::State::kSwitchOnDisabled:
      return DriveState::kSwitchOnDisabled;
    case ds::State::kReadyToSwitchOn:
      return DriveState::kReadyToSwitchOn;
    case ds::State::kSwitchedOn:
      return DriveState::kSwitchedOn;
    case ds::State::kOperationEnabled:
      return DriveState::kOperationEnabled;
    case ds::State::kQuickStopActive:
      return DriveState::kQuickStopActive;
    case ds::State::kFaultReactionActive:
      return DriveState::kFaultReactionActive;
    case ds::State::kFault:
      return DriveState::kFault;
    case ds::State::kUnknown:
      return DriveState::kUnknown;
  }
  return DriveState::kUnknown;
}

bool is_faulted(DriveState s) {
  return s == DriveState::kFault || s == DriveState::kFaultReactionActive;
}

double clampd(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

}  // namespace

const char* to_string(ArmFault f) {
  switch (f) {
    case ArmFault::kNone:
      return "none";
    case ArmFault::kBootTimeout:
      return "boot-up timeout";
    case ArmFault::kSdoTimeout:
      return "SDO timeout";
    case ArmFault::kSdoAbort:
      return "SDO abort";
    case ArmFault::kSdoMismatch:
      return "SDO read-back mismatch";
    case ArmFault::kStartTimeout:
      return "NMT start timeout";
    case ArmFault::kDriveFault:
      return "drive fault";
    case ArmFault::kEmcy:
      return "EMCY";
    case ArmFault::kNodeReset:
      return "drive rebooted";
    case ArmFault::kNmtLost:
      return "drive left Operational";
    case ArmFault::kEnableTimeout:
      return "enable timeout";
  }
  return "unknown";
}

const char* to_string(ArmNodePhase p) {
  switch (p) {
    case ArmNodePhase::kWaitBoot:
      return "wait-boot";
    case ArmNodePhase::kConfigure:
      return "configure";
    case ArmNodePhase::kStart:
      return "start";
    case ArmNodePhase::kRunning:
      return "running";
    case ArmNodePhase::kFailed:
      return "failed";
  }
  return "unknown";
}

Status Cia402Arm::configure(const Cia402ArmConfig& config, CanBus& bus) {
  if (config.first_node < co::kMinNode || config.first_node + kArmJoints - 1 > co::kMaxNode)
    return Status::kInvalid;
  if (config.sync_period_ns <= 0 || config.sdo_timeout_ns <= 0 || config.boot_timeout_ns <= 0 ||
      config.heartbeat_timeout_ns <= 0 || config.tpdo_timeout_ns <= 0 || config.enable_timeout_ns <= 0)
    return Status::kInvalid;
  if (!(config.max_target_step_rad > 0.0)) return Status::kInvalid;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    if (!(config.joint_min_rad[j] < config.joint_max_rad[j])) return Status::kInvalid;
  }
  *this = Cia402Arm{};
  config_ = config;
  bus_ = &bus;

  auto add = [this](const SdoStep& s) { sdo_steps_.push_back(s); };
  add({false, ds::object::kModesOfOperation, 0, static_cast<std::uint32_t>(ds::Mode::kCyclicSyncPosition),
       1});
  add({true, ds::object::kModesOfOperationDisplay, 0,
       static_cast<std::uint32_t>(ds::Mode::kCyclicSyncPosition), 0, false, true, true});
  add({false, co::object::kProducerHeartbeatTime, 0, config.heartbeat_producer_ms, 2});
  if (config.master_heartbeat_ms > 0) {
    const auto consumer_ms = static_cast<std::uint16_t>(config.master_heartbeat_ms * 3u);
    add({false, co::object::kConsumerHeartbeatTime, 1,
         co::consumer_heartbeat_entry(config.master_node, consumer_ms), 4});
  }
  if (config.write_interpolation_period) {
    // Period = value x 10^exponent s: 100 us units while they fit in a u8, else ms.
    const DurationNs p = config.sync_period_ns;
    const bool fine = p / us(100) <= 255;
    const auto value = static_cast<std::uint32_t>(fine ? p / us(100) : p / ms(1));
    const auto exponent = static_cast<std::uint32_t>(static_cast<std::uint8_t>(fine ? -4 : -3));
    add({false, ds::object::kInterpolationTimePeriod, 1, value, 1, false, true});
    add({false, ds::object::kInterpolationTimePeriod, 2, exponent, 1, false, true});
  }
  if (config.write_pdo_mapping) {
    const std::uint32_t rpdo = static_cast<std::uint32_t>(co::Function::kRpdo1);
    const std::uint32_t tpdo = static_cast<std::uint32_t>(co::Function::kTpdo1);
    add({false, co::object::kRpdoCommunication, 1, co::kPdoCobIdInvalid | rpdo, 4, true});
    add({false, co::object::kRpdoMapping, 0, 0, 1});
    add({false, co::object::kRpdoMapping, 1, ds::kMapControlword, 4});
    add({false, co::object::kRpdoMapping, 2, ds::kMapTargetPosition, 4});
    add({false, co::object::kRpdoMapping, 0, 2, 1});
    add({false, co::object::kRpdoCommunication, 2, co::kTransmissionSyncCyclic, 1});
    add({false, co::object::kRpdoCommunication, 1, rpdo, 4, true});
    add({false, co::object::kTpdoCommunication, 1, co::kPdoCobIdInvalid | tpdo, 4, true});
    add({false, co::object::kTpdoMapping, 0, 0, 1});
    add({false, co::object::kTpdoMapping, 1, ds::kMapStatusword, 4});
    add({false, co::object::kTpdoMapping, 2, ds::kMapPositionActual, 4});
    add({false, co::object::kTpdoMapping, 0, 2, 1});
    add({false, co::object::kTpdoCommunication, 2, co::kTransmissionSyncCyclic, 1});
    add({false, co::object::kTpdoCommunication, 1, tpdo, 4, true});
  }
  for (std::size_t j = 0; j < kArmJoints; ++j) nodes_[j].status.node = node_id(j);
  health_.state = DeviceState::kStarting;
  return Status::kOk;
}

Status Cia402Arm::send(const CanFrame& frame, TimeNs now) {
  return send_counted(*bus_, frame, now, config_.sync_period_ns, health_);
}

void Cia402Arm::latch(ArmFault reason, std::size_t j) {
  if (fault_ == ArmFault::kNone) {
    fault_ = reason;
    health_.error_source = static_cast<std::uint8_t>(j);
  }
  ++health_.fault_events;
}

void Cia402Arm::fail_node(std::size_t j, ArmFault reason, TimeNs now) {
  nodes_[j].status.phase = ArmNodePhase::kFailed;
  nodes_[j].phase_started_ns = now;
  nodes_[j].sdo_outstanding = false;
  latch(reason, j);
}

// ---- bring-up ----

void Cia402Arm::send_sdo(std::size_t j, TimeNs now) {
  Node& n = nodes_[j];
  const SdoStep& s = sdo_steps_[n.status.sdo_step];
  const std::uint32_t value = s.value + (s.add_node_id ? node_id(j) : 0u);
  const Expected<CanFrame> f = s.upload ? co::sdo_upload(node_id(j), s.index, s.sub)
                                        : co::sdo_download(node_id(j), s.index, s.sub, value, s.size);
  if (!f) {
    fail_node(j, ArmFault::kSdoAbort, now);
    return;
  }
  send(f.value(), now);
  n.sdo_outstanding = true;
  n.sdo_deadline_ns = now + config_.sdo_timeout_ns;
  ++n.sdo_tries;
}

void Cia402Arm::advance_sdo(std::size_t j, TimeNs now) {
  Node& n = nodes_[j];
  n.sdo_outstanding = false;
  n.sdo_tries = 0;
  ++n.status.sdo_step;
  (void)now;
}

void Cia402Arm::bring_up(std::size_t j, TimeNs now) {
  Node& n = nodes_[j];
  switch (n.status.phase) {
    case ArmNodePhase::kWaitBoot: {
      if (n.boot_seen || n.alive) {
        n.status.phase = ArmNodePhase::kConfigure;
        n.status.sdo_step = 0;
        n.sdo_outstanding = false;
        n.sdo_tries = 0;
        n.phase_started_ns = now;
        break;
      }
      const DurationNs waited = now - n.phase_started_ns;
      if (!n.status.reset_sent && waited > config_.boot_timeout_ns / 2) {
        send(co::encode_nmt(co::NmtCommand::kResetCommunication, node_id(j)), now);
        n.status.reset_sent = true;
      } else if (waited > config_.boot_timeout_ns) {
        fail_node(j, ArmFault::kBootTimeout, now);
      }
      break;
    }
    case ArmNodePhase::kConfigure: {
      if (n.sdo_outstanding) {
        if (now < n.sdo_deadline_ns) break;
        ++health_.timeouts;
        ++n.status.sdo_timeouts;
        if (n.sdo_tries > config_.sdo_retries) {
          fail_node(j, ArmFault::kSdoTimeout, now);
          break;
        }
        send_sdo(j, now);  // retry
        break;
      }
      if (n.status.sdo_step >= sdo_steps_.size()) {
        send(co::encode_nmt(co::NmtCommand::kStart, node_id(j)), now);
        n.status.phase = ArmNodePhase::kStart;
        n.phase_started_ns = now;
        break;
      }
      send_sdo(j, now);
      break;
    }
    case ArmNodePhase::kStart: {
      if (n.status.nmt == co::NmtState::kOperational || n.tpdo.seen()) {
        n.status.phase = ArmNodePhase::kRunning;
        n.phase_started_ns = now;
        n.heartbeat.arm(now, config_.heartbeat_timeout_ns);
        if (n.tpdo.seen()) {
          const TimeNs last = n.tpdo.last_ns();
          n.tpdo.arm(now, config_.tpdo_timeout_ns);
          n.tpdo.touch(last);
        } else {
          n.tpdo.arm(now, config_.tpdo_timeout_ns);
        }
      } else if (now - n.phase_started_ns > config_.boot_timeout_ns) {
        fail_node(j, ArmFault::kStartTimeout, now);
      }
      break;
    }
    case ArmNodePhase::kRunning:
    case ArmNodePhase::kFailed:
      break;
  }
}

void Cia402Arm::on_sdo(std::size_t j, const co::Sdo& sdo, TimeNs now) {
  Node& n = nodes_[j];
  if (n.status.phase != ArmNodePhase::kConfigure || !n.sdo_outstanding) return;  // late or stray
  const SdoStep& s = sdo_steps_[n.status.sdo_step];
  if (sdo.index != s.index || sdo.subindex != s.sub) return;  // not the answer to our request
  if (sdo.kind == co::SdoKind::kAbort) {
    n.status.last_sdo_abort = sdo.data;
    if (s.optional) {
      advance_sdo(j, now);
    } else {
      health_.error_code = static_cast<std::uint16_t>(sdo.index);
      fail_node(j, ArmFault::kSdoAbort, now);
    }
    return;
  }
  if (!s.upload && sdo.kind == co::SdoKind::kDownloadResponse) {
    advance_sdo(j, now);
    return;
  }
  if (s.upload && sdo.kind == co::SdoKind::kUploadResponse) {
    if (s.verify) {
      // Compare as the object's size (0x6061 is an i8).
      const std::uint32_t mask = sdo.size >= 4 ? 0xFFFFFFFFu : ((1u << (8u * sdo.size)) - 1u);
      if ((sdo.data & mask) != (s.value & mask)) {
        health_.error_code = static_cast<std::uint16_t>(sdo.index);
        fail_node(j, ArmFault::kSdoMismatch, now);
        return;
      }
    }
    advance_sdo(j, now);
  }
}

// ---- cyclic ----

std::uint16_t Cia402Arm::controlword_for(Node& n) {
  if (n.fault_reset_phase == 1) {
    n.fault_reset_phase = 2;
    return ds::cw::kCmdDisableVoltage;
  }
  if (n.fault_reset_phase == 2) {
    n.fault_reset_phase = 0;
    return ds::cw::kCmdFaultReset;
  }
  if (is_faulted(n.state)) return ds::cw::kCmdDisableVoltage;
  // A latched fault never energises a drive: one that is not already Operation Enabled (rebooted, faulted,
  // never enabled) stays at most Ready To Switch On until fault_reset(). Drives still enabled hold.
  if (fault_ != ArmFault::kNone && request_ == Request::kEnabled && n.state != DriveState::kOperationEnabled)
    return ds::cw::kCmdShutdown;
  switch (request_) {
    case Request::kQuickStop:
      return ds::cw::kCmdQuickStop;
    case Request::kDisabled:
      return ds::cw::kCmdShutdown;
    case Request::kEnabled:
      switch (n.state) {
        case DriveState::kUnknown:
        case DriveState::kSwitchOnDisabled:
          return ds::cw::kCmdShutdown;
        case DriveState::kReadyToSwitchOn:
          return ds::cw::kCmdSwitchOn;
        case DriveState::kSwitchedOn:
        case DriveState::kOperationEnabled:
          return ds::cw::kCmdEnableOperation;
        case DriveState::kNotReadyToSwitchOn:
        case DriveState::kQuickStopActive:
        case DriveState::kFaultReactionActive:
        case DriveState::kFault:
          return ds::cw::kCmdDisableVoltage;
      }
  }
  return ds::cw::kCmdShutdown;
}

void Cia402Arm::cyclic(std::size_t j, TimeNs now) {
  Node& n = nodes_[j];
  const bool enabled = n.state == DriveState::kOperationEnabled;
  if (!enabled || !n.was_enabled) {
    // Hold the actual position: enabling never jumps, and a new enable starts from where the joint is.
    n.target_cmd_rad = n.position_rad;
    n.target_sent_rad = n.position_rad;
  } else {
    const double step = config_.max_target_step_rad;
    const double want = clampd(n.target_cmd_rad, config_.joint_min_rad[j], config_.joint_max_rad[j]);
    const double next = clampd(want, n.target_sent_rad - step, n.target_sent_rad + step);
    if (next != n.target_cmd_rad) ++targets_clamped_;
    n.target_sent_rad = next;
  }
  n.was_enabled = enabled;
  const std::uint16_t cw = controlword_for(n);
  const Expected<CanFrame> f = ds::encode_rpdo1(node_id(j), cw, n.target_sent_rad);
  if (f) send(f.value(), now);
  n.status.controlword = cw;
  n.status.target_rad = n.target_sent_rad;
}

void Cia402Arm::step(TimeNs now) {
  now_ns_ = now;
  if (!bus_) return;
  if (!started_) {
    started_ = true;
    for (Node& n : nodes_) {
      n.phase_started_ns = now;
      n.heartbeat.arm(now, config_.heartbeat_timeout_ns);
      n.tpdo.arm(now, config_.tpdo_timeout_ns);
    }
  }
  ++cycle_;
  bool any_started = false;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    bring_up(j, now);
    const ArmNodePhase p = nodes_[j].status.phase;
    any_started = any_started || p == ArmNodePhase::kStart || p == ArmNodePhase::kRunning;
  }
  if (any_started) send(co::encode_sync(), now);
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    if (nodes_[j].status.phase == ArmNodePhase::kRunning) cyclic(j, now);
  }
  if (config_.master_heartbeat_ms > 0 && now >= next_master_heartbeat_ns_) {
    const Expected<CanFrame> hb = co::encode_heartbeat(config_.master_node, co::NmtState::kOperational);
    if (hb) send(hb.value(), now);
    next_master_heartbeat_ns_ = now + ms(config_.master_heartbeat_ms);
  }
  refresh(now);
}

// ---- receive ----

void Cia402Arm::on_frame(const CanFrame& frame, TimeNs now) {
  if (frame.rtr || frame.extended) return;
  const co::CobIdInfo info = co::classify_cob_id(frame.id);
  if (info.node < config_.first_node || info.node >= config_.first_node + kArmJoints) return;  // not ours
  const std::size_t j = info.node - config_.first_node;
  Node& n = nodes_[j];
  switch (info.kind) {
    case co::CobKind::kTpdo1: {
      const Expected<ds::Tpdo1> t = ds::decode_tpdo1(frame);
      if (!t) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      ++n.status.tpdo_count;
      const double pos = t->position_rad;
      if (n.have_position && cycle_ > n.tpdo_cycle) {
        const double dt = static_cast<double>(cycle_ - n.tpdo_cycle) * to_seconds(config_.sync_period_ns);
        feedback_.velocity_rad_s[j] = (pos - n.position_rad) / dt;
      }
      n.position_rad = pos;
      n.have_position = true;
      n.tpdo_cycle = cycle_;
      n.tpdo.touch(now);
      const DriveState before = n.state;
      n.state = to_drive_state(ds::decode_state(t->statusword));
      feedback_.position_rad[j] = pos;
      feedback_.statusword[j] = t->statusword;
      feedback_.drive_state[j] = n.state;
      // Latch on the transition only: a drive still in Fault while its reset is under way does not re-latch.
      if (is_faulted(n.state) && !is_faulted(before)) latch(ArmFault::kDriveFault, j);
      bool complete = true;
      for (const Node& m : nodes_) complete = complete && m.tpdo_cycle == cycle_ && m.have_position;
      if (complete) feedback_.last_update_ns = now;
      return;
    }
    case co::CobKind::kNmtErrorControl: {
      const Expected<co::Heartbeat> hb = co::decode_heartbeat(frame);
      if (!hb) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      ++n.status.heartbeat_count;
      n.heartbeat.touch(now);
      n.status.heartbeat_seen = true;
      if (hb->state == co::NmtState::kBootUp) {
        n.boot_seen = true;
        n.status.nmt = co::NmtState::kPreOperational;  // a booted node is pre-operational
        if (n.status.phase == ArmNodePhase::kRunning || n.status.phase == ArmNodePhase::kStart) {
          latch(ArmFault::kNodeReset, j);
          n.status.phase = ArmNodePhase::kConfigure;  // reconfigure at once; enable() stays blocked
          n.status.sdo_step = 0;
          n.sdo_outstanding = false;
          n.sdo_tries = 0;
          n.state = DriveState::kUnknown;
          n.was_enabled = false;
          n.phase_started_ns = now;
        }
        return;
      }
      n.alive = true;
      n.status.nmt = hb->state;
      if (n.status.phase == ArmNodePhase::kRunning && hb->state != co::NmtState::kOperational) {
        latch(ArmFault::kNmtLost, j);
      }
      return;
    }
    case co::CobKind::kEmcy: {
      const Expected<co::Emcy> e = co::decode_emcy(frame);
      if (!e) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      ++n.status.emcy_count;
      feedback_.emcy_code[j] = e->error_code;
      if (e->error_code != co::emcy_code::kNoError) {
        health_.error_code = e->error_code;
        health_.error_source = static_cast<std::uint8_t>(j);
        latch(ArmFault::kEmcy, j);
      }
      return;
    }
    case co::CobKind::kSdoTx: {
      const Expected<co::Sdo> s = co::decode_sdo(frame);
      if (!s) {
        ++health_.rx_rejected;
        return;
      }
      ++health_.rx_frames;
      health_.last_rx_ns = now;
      on_sdo(j, s.value(), now);
      return;
    }
    default:
      return;  // our own RPDO/SDO requests echoed, other nodes' traffic
  }
}

// ---- commands ----

Status Cia402Arm::enable() {
  if (fault_ != ArmFault::kNone) return Status::kFault;
  if (request_ != Request::kEnabled) {
    enable_requested_ns_ = now_ns_;
    enable_pending_ = true;
  }
  request_ = Request::kEnabled;
  return Status::kOk;
}

Status Cia402Arm::disable() {
  request_ = Request::kDisabled;
  enable_pending_ = false;
  return Status::kOk;
}

Status Cia402Arm::quick_stop() {
  request_ = Request::kQuickStop;
  enable_pending_ = false;
  return Status::kOk;
}

Status Cia402Arm::fault_reset() {
  request_ = Request::kDisabled;
  enable_pending_ = false;
  fault_ = ArmFault::kNone;
  health_.error_code = 0;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    Node& n = nodes_[j];
    feedback_.emcy_code[j] = 0;
    if (is_faulted(n.state)) n.fault_reset_phase = 1;
    if (n.status.phase == ArmNodePhase::kFailed) {
      n.status.phase = n.alive || n.boot_seen ? ArmNodePhase::kConfigure : ArmNodePhase::kWaitBoot;
      n.status.sdo_step = 0;
      n.status.reset_sent = false;
      n.sdo_outstanding = false;
      n.sdo_tries = 0;
      n.phase_started_ns = now_ns_;
    } else if (n.status.phase == ArmNodePhase::kRunning && n.status.nmt != co::NmtState::kOperational) {
      send(co::encode_nmt(co::NmtCommand::kStart, node_id(j)), now_ns_);
      n.status.phase = ArmNodePhase::kStart;
      n.phase_started_ns = now_ns_;
    }
  }
  return Status::kOk;
}

Status Cia402Arm::set_position_targets(const ArmJoints& q_rad) {
  for (double q : q_rad) {
    if (!std::isfinite(q)) return Status::kInvalid;
  }
  for (std::size_t j = 0; j < kArmJoints; ++j) nodes_[j].target_cmd_rad = q_rad[j];
  return Status::kOk;
}

// ---- summary ----

void Cia402Arm::refresh(TimeNs now) {
  bool all_running = true;
  bool all_enabled = true;
  bool any_stale = false;
  bool any_drive_fault = false;
  DurationNs worst_age = 0;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    Node& n = nodes_[j];
    const bool running = n.status.phase == ArmNodePhase::kRunning;
    all_running = all_running && running;
    all_enabled = all_enabled && running && n.state == DriveState::kOperationEnabled;
    any_drive_fault = any_drive_fault || is_faulted(n.state);
    if (running) {
      const bool hb_new = config_.heartbeat_producer_ms > 0 && n.heartbeat.update(now);
      const bool pdo_new = n.tpdo.update(now);
      if (hb_new || pdo_new) ++health_.stale_events;
      any_stale = any_stale || (config_.heartbeat_producer_ms > 0 && n.heartbeat.stale()) || n.tpdo.stale();
    }
    DurationNs age = n.heartbeat.age_ns(now);
    if (running && n.tpdo.age_ns(now) > age) age = n.tpdo.age_ns(now);
    if (age > worst_age) worst_age = age;
  }
  if (enable_pending_ && request_ == Request::kEnabled) {
    if (!all_running) {
      enable_requested_ns_ = now;  // the walk can only start once every drive runs
    } else if (all_enabled) {
      enable_pending_ = false;
    } else if (now - enable_requested_ns_ > config_.enable_timeout_ns && all_running) {
      enable_pending_ = false;
      latch(ArmFault::kEnableTimeout, 0);
    }
  }
  feedback_.operational = all_enabled && !any_stale;
  feedback_.stale = any_stale;
  feedback_.fault = fault_ != ArmFault::kNone || any_drive_fault;

  health_.rx_age_ns = worst_age;
  health_.fault_reason = static_cast<std::uint8_t>(fault_);
  health_.bus_state = bus_->error_state().state;
  if (fault_ != ArmFault::kNone || any_drive_fault) {
    health_.state = DeviceState::kFault;
  } else if (!all_running) {
    health_.state = DeviceState::kStarting;
  } else if (any_stale) {
    health_.state = DeviceState::kStale;
  } else {
    health_.state = DeviceState::kOperational;
  }
}

}  // namespace gk::hal
