#include "hal/protocol/host_link.hpp"

#include <cmath>
#include <limits>

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::host_link {
namespace {

using hal::ContactStream;
using hal::ExploreCommand;
using hal::ExploreMode;
using hal::ExploreStatus;
using hal::FaultReport;
using hal::GraspCommand;
using hal::Heartbeat;
using hal::Pose;
using hal::ResetCommand;
using hal::StatusReport;
using hal::Telemetry;
using hal::Vec3;
using hal::VisionMeasurement;

constexpr double kUnitTolerance = 1e-3;  // |norm - 1| accepted for quaternions and directions

// Payload sizes of the fixed-size types.
constexpr std::size_t kGraspBytes = 4 + 2 * kPoseBytes + 12 + 12 + 1;              // 85
constexpr std::size_t kExploreHeadBytes = 5;                                       // id, mode
constexpr std::size_t kExploreStartBytes = kExploreHeadBytes + kPoseBytes + 12;    // 45
constexpr std::size_t kExploreExecuteBytes = kExploreHeadBytes + 4 * 13 + 12 + 4;  // 73
constexpr std::size_t kExploreStatusBytes = 38;
constexpr double kMaxLiftHeightM = 1.0;
constexpr std::size_t kVisionBytes = 8 + 2 * kPoseBytes + 4;  // 68
constexpr std::size_t kResetBytes = 4;
constexpr std::size_t kStatusBytes = 37;
constexpr std::size_t kTelemetryBytes = 8 + 6 * 4 + 2 * 4 + 6 * 4;  // 64
constexpr std::size_t kFaultBytes = 14;
static_assert(kGraspBytes == 85 && kVisionBytes == 68 && kTelemetryBytes == 64);

// ---- bounded writer / reader over a byte span ----

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v) {
    if (room(1)) out_[pos_] = v;
    pos_ += 1;
  }
  void u16(std::uint16_t v) {
    if (room(2)) put_u16_le(&out_[pos_], v);
    pos_ += 2;
  }
  void u32(std::uint32_t v) {
    if (room(4)) put_u32_le(&out_[pos_], v);
    pos_ += 4;
  }
  void i64(std::int64_t v) {
    const auto u = static_cast<std::uint64_t>(v);
    u32(static_cast<std::uint32_t>(u & 0xFFFFFFFFu));
    u32(static_cast<std::uint32_t>(u >> 32));
  }
  void f32(double v) {
    if (room(4)) put_f32_le(&out_[pos_], static_cast<float>(v));
    pos_ += 4;
  }
  void vec3(const Vec3& v) {
    for (double x : v) f32(x);
  }
  void pose(const Pose& p) {
    vec3(p.position_m);
    for (double x : p.orientation_wxyz) f32(x);
  }
  std::size_t pos() const { return pos_; }
  bool overflowed() const { return pos_ > out_.size(); }
  std::uint8_t* at(std::size_t i) { return &out_[i]; }

 private:
  bool room(std::size_t n) const { return pos_ + n <= out_.size(); }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
};

// Callers check the payload size first, so reads never run past the end.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return in_[pos_++]; }
  std::uint16_t u16() {
    const std::uint16_t v = get_u16_le(&in_[pos_]);
    pos_ += 2;
    return v;
  }
  std::uint32_t u32() {
    const std::uint32_t v = get_u32_le(&in_[pos_]);
    pos_ += 4;
    return v;
  }
  std::int64_t i64() {
    const std::uint64_t lo = u32();
    const std::uint64_t hi = u32();
    return static_cast<std::int64_t>(lo | (hi << 32));
  }
  double f32() {
    const float v = get_f32_le(&in_[pos_]);
    pos_ += 4;
    return static_cast<double>(v);
  }
  Vec3 vec3() {
    Vec3 v{};
    for (double& x : v) x = f32();
    return v;
  }
  Pose pose() {
    Pose p;
    p.position_m = vec3();
    for (double& x : p.orientation_wxyz) x = f32();
    return p;
  }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

// ---- value checks shared by encode and decode ----

bool is_f32(double v) {
  return std::isfinite(v) && std::fabs(v) <= static_cast<double>(std::numeric_limits<float>::max());
}

struct Check {
  Reject r = Reject::kNone;
  void finite(double v) {
    if (r == Reject::kNone && !is_f32(v)) r = Reject::kNotFinite;
  }
  void finite(const Vec3& v) {
    for (double x : v) finite(x);
  }
  void value(bool good) {
    if (r == Reject::kNone && !good) r = Reject::kBadValue;
  }
  void enumeration(bool good) {
    if (r == Reject::kNone && !good) r = Reject::kBadEnum;
  }
  void unit(const double* v, std::size_t n) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      finite(v[i]);
      s += v[i] * v[i];
    }
    if (r == Reject::kNone) value(std::fabs(std::sqrt(s) - 1.0) <= kUnitTolerance);
  }
  void pose(const Pose& p) {
    finite(p.position_m);
    unit(p.orientation_wxyz.data(), 4);
  }
  void non_negative(double v) {
    finite(v);
    value(r != Reject::kNone || v >= 0.0);
  }
};

Reject validate(const GraspCommand& m) {
  Check c;
  c.pose(m.pre_grasp);
  c.pose(m.grasp);
  c.unit(m.approach.data(), 3);
  c.non_negative(m.opening_m);
  c.non_negative(m.force_limit_n);
  c.non_negative(m.lift_height_m);
  c.enumeration(static_cast<std::uint8_t>(m.type) < hal::kGraspTypeCount);
  return c.r;
}
Reject validate(const ExploreCommand& m) {
  Check c;
  switch (m.mode) {
    case ExploreMode::kAttractors:
      if (m.count > hal::kMaxAttractors) return Reject::kCountTooLarge;
      for (std::size_t i = 0; i < m.count; ++i) c.finite(m.attractors_m[i]);
      break;
    case ExploreMode::kStart:
      c.pose(m.box.pose);
      c.finite(m.box.size_m);
      break;
    case ExploreMode::kExecute:
      for (const hal::FingerTarget& f : m.affordance.fingers) c.finite(f.position_m);
      c.unit(m.affordance.approach.data(), 3);
      c.non_negative(m.affordance.lift_height_m);
      c.value(c.r != Reject::kNone || m.affordance.lift_height_m <= kMaxLiftHeightM);
      break;
    case ExploreMode::kStop:
      break;
    default:
      return Reject::kBadEnum;
  }
  return c.r;
}
Reject validate(const VisionMeasurement& m) {
  Check c;
  c.pose(m.hand);
  c.pose(m.target);
  c.non_negative(m.quality);
  c.value(c.r != Reject::kNone || m.quality <= 1.0);
  return c.r;
}
Reject validate(const ResetCommand&) {
  return Reject::kNone;
}
Reject validate(const Heartbeat&) {
  return Reject::kNone;
}
Reject validate(const StatusReport& m) {
  Check c;
  c.enumeration(static_cast<std::uint8_t>(m.phase) < hal::kSequencerPhaseCount);
  c.enumeration(static_cast<std::uint8_t>(m.outcome) < hal::kGraspOutcomeCount);
  c.enumeration(static_cast<std::uint8_t>(m.reason) < hal::kGraspReasonCount);
  c.finite(m.lift_height_m);
  return c.r;
}
Reject validate(const Telemetry& m) {
  Check c;
  for (double q : m.arm_position_rad) c.finite(q);
  c.finite(m.gripper_opening_m);
  c.finite(m.gripper_force_n);
  c.finite(m.wrench.force_n);
  c.finite(m.wrench.torque_n_m);
  return c.r;
}
Reject validate(const ContactStream& m) {
  if (m.count > hal::kMaxContactsPerBatch) return Reject::kCountTooLarge;
  Check c;
  for (std::size_t i = 0; i < m.count; ++i) {
    const hal::Contact& k = m.contacts[i];
    c.finite(k.position_m);
    c.finite(k.normal);
    c.non_negative(k.normal_force_n);
    c.enumeration(k.fingertip < hal::kHandFingers);
  }
  return c.r;
}
Reject validate(const ExploreStatus& m) {
  Check c;
  c.enumeration(static_cast<std::uint8_t>(m.phase) < hal::kExplorePhaseCount);
  c.enumeration(static_cast<std::uint8_t>(m.outcome) < hal::kExploreOutcomeCount);
  c.enumeration(static_cast<std::uint8_t>(m.reason) < hal::kExploreReasonCount);
  c.value(c.r != Reject::kNone || m.fingers_in_contact < (1u << hal::kHandFingers));
  c.finite(m.lift_height_m);
  return c.r;
}
Reject validate(const FaultReport& m) {
  Check c;
  c.enumeration(static_cast<std::uint8_t>(m.device) < hal::kDeviceIdCount);
  return c.r;
}

// ---- payload writers ----

void write(Writer& w, const GraspCommand& m) {
  w.u32(m.id);
  w.pose(m.pre_grasp);
  w.pose(m.grasp);
  w.vec3(m.approach);
  w.f32(m.opening_m);
  w.f32(m.force_limit_n);
  w.f32(m.lift_height_m);
  w.u8(static_cast<std::uint8_t>(m.type));
}
void write(Writer& w, const ExploreCommand& m) {
  w.u32(m.id);
  w.u8(static_cast<std::uint8_t>(m.mode));
  switch (m.mode) {
    case ExploreMode::kAttractors:
      w.u8(m.count);
      for (std::size_t i = 0; i < m.count && i < hal::kMaxAttractors; ++i) w.vec3(m.attractors_m[i]);
      break;
    case ExploreMode::kStart:
      w.pose(m.box.pose);
      w.vec3(m.box.size_m);
      break;
    case ExploreMode::kExecute:
      for (const hal::FingerTarget& f : m.affordance.fingers) {
        w.vec3(f.position_m);
        w.u8(f.used ? 1 : 0);
      }
      w.vec3(m.affordance.approach);
      w.f32(m.affordance.lift_height_m);
      break;
    default:
      break;
  }
}
void write(Writer& w, const ExploreStatus& m) {
  w.i64(m.time_ns);
  w.u32(m.command_id);
  w.u8(static_cast<std::uint8_t>(m.phase));
  w.u8(static_cast<std::uint8_t>(m.outcome));
  w.u8(static_cast<std::uint8_t>(m.reason));
  w.u32(m.contacts);
  w.u32(m.contacts_sent);
  w.u32(m.contacts_dropped);
  w.u16(m.small_reconfigurations);
  w.u16(m.large_reconfigurations);
  w.u16(m.attractors);
  w.u8(m.fingers_in_contact);
  w.f32(m.lift_height_m);
}
void write(Writer& w, const VisionMeasurement& m) {
  w.i64(m.capture_time_ns);
  w.pose(m.hand);
  w.pose(m.target);
  w.f32(m.quality);
}
void write(Writer& w, const ResetCommand& m) {
  w.u32(m.token);
}
void write(Writer&, const Heartbeat&) {}
void write(Writer& w, const StatusReport& m) {
  w.i64(m.time_ns);
  w.u32(m.command_id);
  w.u8(static_cast<std::uint8_t>(m.phase));
  w.u8(static_cast<std::uint8_t>(m.outcome));
  w.u16(m.active_faults);
  w.u16(m.first_fault_code);
  w.u8(static_cast<std::uint8_t>(m.reason));
  w.f32(m.lift_height_m);
  w.u32(m.session);
  w.u32(m.host_counter);
  w.u16(m.rejected_bad_mac);
  w.u16(m.rejected_stale_counter);
  w.u16(m.rejected_wrong_session);
}
void write(Writer& w, const Telemetry& m) {
  w.i64(m.time_ns);
  for (double q : m.arm_position_rad) w.f32(q);
  w.f32(m.gripper_opening_m);
  w.f32(m.gripper_force_n);
  w.vec3(m.wrench.force_n);
  w.vec3(m.wrench.torque_n_m);
}
void write(Writer& w, const ContactStream& m) {
  w.u8(m.count);
  for (std::size_t i = 0; i < m.count && i < hal::kMaxContactsPerBatch; ++i) {
    const hal::Contact& k = m.contacts[i];
    w.vec3(k.position_m);
    w.vec3(k.normal);
    w.f32(k.normal_force_n);
    w.u8(k.fingertip);
    w.i64(k.time_ns);
  }
}
void write(Writer& w, const FaultReport& m) {
  w.u16(m.code);
  w.u8(static_cast<std::uint8_t>(m.device));
  w.u8(m.detail);
  w.u16(m.device_error);
  w.i64(m.time_ns);
}

std::size_t payload_size(const Message& m) {
  switch (m.index()) {
    case 0:
      return kGraspBytes;
    case 1: {
      const ExploreCommand& e = *std::get_if<ExploreCommand>(&m);
      switch (e.mode) {
        case ExploreMode::kAttractors: {
          const auto n = e.count;
          return kExploreHeadBytes + 1u + 12u * (n <= hal::kMaxAttractors ? n : hal::kMaxAttractors);
        }
        case ExploreMode::kStart:
          return kExploreStartBytes;
        case ExploreMode::kExecute:
          return kExploreExecuteBytes;
        default:
          return kExploreHeadBytes;
      }
    }
    case 2:
      return kVisionBytes;
    case 3:
      return kResetBytes;
    case 4:
      return kStatusBytes;
    case 5:
      return kTelemetryBytes;
    case 6: {
      const auto n = std::get_if<ContactStream>(&m)->count;
      return 1u + kContactBytes * (n <= hal::kMaxContactsPerBatch ? n : hal::kMaxContactsPerBatch);
    }
    case 7:
      return kFaultBytes;
    case 8:
      return kExploreStatusBytes;
    default:
      return 0;  // Heartbeat
  }
}

// ---- payload readers: return kBadPayloadSize / kCountTooLarge or the value check ----

Reject read(std::span<const std::uint8_t> p, GraspCommand& m) {
  if (p.size() != kGraspBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.id = r.u32();
  m.pre_grasp = r.pose();
  m.grasp = r.pose();
  m.approach = r.vec3();
  m.opening_m = r.f32();
  m.force_limit_n = r.f32();
  m.lift_height_m = r.f32();
  m.type = static_cast<hal::GraspType>(r.u8());
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, ExploreCommand& m) {
  if (p.size() < kExploreHeadBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.id = r.u32();
  const std::uint8_t mode = r.u8();
  if (mode >= hal::kExploreModeCount) return Reject::kBadEnum;
  m.mode = static_cast<ExploreMode>(mode);
  switch (m.mode) {
    case ExploreMode::kAttractors:
      if (p.size() < kExploreHeadBytes + 1u) return Reject::kBadPayloadSize;
      m.count = r.u8();
      if (m.count > hal::kMaxAttractors) return Reject::kCountTooLarge;
      if (p.size() != kExploreHeadBytes + 1u + 12u * m.count) return Reject::kBadPayloadSize;
      for (std::size_t i = 0; i < m.count; ++i) m.attractors_m[i] = r.vec3();
      break;
    case ExploreMode::kStart:
      if (p.size() != kExploreStartBytes) return Reject::kBadPayloadSize;
      m.box.pose = r.pose();
      m.box.size_m = r.vec3();
      break;
    case ExploreMode::kExecute:
      if (p.size() != kExploreExecuteBytes) return Reject::kBadPayloadSize;
      for (hal::FingerTarget& f : m.affordance.fingers) {
        f.position_m = r.vec3();
        const std::uint8_t used = r.u8();
        if (used > 1) return Reject::kBadEnum;
        f.used = used == 1;
      }
      m.affordance.approach = r.vec3();
      m.affordance.lift_height_m = r.f32();
      break;
    case ExploreMode::kStop:
      if (p.size() != kExploreHeadBytes) return Reject::kBadPayloadSize;
      break;
  }
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, VisionMeasurement& m) {
  if (p.size() != kVisionBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.capture_time_ns = r.i64();
  m.hand = r.pose();
  m.target = r.pose();
  m.quality = r.f32();
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, ResetCommand& m) {
  if (p.size() != kResetBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.token = r.u32();
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, Heartbeat& m) {
  if (!p.empty()) return Reject::kBadPayloadSize;
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, StatusReport& m) {
  if (p.size() != kStatusBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.time_ns = r.i64();
  m.command_id = r.u32();
  m.phase = static_cast<hal::SequencerPhase>(r.u8());
  m.outcome = static_cast<hal::GraspOutcome>(r.u8());
  m.active_faults = r.u16();
  m.first_fault_code = r.u16();
  m.reason = static_cast<hal::GraspReason>(r.u8());
  m.lift_height_m = r.f32();
  m.session = r.u32();
  m.host_counter = r.u32();
  m.rejected_bad_mac = r.u16();
  m.rejected_stale_counter = r.u16();
  m.rejected_wrong_session = r.u16();
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, Telemetry& m) {
  if (p.size() != kTelemetryBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.time_ns = r.i64();
  for (double& q : m.arm_position_rad) q = r.f32();
  m.gripper_opening_m = r.f32();
  m.gripper_force_n = r.f32();
  m.wrench.force_n = r.vec3();
  m.wrench.torque_n_m = r.vec3();
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, ContactStream& m) {
  if (p.empty()) return Reject::kBadPayloadSize;
  Reader r(p);
  m.count = r.u8();
  if (m.count > hal::kMaxContactsPerBatch) return Reject::kCountTooLarge;
  if (p.size() != 1u + kContactBytes * m.count) return Reject::kBadPayloadSize;
  for (std::size_t i = 0; i < m.count; ++i) {
    hal::Contact& k = m.contacts[i];
    k.position_m = r.vec3();
    k.normal = r.vec3();
    k.normal_force_n = r.f32();
    k.fingertip = r.u8();
    k.time_ns = r.i64();
  }
  return validate(m);
}
Reject read(std::span<const std::uint8_t> p, FaultReport& m) {
  if (p.size() != kFaultBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.code = r.u16();
  m.device = static_cast<hal::DeviceId>(r.u8());
  m.detail = r.u8();
  m.device_error = r.u16();
  m.time_ns = r.i64();
  return validate(m);
}

Reject read(std::span<const std::uint8_t> p, ExploreStatus& m) {
  if (p.size() != kExploreStatusBytes) return Reject::kBadPayloadSize;
  Reader r(p);
  m.time_ns = r.i64();
  m.command_id = r.u32();
  m.phase = static_cast<hal::ExplorePhase>(r.u8());
  m.outcome = static_cast<hal::ExploreOutcome>(r.u8());
  m.reason = static_cast<hal::ExploreReason>(r.u8());
  m.contacts = r.u32();
  m.contacts_sent = r.u32();
  m.contacts_dropped = r.u32();
  m.small_reconfigurations = r.u16();
  m.large_reconfigurations = r.u16();
  m.attractors = r.u16();
  m.fingers_in_contact = r.u8();
  m.lift_height_m = r.f32();
  return validate(m);
}

template <typename T>
Reject read_into(std::span<const std::uint8_t> payload, Message& out) {
  T value{};
  const Reject r = read(payload, value);
  if (r == Reject::kNone) out = value;
  return r;
}

}  // namespace

MessageType type_of(const Message& m) {
  switch (m.index()) {
    case 0:
      return MessageType::kGraspCommand;
    case 1:
      return MessageType::kExploreCommand;
    case 2:
      return MessageType::kVisionMeasurement;
    case 3:
      return MessageType::kReset;
    case 4:
      return MessageType::kStatus;
    case 5:
      return MessageType::kTelemetry;
    case 6:
      return MessageType::kContactStream;
    case 7:
      return MessageType::kFaultReport;
    case 8:
      return MessageType::kExploreStatus;
    default:
      return MessageType::kHeartbeat;
  }
}

const char* to_string(Reject r) {
  switch (r) {
    case Reject::kNone:
      return "none";
    case Reject::kTooShort:
      return "too short";
    case Reject::kBadVersion:
      return "unsupported version";
    case Reject::kUnknownType:
      return "unknown message type";
    case Reject::kLengthMismatch:
      return "payload length disagrees with message size";
    case Reject::kBadCrc:
      return "CRC mismatch";
    case Reject::kBadPayloadSize:
      return "payload size wrong for the message type";
    case Reject::kCountTooLarge:
      return "element count over capacity";
    case Reject::kNotFinite:
      return "non-finite number";
    case Reject::kBadValue:
      return "value out of its domain";
    case Reject::kBadEnum:
      return "undefined enum value";
    case Reject::kBufferTooSmall:
      return "output buffer too small";
    case Reject::kBadMac:
      return "MAC mismatch (altered, forged or another key)";
  }
  return "unknown";
}

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(b) << 8));
    for (int i = 0; i < 8; ++i) {
      crc = (crc & 0x8000u) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::size_t encoded_size(const Message& m) {
  return kOverheadBytes + payload_size(m);
}

void seal(std::span<std::uint8_t> message, const LinkKey& key) {
  if (message.size() < kOverheadBytes) return;
  const std::size_t authenticated = message.size() - kMacBytes - kCrcBytes;
  const std::uint64_t tag = mac(key, message.first(authenticated));
  put_u32_le(&message[authenticated], static_cast<std::uint32_t>(tag & 0xFFFFFFFFu));
  put_u32_le(&message[authenticated + 4], static_cast<std::uint32_t>(tag >> 32));
  put_u16_le(&message[authenticated + kMacBytes], crc16_ccitt(message.first(authenticated + kMacBytes)));
}

EncodeResult encode(const Message& m, std::uint16_t sequence, const Freshness& freshness, const LinkKey& key,
                    std::span<std::uint8_t> out) {
  const Reject check = std::visit([](const auto& v) { return validate(v); }, m);
  if (check != Reject::kNone) return {check, 0};
  const std::size_t payload = payload_size(m);
  const std::size_t total = kOverheadBytes + payload;
  if (out.size() < total) return {Reject::kBufferTooSmall, 0};
  Writer w(out);
  w.u8(static_cast<std::uint8_t>(type_of(m)));
  w.u8(kHostLinkVersion);
  w.u16(sequence);
  w.u16(static_cast<std::uint16_t>(payload));
  std::visit([&w](const auto& v) { write(w, v); }, m);
  w.u32(freshness.session);
  w.u32(freshness.counter);
  const std::size_t authenticated = kHeaderBytes + payload + kFreshnessBytes;
  if (w.overflowed() || w.pos() != authenticated) return {Reject::kBufferTooSmall, 0};
  const std::uint64_t tag = mac(key, out.first(authenticated));
  w.u32(static_cast<std::uint32_t>(tag & 0xFFFFFFFFu));
  w.u32(static_cast<std::uint32_t>(tag >> 32));
  w.u16(crc16_ccitt(out.first(authenticated + kMacBytes)));
  return {Reject::kNone, total};
}

DecodeResult decode(std::span<const std::uint8_t> bytes, const LinkKey& key, Message& out) {
  DecodeResult res;
  if (bytes.size() < kOverheadBytes) {
    res.reject = Reject::kTooShort;
    return res;
  }
  res.header.type = static_cast<MessageType>(bytes[0]);
  res.header.version = bytes[1];
  res.header.sequence = get_u16_le(&bytes[2]);
  res.header.payload_bytes = get_u16_le(&bytes[4]);
  if (res.header.version != kHostLinkVersion) {
    res.reject = Reject::kBadVersion;
    return res;
  }
  if (static_cast<std::size_t>(res.header.payload_bytes) + kOverheadBytes != bytes.size()) {
    res.reject = Reject::kLengthMismatch;
    return res;
  }
  const std::size_t authenticated = kHeaderBytes + res.header.payload_bytes + kFreshnessBytes;
  const std::size_t body = authenticated + kMacBytes;
  if (crc16_ccitt(bytes.first(body)) != get_u16_le(&bytes[body])) {
    res.reject = Reject::kBadCrc;
    return res;
  }
  res.header.freshness.session = get_u32_le(&bytes[authenticated - kFreshnessBytes]);
  res.header.freshness.counter = get_u32_le(&bytes[authenticated - 4]);
  const std::uint64_t tag = static_cast<std::uint64_t>(get_u32_le(&bytes[authenticated])) |
                            (static_cast<std::uint64_t>(get_u32_le(&bytes[authenticated + 4])) << 32);
  // One 64-bit comparison: no byte-by-byte early exit that would time where a forged tag differs.
  if ((mac(key, bytes.first(authenticated)) ^ tag) != 0) {
    res.reject = Reject::kBadMac;
    return res;
  }
  const auto payload = bytes.subspan(kHeaderBytes, res.header.payload_bytes);
  switch (res.header.type) {
    case MessageType::kGraspCommand:
      res.reject = read_into<GraspCommand>(payload, out);
      break;
    case MessageType::kExploreCommand:
      res.reject = read_into<ExploreCommand>(payload, out);
      break;
    case MessageType::kVisionMeasurement:
      res.reject = read_into<VisionMeasurement>(payload, out);
      break;
    case MessageType::kReset:
      res.reject = read_into<ResetCommand>(payload, out);
      break;
    case MessageType::kHeartbeat:
      res.reject = read_into<Heartbeat>(payload, out);
      break;
    case MessageType::kStatus:
      res.reject = read_into<StatusReport>(payload, out);
      break;
    case MessageType::kTelemetry:
      res.reject = read_into<Telemetry>(payload, out);
      break;
    case MessageType::kContactStream:
      res.reject = read_into<ContactStream>(payload, out);
      break;
    case MessageType::kFaultReport:
      res.reject = read_into<FaultReport>(payload, out);
      break;
    case MessageType::kExploreStatus:
      res.reject = read_into<ExploreStatus>(payload, out);
      break;
    default:
      res.reject = Reject::kUnknownType;
      break;
  }
  return res;
}

Message to_message(const hal::HostCommand& c) {
  return std::visit([](const auto& v) { return Message{v}; }, c);
}
Message to_message(const hal::FirmwareReport& r) {
  return std::visit([](const auto& v) { return Message{v}; }, r);
}

bool to_command(const Message& m, hal::HostCommand& out) {
  if (const auto* g = std::get_if<GraspCommand>(&m))
    out = *g;
  else if (const auto* e = std::get_if<ExploreCommand>(&m))
    out = *e;
  else if (const auto* v = std::get_if<VisionMeasurement>(&m))
    out = *v;
  else if (const auto* z = std::get_if<ResetCommand>(&m))
    out = *z;
  else if (const auto* h = std::get_if<Heartbeat>(&m))
    out = *h;
  else
    return false;
  return true;
}

bool to_report(const Message& m, hal::FirmwareReport& out) {
  if (const auto* s = std::get_if<StatusReport>(&m))
    out = *s;
  else if (const auto* t = std::get_if<Telemetry>(&m))
    out = *t;
  else if (const auto* c = std::get_if<ContactStream>(&m))
    out = *c;
  else if (const auto* f = std::get_if<FaultReport>(&m))
    out = *f;
  else if (const auto* x = std::get_if<ExploreStatus>(&m))
    out = *x;
  else
    return false;
  return true;
}

}  // namespace gk::proto::host_link
