#include "sim/devices/cia402_drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace co = proto::canopen;
namespace ds = proto::cia402;

namespace {

constexpr std::uint8_t kErrGeneric = co::error_register::kGeneric;
constexpr std::uint16_t kModeCsp = static_cast<std::uint16_t>(ds::Mode::kCyclicSyncPosition);
constexpr std::int8_t kCsp = static_cast<std::int8_t>(ds::Mode::kCyclicSyncPosition);
constexpr std::int8_t kPp = static_cast<std::int8_t>(ds::Mode::kProfilePosition);
constexpr DurationNs kGainRefresh = ms(50);
constexpr double kBrakeLatchSpeed = 0.02;  // rad/s: below this a slipping brake locks

std::int32_t saturate_counts(double counts) {
  if (!(counts == counts)) return 0;
  if (counts >= 2147483647.0) return std::numeric_limits<std::int32_t>::max();
  if (counts <= -2147483648.0) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(std::lround(counts));
}

std::uint32_t as_u32(std::int32_t v) {
  return static_cast<std::uint32_t>(v);
}
std::int32_t as_i32(std::uint32_t v) {
  return static_cast<std::int32_t>(v);
}
std::int16_t as_i16(std::uint32_t v) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
}

}  // namespace

Cia402Drive::Cia402Drive(hal::CanBus& port, Plant& plant, const Cia402DriveConfig& config)
    : EmulatedDevice(port, "node" + std::to_string(config.node)),
      plant_(plant),
      config_(config),
      noise_(config.seed) {
  if (config_.serial == 0) config_.serial = 1000u + config_.node;
  build_dictionary();
}

void Cia402Drive::build_dictionary() {
  const std::uint8_t n = config_.node;
  using D = ObjectDictionary::Def;
  const auto comm = OdArea::kCommunication;
  const auto app = OdArea::kApplication;
  const auto invalid = co::sdo_abort::kInvalidValue;

  od_.add(D{co::object::kDeviceType, 0, 4, OdAccess::kConst, config_.device_type, comm, {}, {}});
  od_.add(D{co::object::kErrorRegister,
            0,
            1,
            OdAccess::kReadOnly,
            0,
            comm,
            [this] { return error_register_; },
            {}});
  od_.add(D{co::object::kCobIdSync, 0, 4, OdAccess::kReadWrite, 0x80, comm, {}, [](std::uint32_t v) {
              return v == 0x80 ? 0u : invalid;
            }});
  od_.add(D{co::object::kCommunicationCyclePeriod, 0, 4, OdAccess::kReadWrite, 0, comm, {}, {}});
  od_.add(
      D{co::object::kCobIdEmcy, 0, 4, OdAccess::kReadOnly, co::cob_id(co::Function::kEmcy, n), comm, {}, {}});
  od_.add(D{co::object::kProducerHeartbeatTime,
            0,
            2,
            OdAccess::kReadWrite,
            config_.heartbeat_ms,
            comm,
            {},
            [this](std::uint32_t v) {
              next_heartbeat_ = now_ + ms(static_cast<std::int64_t>(v));
              return 0u;
            }});
  od_.add(D{co::object::kConsumerHeartbeatTime, 0, 1, OdAccess::kConst, 1, comm, {}, {}});
  od_.add(D{co::object::kConsumerHeartbeatTime,
            1,
            4,
            OdAccess::kReadWrite,
            0,
            comm,
            {},
            [this, invalid](std::uint32_t v) {
              const co::ConsumerHeartbeat c = co::decode_consumer_heartbeat_entry(v);
              if ((v >> 24) != 0 || (c.time_ms != 0 && !co::is_valid_node(c.node))) return invalid;
              consumer_armed_ = false;
              consumer_lost_ = false;
              return 0u;
            }});
  od_.add(D{co::object::kIdentity, 0, 1, OdAccess::kConst, 4, comm, {}, {}});
  od_.add(D{co::object::kIdentity, 1, 4, OdAccess::kConst, config_.vendor_id, comm, {}, {}});
  od_.add(D{co::object::kIdentity, 2, 4, OdAccess::kConst, config_.product_code, comm, {}, {}});
  od_.add(D{co::object::kIdentity, 3, 4, OdAccess::kConst, config_.revision, comm, {}, {}});
  od_.add(D{co::object::kIdentity, 4, 4, OdAccess::kConst, config_.serial, comm, {}, {}});

  // PDO communication parameters: only the valid bit (31) of a COB-ID may change.
  const auto cob_write = [invalid](std::uint32_t fixed) {
    return [fixed, invalid](std::uint32_t v) { return (v & ~co::kPdoCobIdInvalid) == fixed ? 0u : invalid; };
  };
  const std::uint32_t rpdo_cob = co::cob_id(co::Function::kRpdo1, n);
  const std::uint32_t tpdo_cob = co::cob_id(co::Function::kTpdo1, n);
  od_.add(D{co::object::kRpdoCommunication, 0, 1, OdAccess::kConst, 2, comm, {}, {}});
  od_.add(
      D{co::object::kRpdoCommunication, 1, 4, OdAccess::kReadWrite, rpdo_cob, comm, {}, cob_write(rpdo_cob)});
  od_.add(D{co::object::kRpdoCommunication,
            2,
            1,
            OdAccess::kReadWrite,
            co::kTransmissionSyncCyclic,
            comm,
            {},
            [invalid](std::uint32_t v) { return (v <= 240 || v >= 254) ? 0u : invalid; }});
  od_.add(D{co::object::kTpdoCommunication, 0, 1, OdAccess::kConst, 5, comm, {}, {}});
  od_.add(
      D{co::object::kTpdoCommunication, 1, 4, OdAccess::kReadWrite, tpdo_cob, comm, {}, cob_write(tpdo_cob)});
  od_.add(D{co::object::kTpdoCommunication,
            2,
            1,
            OdAccess::kReadWrite,
            co::kTransmissionSyncCyclic,
            comm,
            {},
            [invalid](std::uint32_t v) { return v <= 240 ? 0u : invalid; }});
  od_.add(D{co::object::kTpdoCommunication, 3, 2, OdAccess::kReadWrite, 0, comm, {}, {}});  // inhibit time
  od_.add(D{co::object::kTpdoCommunication, 5, 2, OdAccess::kReadWrite, 0, comm, {}, {}});  // event timer

  // Fixed mappings: sub 0 may be 0 (PDO off) or 2; the entries may be rewritten with the same values
  // while sub 0 is 0.
  const auto map_count_write = [invalid](std::uint32_t v) { return (v == 0 || v == 2) ? 0u : invalid; };
  const auto map_entry_write = [](std::uint16_t map_index, std::uint32_t fixed) {
    (void)map_index;
    return
        [fixed](std::uint32_t v) -> std::uint32_t { return v == fixed ? 0u : co::sdo_abort::kNotMappable; };
  };
  od_.add(D{co::object::kRpdoMapping, 0, 1, OdAccess::kReadWrite, 2, comm, {}, map_count_write});
  od_.add(D{co::object::kRpdoMapping,
            1,
            4,
            OdAccess::kReadWrite,
            ds::kMapControlword,
            comm,
            {},
            map_entry_write(co::object::kRpdoMapping, ds::kMapControlword)});
  od_.add(D{co::object::kRpdoMapping,
            2,
            4,
            OdAccess::kReadWrite,
            ds::kMapTargetPosition,
            comm,
            {},
            map_entry_write(co::object::kRpdoMapping, ds::kMapTargetPosition)});
  od_.add(D{co::object::kTpdoMapping, 0, 1, OdAccess::kReadWrite, 2, comm, {}, map_count_write});
  od_.add(D{co::object::kTpdoMapping,
            1,
            4,
            OdAccess::kReadWrite,
            ds::kMapStatusword,
            comm,
            {},
            map_entry_write(co::object::kTpdoMapping, ds::kMapStatusword)});
  od_.add(D{co::object::kTpdoMapping,
            2,
            4,
            OdAccess::kReadWrite,
            ds::kMapPositionActual,
            comm,
            {},
            map_entry_write(co::object::kTpdoMapping, ds::kMapPositionActual)});

  // CiA 402.
  od_.add(D{0x6007,
            0,
            2,
            OdAccess::kReadWrite,
            static_cast<std::uint16_t>(config_.abort_connection_option),
            app,
            {},
            [invalid](std::uint32_t v) { return (as_i16(v) >= 0 && as_i16(v) <= 3) ? 0u : invalid; }});
  od_.add(D{ds::object::kErrorCode, 0, 2, OdAccess::kReadOnly, 0, app, [this] { return error_code_; }, {}});
  od_.add(D{ds::object::kControlword, 0, 2, OdAccess::kReadWrite, 0, app, [this] { return controlword_; },
            [this](std::uint32_t v) {
              apply_controlword(static_cast<std::uint16_t>(v), now_);
              return 0u;
            }});
  od_.add(D{ds::object::kStatusword, 0, 2, OdAccess::kReadOnly, 0, app, [this] { return statusword(); }, {}});
  od_.add(D{ds::object::kQuickStopOptionCode,
            0,
            2,
            OdAccess::kReadWrite,
            static_cast<std::uint16_t>(config_.quick_stop_option),
            app,
            {},
            [invalid](std::uint32_t v) {
              const std::int16_t o = as_i16(v);
              return (o >= 0 && o <= 8) ? 0u : invalid;
            }});
  od_.add(D{ds::object::kModesOfOperation,
            0,
            1,
            OdAccess::kReadWrite,
            0,
            app,
            {},
            [this, invalid](std::uint32_t v) {
              const auto m = static_cast<std::int8_t>(static_cast<std::uint8_t>(v));
              if (m != 0 && m != kCsp && m != kPp) return invalid;
              if (m != mode_) {
                mode_ = m;
                interpolating_ = false;
                have_target_ = false;
                pp_active_ = false;
                pp_ack_ = false;
                if (state_ == State::kOperationEnabled && setpoint_vel_ != 0.0) stopping_ = true;
              }
              return 0u;
            }});
  od_.add(D{ds::object::kModesOfOperationDisplay,
            0,
            1,
            OdAccess::kReadOnly,
            0,
            app,
            [this] { return static_cast<std::uint32_t>(static_cast<std::uint8_t>(mode_)); },
            {}});
  od_.add(D{ds::object::kPositionActual,
            0,
            4,
            OdAccess::kReadOnly,
            0,
            app,
            [this] { return as_u32(position_counts()); },
            {}});
  const double window_counts = config_.following_error_window_rad * ds::kCountsPerRadian;
  od_.add(D{ds::object::kFollowingErrorWindow,
            0,
            4,
            OdAccess::kReadWrite,
            static_cast<std::uint32_t>(std::clamp(window_counts, 0.0, 4294967295.0)),
            app,
            {},
            {}});
  od_.add(D{0x6066, 0, 2, OdAccess::kReadWrite, config_.following_error_timeout_ms, app, {}, {}});
  od_.add(D{
      ds::object::kVelocityActual,
      0,
      4,
      OdAccess::kReadOnly,
      0,
      app,
      [this] { return as_u32(saturate_counts(plant_.joint_velocity(config_.joint) * ds::kCountsPerRadian)); },
      {}});
  od_.add(D{0x6076,
            0,
            4,
            OdAccess::kConst,
            static_cast<std::uint32_t>(std::lround(plant_.joint_torque_limit(config_.joint) * 1000.0)),
            app,
            {},
            {}});
  od_.add(D{0x6077,
            0,
            2,
            OdAccess::kReadOnly,
            0,
            app,
            [this] {
              const double limit = plant_.joint_torque_limit(config_.joint);
              const double tau = std::clamp(tau_cmd_, -limit, limit);
              return static_cast<std::uint32_t>(
                  static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(1000.0 * tau / limit))));
            },
            {}});
  od_.add(D{ds::object::kTargetPosition, 0, 4, OdAccess::kReadWrite, 0, app,
            [this] { return as_u32(target_counts_); },
            [this](std::uint32_t v) {
              apply_target(as_i32(v), now_);
              return 0u;
            }});
  od_.add(D{0x6085,
            0,
            4,
            OdAccess::kReadWrite,
            static_cast<std::uint32_t>(
                std::clamp(config_.quick_stop_decel_rad_s2 * ds::kCountsPerRadian, 1.0, 4294967295.0)),
            app,
            {},
            [invalid](std::uint32_t v) { return v > 0 ? 0u : invalid; }});
  const auto counts_of = [](double rad) {
    return static_cast<std::uint32_t>(std::clamp(rad * ds::kCountsPerRadian, 1.0, 4294967295.0));
  };
  const auto positive = [invalid](std::uint32_t v) { return v > 0 ? 0u : invalid; };
  od_.add(D{0x6067, 0, 4, OdAccess::kReadWrite, counts_of(config_.position_window_rad), app, {}, {}});
  od_.add(D{ds::object::kProfileVelocity,
            0,
            4,
            OdAccess::kReadWrite,
            counts_of(config_.profile_velocity_rad_s),
            app,
            {},
            positive});
  od_.add(D{ds::object::kProfileAcceleration,
            0,
            4,
            OdAccess::kReadWrite,
            counts_of(config_.profile_acceleration_rad_s2),
            app,
            {},
            positive});
  od_.add(D{ds::object::kProfileDeceleration,
            0,
            4,
            OdAccess::kReadWrite,
            counts_of(config_.profile_acceleration_rad_s2),
            app,
            {},
            positive});
  od_.add(D{ds::object::kInterpolationTimePeriod, 0, 1, OdAccess::kConst, 2, app, {}, {}});
  od_.add(D{ds::object::kInterpolationTimePeriod, 1, 1, OdAccess::kReadWrite, 0, app, {}, {}});
  od_.add(D{ds::object::kInterpolationTimePeriod,
            2,
            1,
            OdAccess::kReadWrite,
            static_cast<std::uint8_t>(-3),
            app,
            {},
            [invalid](std::uint32_t v) {
              const auto e = static_cast<std::int8_t>(static_cast<std::uint8_t>(v));
              return (e >= -6 && e <= 0) ? 0u : invalid;
            }});
  od_.add(
      D{ds::object::kSupportedDriveModes, 0, 4, OdAccess::kConst, (1u << (kModeCsp - 1)) | 1u, app, {}, {}});
}

// ---- Power, NMT ----

void Cia402Drive::power_on(TimeNs now) {
  now_ = now;
  powered_ = true;
  booted_ = false;
  boot_at_ = now + from_seconds(config_.boot_time_s);
  od_.reset(OdArea::kApplication);
  state_ = State::kNotReadyToSwitchOn;
  state_since_ = now;
  controlword_ = 0;
  mode_ = 0;
  error_code_ = 0;
  error_register_ = 0;
  have_target_ = false;
  interpolating_ = false;
  engage_brake(true);
  if (config_.boot_time_s <= 0.0) boot(now, false);
}

void Cia402Drive::boot(TimeNs now, bool reset_application) {
  if (reset_application) {
    od_.reset(OdArea::kApplication);
    state_ = State::kNotReadyToSwitchOn;
    state_since_ = now;
    controlword_ = 0;
    mode_ = 0;
    error_code_ = 0;
    error_register_ = 0;
    have_target_ = false;
    interpolating_ = false;
    engage_brake();
  } else {
    od_.reset(OdArea::kCommunication);
  }
  booted_ = true;
  rpdo_pending_ = false;
  tpdo_sync_count_ = 0;
  last_sync_ = -1;
  nmt_ = co::NmtState::kPreOperational;
  const Expected<hal::CanFrame> f = co::encode_heartbeat(config_.node, co::NmtState::kBootUp);
  if (f) send(*f);
  next_heartbeat_ = now + ms(od_.get(co::object::kProducerHeartbeatTime, 0));
  // Self test done: the 402 state machine leaves NotReadyToSwitchOn on its own.
  if (state_ == State::kNotReadyToSwitchOn) enter(State::kSwitchOnDisabled, now);
}

void Cia402Drive::leave_operational(TimeNs now) {
  abort_connection(co::emcy_code::kCommunication, now);
}

void Cia402Drive::abort_connection(std::uint16_t code, TimeNs now) {
  if (state_ != State::kOperationEnabled && state_ != State::kQuickStopActive) return;
  switch (as_i16(od_.get(0x6007, 0))) {
    case 1:
      fault(code, co::error_register::kCommunication, now);
      break;
    case 2:
      enter(State::kSwitchOnDisabled, now);
      break;
    case 3:
      enter(State::kQuickStopActive, now);
      break;
    default:
      break;
  }
}

void Cia402Drive::on_nmt(const hal::CanFrame& f, TimeNs now) {
  const Expected<co::NmtRequest> r = co::decode_nmt(f);
  if (!r) {
    counters_.rx_malformed.inc();
    return;
  }
  if (r->node != 0 && r->node != config_.node) {
    counters_.rx_ignored.inc();
    return;
  }
  const bool was_operational = nmt_ == co::NmtState::kOperational;
  switch (r->command) {
    case co::NmtCommand::kStart:
      nmt_ = co::NmtState::kOperational;
      break;
    case co::NmtCommand::kStop:
      nmt_ = co::NmtState::kStopped;
      if (was_operational) leave_operational(now);
      break;
    case co::NmtCommand::kEnterPreOperational:
      nmt_ = co::NmtState::kPreOperational;
      if (was_operational) leave_operational(now);
      break;
    case co::NmtCommand::kResetNode:
      boot(now, true);
      break;
    case co::NmtCommand::kResetCommunication:
      if (was_operational) leave_operational(now);
      boot(now, false);
      break;
  }
}

// ---- Frames ----

void Cia402Drive::handle(const hal::CanFrame& f, TimeNs now) {
  if (f.extended || f.error || f.fd) {
    counters_.rx_ignored.inc();
    return;
  }
  const co::CobIdInfo cob = co::classify_cob_id(f.id);
  if (cob.kind == co::CobKind::kNmt) {
    on_nmt(f, now);
    return;
  }
  const bool addressed = cob.node == config_.node;
  if (cob.kind == co::CobKind::kNmtErrorControl && !addressed) {
    const co::ConsumerHeartbeat c =
        co::decode_consumer_heartbeat_entry(od_.get(co::object::kConsumerHeartbeatTime, 1));
    if (c.time_ms != 0 && cob.node == c.node && co::decode_heartbeat(f)) {
      consumer_last_ = now;
      consumer_armed_ = true;
      consumer_lost_ = false;
      return;
    }
    counters_.rx_ignored.inc();
    return;
  }
  if (cob.kind == co::CobKind::kSync) {
    if (nmt_ != co::NmtState::kOperational) {
      counters_.rx_unexpected.inc();
      return;
    }
    if (!co::decode_sync(f)) {
      counters_.rx_malformed.inc();
      return;
    }
    on_sync(now);
    return;
  }
  if (!addressed) {
    counters_.rx_ignored.inc();
    return;
  }
  switch (cob.kind) {
    case co::CobKind::kRpdo1:
      if (nmt_ != co::NmtState::kOperational) {
        counters_.rx_unexpected.inc();
        return;
      }
      on_rpdo(f, now);
      return;
    case co::CobKind::kSdoRx: {
      if (nmt_ != co::NmtState::kOperational && nmt_ != co::NmtState::kPreOperational) {
        counters_.rx_unexpected.inc();
        return;
      }
      const Expected<hal::CanFrame> reply = serve_sdo(od_, config_.node, f);
      if (reply) {
        if (reply->data[0] == co::sdo_cs::kAbort) ++sdo_aborts_;
        send(*reply);
      } else if (reply.status() == Status::kMalformed) {
        counters_.rx_malformed.inc();
      }
      return;
    }
    default:
      counters_.rx_ignored.inc();  // our own kinds (TPDO, SDO tx, heartbeat) or other PDOs
      return;
  }
}

void Cia402Drive::on_rpdo(const hal::CanFrame& f, TimeNs now) {
  const bool enabled = (od_.get(co::object::kRpdoCommunication, 1) & co::kPdoCobIdInvalid) == 0 &&
                       od_.get(co::object::kRpdoMapping, 0) == 2;
  if (!enabled) {
    counters_.rx_unexpected.inc();
    return;
  }
  if (f.rtr || f.len < ds::kPdo1Len) {
    counters_.rx_malformed.inc();
    send_emcy(co::emcy_code::kPdoLengthError,
              static_cast<std::uint8_t>(error_register_ | co::error_register::kCommunication));
    return;
  }
  hal::CanFrame pdo = f;
  pdo.len = ds::kPdo1Len;  // surplus bytes are not mapped
  const Expected<ds::Rpdo1> r = ds::decode_rpdo1(pdo);
  const Expected<std::int32_t> counts = ds::pdo1_position_counts(pdo);
  if (!r || !counts) {
    counters_.rx_malformed.inc();
    return;
  }
  const std::uint32_t type = od_.get(co::object::kRpdoCommunication, 2);
  if (type >= 254) {  // asynchronous: act at once
    apply_target(*counts, now);
    apply_controlword(r->controlword, now);
    if (state_ == State::kOperationEnabled) have_target_ = true;
    return;
  }
  rpdo_pending_ = true;
  rpdo_cw_ = r->controlword;
  rpdo_target_ = *counts;
}

void Cia402Drive::on_sync(TimeNs now) {
  ++syncs_;
  if (last_sync_ >= 0 && now > last_sync_)
    sync_interval_ = std::clamp<DurationNs>(now - last_sync_, ms(1), ms(100));
  last_sync_ = now;
  if (rpdo_pending_) {
    rpdo_pending_ = false;
    apply_target(rpdo_target_, now);  // first: a PP set-point edge in the same PDO takes this target
    apply_controlword(rpdo_cw_, now);
    if (state_ == State::kOperationEnabled) have_target_ = true;
  }
  if (state_ == State::kOperationEnabled && mode_ == kCsp && have_target_ &&
      (controlword_ & ds::cw::kHalt) == 0) {
    interp_from_ = interpolating_ ? interpolated(now) : setpoint_;
    interp_to_ = ds::counts_to_rad(target_counts_);
    interp_t0_ = now;
    // 0x60C2 when the master set it, else the measured SYNC interval.
    const std::uint32_t value = od_.get(ds::object::kInterpolationTimePeriod, 1);
    const auto exponent =
        static_cast<std::int8_t>(static_cast<std::uint8_t>(od_.get(ds::object::kInterpolationTimePeriod, 2)));
    DurationNs period = sync_interval_;
    if (value > 0) {
      period = static_cast<DurationNs>(value);
      for (int e = 9 + exponent; e > 0; --e) period *= 10;
    }
    interp_period_ = std::clamp<DurationNs>(period, us(100), ms(100));
    interpolating_ = true;
  }
  const bool tpdo_on = (od_.get(co::object::kTpdoCommunication, 1) & co::kPdoCobIdInvalid) == 0 &&
                       od_.get(co::object::kTpdoMapping, 0) == 2;
  if (!tpdo_on) return;
  const std::uint32_t type = std::max<std::uint32_t>(1, od_.get(co::object::kTpdoCommunication, 2));
  if (++tpdo_sync_count_ < type) return;
  tpdo_sync_count_ = 0;
  const Expected<hal::CanFrame> f = ds::encode_tpdo1_counts(config_.node, statusword(), position_counts());
  if (f) send(*f);
}

// ---- CiA 402 state machine ----

void Cia402Drive::apply_controlword(std::uint16_t cw, TimeNs now) {
  const std::uint16_t prev = controlword_;
  controlword_ = cw;
  const bool reset_edge = (cw & ds::cw::kFaultReset) != 0 && (prev & ds::cw::kFaultReset) == 0;
  switch (state_) {
    case State::kNotReadyToSwitchOn:
    case State::kFaultReactionActive:
    case State::kUnknown:
      return;
    case State::kFault:
      if (reset_edge && !estop_) {
        error_code_ = 0;
        error_register_ = 0;
        send_emcy(co::emcy_code::kNoError, 0);
        enter(State::kSwitchOnDisabled, now);
      }
      return;
    default:
      break;
  }
  if (state_ == State::kOperationEnabled && mode_ == kPp) {
    const bool rise = (cw & ds::cw::kNewSetPoint) != 0 && (prev & ds::cw::kNewSetPoint) == 0;
    if (rise && ds::decode_command(static_cast<std::uint16_t>(cw & ~ds::cw::kFaultReset)) ==
                    ds::Command::kEnableOperation) {
      const double goal = ds::counts_to_rad(target_counts_);
      pp_target_ = (cw & ds::cw::kRelative) != 0 ? pp_target_ + goal : goal;
      pp_active_ = true;
      pp_ack_ = true;
      stopping_ = false;
    }
    if ((cw & ds::cw::kNewSetPoint) == 0) pp_ack_ = false;
  }
  using C = ds::Command;
  const C c = ds::decode_command(static_cast<std::uint16_t>(cw & ~ds::cw::kFaultReset));
  switch (state_) {
    case State::kSwitchOnDisabled:
      if (c == C::kShutdown) enter(State::kReadyToSwitchOn, now);
      break;
    case State::kReadyToSwitchOn:
      if (c == C::kSwitchOn) {
        enter(State::kSwitchedOn, now);
      } else if (c == C::kEnableOperation) {
        enter(State::kSwitchedOn, now);
        enter(State::kOperationEnabled, now);
      } else if (c == C::kDisableVoltage || c == C::kQuickStop) {
        enter(State::kSwitchOnDisabled, now);
      }
      break;
    case State::kSwitchedOn:
      if (c == C::kEnableOperation)
        enter(State::kOperationEnabled, now);
      else if (c == C::kShutdown)
        enter(State::kReadyToSwitchOn, now);
      else if (c == C::kDisableVoltage || c == C::kQuickStop)
        enter(State::kSwitchOnDisabled, now);
      break;
    case State::kOperationEnabled:
      if (c == C::kSwitchOn)
        enter(State::kSwitchedOn, now);
      else if (c == C::kShutdown)
        enter(State::kReadyToSwitchOn, now);
      else if (c == C::kDisableVoltage)
        enter(State::kSwitchOnDisabled, now);
      else if (c == C::kQuickStop) {
        if (as_i16(od_.get(ds::object::kQuickStopOptionCode, 0)) == 0)
          enter(State::kSwitchOnDisabled, now);
        else
          enter(State::kQuickStopActive, now);
      }
      break;
    case State::kQuickStopActive:
      if (c == C::kDisableVoltage)
        enter(State::kSwitchOnDisabled, now);
      else if (c == C::kEnableOperation && quick_stop_stays())
        enter(State::kOperationEnabled, now);
      break;
    default:
      break;
  }
}

void Cia402Drive::apply_target(std::int32_t counts, TimeNs now) {
  (void)now;
  target_counts_ = counts;
  if (state_ == State::kOperationEnabled) have_target_ = true;
}

bool Cia402Drive::quick_stop_stays() const {
  const std::int16_t o = as_i16(od_.get(ds::object::kQuickStopOptionCode, 0));
  return o >= 5 && o <= 8;
}

void Cia402Drive::pp_step(double dt) {
  const double vmax = static_cast<double>(od_.get(ds::object::kProfileVelocity, 0)) / ds::kCountsPerRadian;
  const double acc = static_cast<double>(od_.get(ds::object::kProfileAcceleration, 0)) / ds::kCountsPerRadian;
  const double dec = static_cast<double>(od_.get(ds::object::kProfileDeceleration, 0)) / ds::kCountsPerRadian;
  const double dist = pp_target_ - setpoint_;
  const double v = setpoint_vel_;
  // Fastest velocity that can still stop at the target, capped at the profile velocity.
  const double desired = std::copysign(std::min(vmax, std::sqrt(2.0 * dec * std::fabs(dist))), dist);
  const bool braking = std::fabs(desired) < std::fabs(v) || desired * v < 0.0;
  const double dv = (braking ? dec : acc) * dt;
  const double v_next = v + std::clamp(desired - v, -dv, dv);
  const double step = v_next * dt;
  if (std::fabs(dist) <= std::fabs(step) + 1e-9 && std::fabs(v_next) <= 2.0 * dec * dt + 1e-9) {
    setpoint_ = pp_target_;
    setpoint_vel_ = 0.0;
    pp_active_ = false;
    return;
  }
  setpoint_vel_ = v_next;
  setpoint_ += step;
}

void Cia402Drive::enter(State s, TimeNs now) {
  if (s == state_) return;
  state_ = s;
  state_since_ = now;
  switch (s) {
    case State::kOperationEnabled: {
      brake_ = false;
      setpoint_ = plant_.joint_position(config_.joint);
      setpoint_vel_ = 0.0;
      interpolating_ = false;
      have_target_ = false;
      stopping_ = false;
      pp_target_ = setpoint_;
      pp_active_ = false;
      pp_ack_ = false;
      gains_at_ = -1;
      refresh_gains(now);
      break;
    }
    case State::kQuickStopActive:
      brake_ = false;
      stopping_ = true;
      setpoint_ = interpolating_ ? interpolated(now) : setpoint_;
      setpoint_vel_ = plant_.joint_velocity(config_.joint);
      interpolating_ = false;
      break;
    default:
      engage_brake();
      interpolating_ = false;
      have_target_ = false;
      break;
  }
  saturated_since_.reset();
  following_since_.reset();
}

void Cia402Drive::fault(std::uint16_t code, std::uint8_t error_register_bits, TimeNs now) {
  if (state_ == State::kFault || state_ == State::kFaultReactionActive) return;
  error_code_ = code;
  error_register_ = static_cast<std::uint8_t>(error_register_ | error_register_bits | kErrGeneric);
  enter(State::kFaultReactionActive, now);
  send_emcy(code, error_register_);
}

void Cia402Drive::send_emcy(std::uint16_t code, std::uint8_t error_register) {
  if (!booted_ || nmt_ == co::NmtState::kStopped) return;
  co::Emcy e;
  e.error_code = code;
  e.error_register = error_register;
  e.manufacturer[0] = static_cast<std::uint8_t>(state_);
  const Expected<hal::CanFrame> f = co::encode_emcy(config_.node, e);
  if (f && send(*f)) ++emcy_sent_;
}

void Cia402Drive::set_emergency_stop(bool active, TimeNs now) {
  estop_ = active;
  if (active && state_ != State::kNotReadyToSwitchOn) fault(co::emcy_code::kExternal, 0, now);
}

// ---- Motion ----

void Cia402Drive::engage_brake(bool force) {
  if (brake_ && !force) return;
  brake_ = true;
  stopping_ = false;
  brake_position_ = plant_.joint_position(config_.joint);
  brake_slipping_ = std::fabs(plant_.joint_velocity(config_.joint)) > kBrakeLatchSpeed;
  const JointServo s = plant_.suggest_joint_servo(config_.joint, config_.brake_bandwidth_hz, 1.0);
  brake_kp_ = s.kp;
  brake_kd_ = s.kd;
}

void Cia402Drive::refresh_gains(TimeNs now) {
  if (gains_at_ >= 0 && now - gains_at_ < kGainRefresh) return;
  gains_at_ = now;
  const JointServo s =
      plant_.suggest_joint_servo(config_.joint, config_.servo_bandwidth_hz, config_.servo_damping_ratio);
  kp_ = s.kp;
  kd_ = s.kd;
  const JointServo b = plant_.suggest_joint_servo(config_.joint, config_.brake_bandwidth_hz, 1.0);
  brake_kp_ = b.kp;
  brake_kd_ = b.kd;
}

double Cia402Drive::interpolated(TimeNs t) const {
  if (interp_period_ <= 0 || t >= interp_t0_ + interp_period_) return interp_to_;
  if (t <= interp_t0_) return interp_from_;
  const double s = static_cast<double>(t - interp_t0_) / static_cast<double>(interp_period_);
  return interp_from_ + s * (interp_to_ - interp_from_);
}

void Cia402Drive::servo(const Tick& tick) {
  const int j = config_.joint;
  const double q = plant_.joint_position(j);
  const double qd = plant_.joint_velocity(j);
  const double g = plant_.gravity_torque(j);
  const double limit = plant_.joint_torque_limit(j);
  const double dt = tick.dt_s();
  refresh_gains(tick.now_ns);
  double tau = 0.0;
  if (brake_) {
    // A friction brake: it slips (damping only) until the joint stands still, then holds there.
    if (brake_slipping_ && std::fabs(qd) <= kBrakeLatchSpeed) {
      brake_slipping_ = false;
      brake_position_ = q;
    }
    tau =
        brake_slipping_ ? -4.0 * brake_kd_ * qd + g : brake_kp_ * (brake_position_ - q) - brake_kd_ * qd + g;
  } else {
    const bool halted = (controlword_ & ds::cw::kHalt) != 0;
    const bool csp = mode_ == kCsp;
    const bool follow = state_ == State::kOperationEnabled && !halted;
    if (follow && mode_ == kPp && pp_active_) {
      pp_step(dt);
    } else if (follow && csp && interpolating_) {
      stopping_ = false;
      const TimeNs mid = tick.now_ns + tick.period_ns / 2;
      setpoint_ = interpolated(mid);
      setpoint_vel_ = (mid < interp_t0_ + interp_period_ && interp_period_ > 0)
                          ? (interp_to_ - interp_from_) / to_seconds(interp_period_)
                          : 0.0;
    } else {
      // Halt or quick stop while moving: ramp down from here (a halted PP move resumes on release).
      if (!follow && (interpolating_ || (pp_active_ && setpoint_vel_ != 0.0))) {
        interpolating_ = false;
        stopping_ = true;
      }
      if (stopping_) {
        // Ramp the set-point velocity down at the quick-stop deceleration (0x6085).
        const double decel = static_cast<double>(od_.get(0x6085, 0)) / ds::kCountsPerRadian;
        const double dv = decel * dt;
        if (std::fabs(setpoint_vel_) <= dv) {
          setpoint_vel_ = 0.0;
          stopping_ = false;
        } else {
          setpoint_vel_ -= std::copysign(dv, setpoint_vel_);
        }
        setpoint_ += setpoint_vel_ * dt;
      } else {
        setpoint_vel_ = 0.0;
      }
    }
    tau = kp_ * (setpoint_ - q) + kd_ * (setpoint_vel_ - qd) + g;
  }
  tau_cmd_ = tau;
  saturated_ = std::fabs(tau) >= limit;
  plant_.set_joint_torque(j, std::clamp(tau, -limit, limit));
}

void Cia402Drive::check_faults(const Tick& tick) {
  const TimeNs t = tick.now_ns + tick.period_ns;  // the plant is at the end of the tick now
  if (state_ == State::kQuickStopActive && !stopping_ && !quick_stop_stays()) {
    enter(State::kSwitchOnDisabled, t);
  }
  if (state_ == State::kFaultReactionActive &&
      t - state_since_ >= from_seconds(config_.fault_reaction_time_s)) {
    enter(State::kFault, t);
  }
  if (state_ != State::kOperationEnabled) {
    following_error_ = false;
    saturated_since_.reset();
    following_since_.reset();
    return;
  }
  const std::uint32_t window = od_.get(ds::object::kFollowingErrorWindow, 0);
  const double error = setpoint_ - position_actual();
  following_error_ =
      window != 0xFFFFFFFFu && std::fabs(error) * ds::kCountsPerRadian > static_cast<double>(window);
  if (following_error_) {
    if (!following_since_) following_since_ = t;
    if (t - *following_since_ >= ms(od_.get(0x6066, 0))) {
      fault(co::emcy_code::kFollowingError, co::error_register::kDeviceProfile, t);
      return;
    }
  } else {
    following_since_.reset();
  }
  if (saturated_) {
    if (!saturated_since_) saturated_since_ = t;
    if (t - *saturated_since_ >= from_seconds(config_.saturation_fault_time_s)) {
      fault(co::emcy_code::kContinuousOverCurrent, co::error_register::kCurrent, t);
    }
  } else {
    saturated_since_.reset();
  }
}

double Cia402Drive::position_actual() const {
  return plant_.joint_position(config_.joint) + noise_now_;
}

std::int32_t Cia402Drive::position_counts() const {
  return saturate_counts(position_actual() * ds::kCountsPerRadian);
}

std::uint16_t Cia402Drive::statusword() const {
  std::uint16_t sw = ds::statusword_bits(state_);
  if (state_ != State::kNotReadyToSwitchOn) sw |= ds::sw::kVoltageEnabled;
  sw |= ds::sw::kRemote;
  if (state_ == State::kOperationEnabled) {
    if (following_error_) sw |= ds::sw::kFollowingError;
    if (saturated_) sw |= ds::sw::kInternalLimit;
    const double error_counts = [&] {
      if (mode_ == kPp) return std::fabs(pp_target_ - position_actual()) * ds::kCountsPerRadian;
      const double target = have_target_ ? ds::counts_to_rad(target_counts_) : setpoint_;
      return std::fabs(target - position_actual()) * ds::kCountsPerRadian;
    }();
    if (mode_ == kCsp) {
      if ((controlword_ & ds::cw::kHalt) == 0) sw |= ds::sw::kFollowsTarget;
      if (error_counts * 10.0 <= static_cast<double>(od_.get(ds::object::kFollowingErrorWindow, 0))) {
        sw |= ds::sw::kTargetReached;
      }
    } else if (mode_ == kPp) {
      if (pp_ack_) sw |= ds::sw::kSetPointAcknowledge;
      if (!pp_active_ && error_counts <= static_cast<double>(od_.get(0x6067, 0)))
        sw |= ds::sw::kTargetReached;
    }
  }
  return sw;
}

// ---- Tick ----

void Cia402Drive::step(const Tick& tick) {
  now_ = tick.now_ns;
  if (!powered_) {
    hal::CanFrame f;
    while (receive(f)) counters_.rx_ignored.inc();
    return;
  }
  noise_now_ = noise_.gaussian(config_.encoder_noise_rad);
  if (!booted_ && tick.now_ns >= boot_at_) boot(tick.now_ns, false);
  const bool bus_off = port_.error_state().state == hal::BusErrorState::kBusOff;
  if (was_bus_off_ && !bus_off) {
    send_emcy(co::emcy_code::kRecoveredFromBusOff,
              static_cast<std::uint8_t>(error_register_ | co::error_register::kCommunication));
  }
  was_bus_off_ = bus_off;
  hal::CanFrame f;
  while (receive(f)) {
    if (!booted_) {
      counters_.rx_unexpected.inc();
      continue;
    }
    handle(f, tick.now_ns);
  }
  servo(tick);
}

void Cia402Drive::publish(const Tick& tick) {
  if (!powered_ || !booted_) return;
  check_faults(tick);
  const co::ConsumerHeartbeat consumer =
      co::decode_consumer_heartbeat_entry(od_.get(co::object::kConsumerHeartbeatTime, 1));
  if (consumer_armed_ && !consumer_lost_ && consumer.time_ms != 0 && nmt_ != co::NmtState::kStopped &&
      tick.now_ns - consumer_last_ > ms(consumer.time_ms)) {
    consumer_lost_ = true;
    send_emcy(co::emcy_code::kHeartbeatError,
              static_cast<std::uint8_t>(error_register_ | co::error_register::kCommunication));
    abort_connection(co::emcy_code::kHeartbeatError, tick.now_ns);
  }
  const DurationNs period = ms(od_.get(co::object::kProducerHeartbeatTime, 0));
  if (period > 0 && tick.now_ns >= next_heartbeat_) {
    const Expected<hal::CanFrame> f = co::encode_heartbeat(config_.node, nmt_);
    if (f) send(*f);
    next_heartbeat_ += period;
    if (next_heartbeat_ <= tick.now_ns) next_heartbeat_ = tick.now_ns + period;
  }
}

}  // namespace gk::sim
