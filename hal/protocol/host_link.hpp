#pragma once
// Host-link message codec: the compact binary encoding of the messages in
// hal/api/devices/host_messages.hpp. Pure encode/decode, no I/O, no allocation; real-time safe.
//
// Transport: ISO-TP (hal/protocol/isotp.hpp) on the host bus, one message per ISO-TP PDU.
//   host -> firmware  CAN id 0x7E0 (kHostToFirmwareId)
//   firmware -> host  CAN id 0x7E8 (kFirmwareToHostId)
// The host bus carries nothing else, so the pair cannot collide with CANopen (0x7xx heartbeats live on
// the arm bus).
//
// Message layout (all little-endian):
//   offset 0  u8   type (MessageType; bit 7 set = firmware -> host)
//          1  u8   version (kHostLinkVersion)
//          2  u16  sequence number (sender-chosen, wraps; lets the receiver count gaps)
//          4  u16  payload length n
//          6  n    payload (per type, below)
//        6+n  u32  session: the firmware's boot session (host_link_auth.hpp)
//       10+n  u32  counter: the sender's message counter in that session
//       14+n  u64  MAC: SipHash-2-4 under the link key over bytes [0, 14+n)
//       22+n  u16  CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) over bytes [0, 22+n)
// The CRC tells transmission damage (kBadCrc) from a message altered or forged with a valid CRC
// (kBadMac). Freshness (session, counter) is the receiver's to judge: decode only authenticates.
// Payloads: f32 for geometry/forces, i64 ns for times, poses as position xyz + quaternion wxyz.
//   GraspCommand      85 B: id u32, pre_grasp pose, grasp pose, approach xyz, opening, force, lift, type u8
//   ExploreCommand       : id u32, mode u8, then by mode (ExploreMode):
//                   attractors 6+12k: count u8 (k <= 32), k x xyz
//                   start        45: box pose (centre, wxyz), size xyz (finite; sign checked by the firmware)
//                   execute      73: 4 x {target xyz, used u8 (0/1)}, approach xyz (unit), lift f32 in [0, 1]
//                   stop          5: nothing more
//   VisionMeasurement 68 B: capture i64, hand pose, target pose, quality
//   ResetCommand       4 B: token u32
//   Heartbeat          0 B: the host is alive (the firmware's host watchdog)
//   StatusReport      37 B: time i64, command_id u32, phase u8, outcome u8, active_faults u16,
//                            first_fault_code u16, reason u8, lift_height f32, session u32,
//                            host_counter u32, rejected bad_mac u16, stale_counter u16, wrong_session u16
//   Telemetry         64 B: time i64, 6 joints, gripper opening, gripper force, force xyz, torque xyz
//   ContactStream   1+37k: count u8 (k <= 16), k x {position xyz, normal xyz, force, fingertip u8, time i64}
//   FaultReport       14 B: code u16, device u8, detail u8, device_error u16, time i64
//   ExploreStatus     38 B: time i64, command_id u32, phase u8, outcome u8, reason u8, contacts u32,
//                            contacts_sent u32, contacts_dropped u32, small u16, large u16, attractors u16,
//                            fingers_in_contact u8 (bits 0..3), lift_height f32
// Decode rejects (never partially fills a message the caller acts on): short input, wrong version,
// unknown type, length disagreement, bad CRC, bad MAC, wrong payload size, count over capacity, non-finite
// numbers, non-unit quaternions/approach vectors, negative widths/forces, enums out of range.
// Encode applies the same value checks, so the firmware never sends what the host would reject.

#include <cstddef>
#include <cstdint>
#include <span>
#include <variant>

#include "hal/api/devices/host_messages.hpp"
#include "hal/base/status.hpp"
#include "hal/protocol/host_link_auth.hpp"

namespace gk::proto::host_link {

inline constexpr std::uint32_t kHostToFirmwareId = 0x7E0;
inline constexpr std::uint32_t kFirmwareToHostId = 0x7E8;
inline constexpr std::uint8_t kHostLinkVersion = 2;

enum class MessageType : std::uint8_t {
  kGraspCommand = 0x01,
  kExploreCommand = 0x02,
  kVisionMeasurement = 0x03,
  kReset = 0x04,
  kHeartbeat = 0x05,
  kStatus = 0x81,
  kTelemetry = 0x82,
  kContactStream = 0x83,
  kFaultReport = 0x84,
  kExploreStatus = 0x85,
};
constexpr bool is_firmware_to_host(MessageType t) {
  return (static_cast<std::uint8_t>(t) & 0x80) != 0;
}

inline constexpr std::size_t kHeaderBytes = 6;
inline constexpr std::size_t kFreshnessBytes = 8;  // session u32, counter u32
inline constexpr std::size_t kMacBytes = 8;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kOverheadBytes = kHeaderBytes + kFreshnessBytes + kMacBytes + kCrcBytes;  // 24
inline constexpr std::size_t kPoseBytes = 7 * 4;
inline constexpr std::size_t kContactBytes = 37;
inline constexpr std::size_t kMaxPayloadBytes = 1 + kContactBytes * hal::kMaxContactsPerBatch;  // 593
inline constexpr std::size_t kMaxMessageBytes = kOverheadBytes + kMaxPayloadBytes;              // 617

// Every message, either direction. Index order matches nothing on the wire; use type_of().
using Message = std::variant<hal::GraspCommand, hal::ExploreCommand, hal::VisionMeasurement,
                             hal::ResetCommand, hal::StatusReport, hal::Telemetry, hal::ContactStream,
                             hal::FaultReport, hal::ExploreStatus, hal::Heartbeat>;

MessageType type_of(const Message& m);

// Why a message was rejected. kNone on success.
enum class Reject : std::uint8_t {
  kNone = 0,
  kTooShort,  // fewer bytes than header + CRC
  kBadVersion,
  kUnknownType,
  kLengthMismatch,  // header payload length disagrees with the byte count
  kBadCrc,
  kBadPayloadSize,  // payload size wrong for the type (or for its count)
  kCountTooLarge,   // element count over the fixed capacity
  kNotFinite,       // NaN or infinity
  kBadValue,        // out of its domain: non-unit quaternion/approach, negative width/force, quality > 1
  kBadEnum,         // enum value not defined
  kBufferTooSmall,  // encode only: output span too short
  kBadMac,          // CRC good, MAC wrong: altered, forged, or another key
};
inline constexpr std::size_t kRejectCount = 13;
const char* to_string(Reject r);

struct Header {
  MessageType type = MessageType::kReset;
  std::uint8_t version = kHostLinkVersion;
  std::uint16_t sequence = 0;
  std::uint16_t payload_bytes = 0;
  Freshness freshness;  // as sent; authenticated when decode() succeeds
};

struct DecodeResult {
  Reject reject = Reject::kNone;
  Header header;
  constexpr bool ok() const { return reject == Reject::kNone; }
};

// Decodes and authenticates one complete message under `key`. On any reject `out` is left unchanged;
// header fields are filled as far as they were read.
DecodeResult decode(std::span<const std::uint8_t> bytes, const LinkKey& key, Message& out);

struct EncodeResult {
  Reject reject = Reject::kNone;
  std::size_t bytes = 0;  // bytes written on success
  constexpr bool ok() const { return reject == Reject::kNone; }
};

// Encodes `m` with `sequence` and `freshness`, authenticated under `key`, into `out`
// (kMaxMessageBytes always suffices).
EncodeResult encode(const Message& m, std::uint16_t sequence, const Freshness& freshness, const LinkKey& key,
                    std::span<std::uint8_t> out);

// Recomputes the MAC (under `key`) and the CRC of a complete message of at least kOverheadBytes, in
// place, from its length. For tests and fuzzing: reach the payload checks after changing bytes.
void seal(std::span<std::uint8_t> message, const LinkKey& key);

// Encoded size of `m` (valid or not).
std::size_t encoded_size(const Message& m);

// Conversions between the full variant and the per-direction variants of hal/api.
Message to_message(const hal::HostCommand& c);
Message to_message(const hal::FirmwareReport& r);
// False when `m` is a firmware -> host message.
bool to_command(const Message& m, hal::HostCommand& out);
// False when `m` is a host -> firmware message.
bool to_report(const Message& m, hal::FirmwareReport& out);

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor). check("123456789") = 0x29B1.
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

}  // namespace gk::proto::host_link
