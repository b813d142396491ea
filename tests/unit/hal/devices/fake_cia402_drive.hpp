#pragma once
// A tiny CiA 402 drive for driver tests, written from hal/protocol codecs (not from sim/devices):
// boot-up, NMT, expedited SDO on a small object dictionary, synchronous RPDO1 applied at SYNC, TPDO1
// after every SYNC, heartbeat producer, EMCY and fault injection. Position follows the CSP target.

#include <cstdint>
#include <map>
#include <vector>

#include "bus_fixture.hpp"
#include "hal/protocol/cia301.hpp"
#include "hal/protocol/cia402.hpp"

namespace gk::test {

namespace co = proto::canopen;
namespace ds = proto::cia402;

class FakeDrive final : public FakeDevice {
 public:
  FakeDrive(BusFixture& fx, std::uint8_t node, double position_rad = 0.0)
      : fx_(fx), node_(node), position_(position_rad), target_(position_rad) {
    od_[{ds::object::kModesOfOperation, 0}] = 0;
    od_[{co::object::kProducerHeartbeatTime, 0}] = 0;
    od_[{co::object::kConsumerHeartbeatTime, 1}] = 0;
  }

  // ---- knobs ----
  bool silent = false;            // sends nothing at all (dead node)
  bool answer_reset = true;       // NMT reset communication -> boot-up
  int drop_sdo_requests = 0;      // ignore this many SDO requests
  std::uint16_t abort_index = 0;  // abort every access to this object
  bool send_tpdo = true;
  bool send_heartbeat = true;

  // ---- observations ----
  std::vector<std::uint16_t> controlwords;  // distinct successive controlwords applied at SYNC
  std::vector<std::pair<std::uint16_t, std::uint32_t>> sdo_writes;  // (index, value) of each accepted write
  int nmt_starts = 0;
  int nmt_resets = 0;
  int syncs = 0;

  std::uint8_t node() const { return node_; }
  ds::State state() const { return state_; }
  co::NmtState nmt() const { return nmt_; }
  double position() const { return position_; }
  std::uint32_t od(std::uint16_t index, std::uint8_t sub) const {
    auto it = od_.find({index, sub});
    return it == od_.end() ? 0 : it->second;
  }

  void boot(TimeNs now) {
    nmt_ = co::NmtState::kPreOperational;
    state_ = ds::State::kSwitchOnDisabled;
    send(co::encode_heartbeat(node_, co::NmtState::kBootUp).value());
    next_heartbeat_ = now;
  }
  void inject_fault(std::uint16_t emcy_code) {
    state_ = ds::State::kFault;
    co::Emcy e;
    e.error_code = emcy_code;
    e.error_register = co::error_register::kCurrent;
    send(co::encode_emcy(node_, e).value());
  }
  void go_pre_operational() { nmt_ = co::NmtState::kPreOperational; }

  void on_frame(const hal::CanFrame& f, TimeNs now) override {
    if (silent) return;
    const co::CobIdInfo info = co::classify_cob_id(f.id);
    if (info.kind == co::CobKind::kNmt) {
      const auto req = co::decode_nmt(f);
      if (!req || (req->node != 0 && req->node != node_)) return;
      switch (req->command) {
        case co::NmtCommand::kStart:
          nmt_ = co::NmtState::kOperational;
          ++nmt_starts;
          break;
        case co::NmtCommand::kStop:
          nmt_ = co::NmtState::kStopped;
          break;
        case co::NmtCommand::kEnterPreOperational:
          nmt_ = co::NmtState::kPreOperational;
          break;
        case co::NmtCommand::kResetNode:
        case co::NmtCommand::kResetCommunication:
          ++nmt_resets;
          if (answer_reset) boot(now);
          break;
      }
      return;
    }
    if (info.kind == co::CobKind::kSync) {
      ++syncs;
      on_sync();
      return;
    }
    if (info.node != node_) return;
    if (info.kind == co::CobKind::kSdoRx) on_sdo(f);
    if (info.kind == co::CobKind::kRpdo1 && nmt_ == co::NmtState::kOperational) {
      const auto r = ds::decode_rpdo1(f);
      if (r) {
        pending_cw_ = r->controlword;
        pending_target_ = r->target_position_rad;
        have_rpdo_ = true;
      }
    }
  }

  void tick(TimeNs now) override {
    if (silent || !send_heartbeat) return;
    const std::uint32_t period = od(co::object::kProducerHeartbeatTime, 0);
    if (period == 0 || nmt_ == co::NmtState::kBootUp) return;
    if (now >= next_heartbeat_) {
      send(co::encode_heartbeat(node_, nmt_).value());
      next_heartbeat_ = now + ms(period);
    }
  }

 private:
  void send(const hal::CanFrame& f) { fx_.device_send(f); }

  void on_sdo(const hal::CanFrame& f) {
    const auto s = co::decode_sdo(f);
    if (!s) return;
    if (drop_sdo_requests > 0) {
      --drop_sdo_requests;
      return;
    }
    if (s->index == abort_index) {
      send(co::sdo_abort_frame(node_, s->index, s->subindex, co::sdo_abort::kNoObject,
                               co::SdoDirection::kServerToClient)
               .value());
      return;
    }
    if (s->kind == co::SdoKind::kDownloadRequest) {
      // Accept anything in the communication/PDO area and the objects the drive knows.
      const bool known = od_.count({s->index, s->subindex}) || (s->index >= 0x1400 && s->index <= 0x1A03);
      if (!known) {
        send(co::sdo_abort_frame(node_, s->index, s->subindex, co::sdo_abort::kNoObject,
                                 co::SdoDirection::kServerToClient)
                 .value());
        return;
      }
      od_[{s->index, s->subindex}] = s->data;
      sdo_writes.push_back({static_cast<std::uint16_t>(s->index), s->data});
      send(co::sdo_download_response(node_, s->index, s->subindex).value());
      return;
    }
    if (s->kind == co::SdoKind::kUploadRequest) {
      if (s->index == ds::object::kModesOfOperationDisplay) {
        send(co::sdo_upload_response(node_, s->index, s->subindex, od(ds::object::kModesOfOperation, 0), 1)
                 .value());
        return;
      }
      send(co::sdo_abort_frame(node_, s->index, s->subindex, co::sdo_abort::kNoObject,
                               co::SdoDirection::kServerToClient)
               .value());
    }
  }

  void apply_controlword(std::uint16_t cw) {
    if (controlwords.empty() || controlwords.back() != cw) controlwords.push_back(cw);
    const bool reset_edge = (cw & ds::cw::kFaultReset) && !(last_cw_ & ds::cw::kFaultReset);
    last_cw_ = cw;
    const ds::Command c = ds::decode_command(cw);
    using S = ds::State;
    if (state_ == S::kFault) {
      if (reset_edge) state_ = S::kSwitchOnDisabled;
      return;
    }
    switch (c) {
      case ds::Command::kDisableVoltage:
        state_ = S::kSwitchOnDisabled;
        break;
      case ds::Command::kQuickStop:
        state_ = state_ == S::kOperationEnabled || state_ == S::kQuickStopActive ? S::kQuickStopActive
                                                                                 : S::kSwitchOnDisabled;
        break;
      case ds::Command::kShutdown:
        if (state_ == S::kSwitchOnDisabled || state_ == S::kSwitchedOn || state_ == S::kOperationEnabled ||
            state_ == S::kReadyToSwitchOn)
          state_ = S::kReadyToSwitchOn;
        break;
      case ds::Command::kSwitchOn:
        if (state_ == S::kReadyToSwitchOn || state_ == S::kOperationEnabled) state_ = S::kSwitchedOn;
        break;
      case ds::Command::kEnableOperation:
        if (state_ == S::kSwitchedOn) state_ = S::kOperationEnabled;
        break;
      case ds::Command::kFaultReset:
        break;
    }
  }

  void on_sync() {
    if (nmt_ != co::NmtState::kOperational) return;
    if (have_rpdo_) {
      apply_controlword(pending_cw_);
      target_ = pending_target_;
      have_rpdo_ = false;
    }
    if (state_ == ds::State::kOperationEnabled) position_ = target_;
    if (send_tpdo) {
      const std::uint16_t sw = ds::statusword_bits(state_) | ds::sw::kVoltageEnabled | ds::sw::kRemote;
      send(ds::encode_tpdo1(node_, sw, position_).value());
    }
  }

  BusFixture& fx_;
  std::uint8_t node_;
  co::NmtState nmt_ = co::NmtState::kBootUp;
  ds::State state_ = ds::State::kNotReadyToSwitchOn;
  double position_;
  double target_;
  std::uint16_t pending_cw_ = 0;
  double pending_target_ = 0.0;
  bool have_rpdo_ = false;
  std::uint16_t last_cw_ = 0;
  TimeNs next_heartbeat_ = 0;
  std::map<std::pair<std::uint16_t, std::uint8_t>, std::uint32_t> od_;
};

}  // namespace gk::test
