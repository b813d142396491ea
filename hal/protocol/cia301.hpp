#pragma once
// CANopen CiA 301 communication objects: COB-IDs, NMT, SYNC, heartbeat/boot-up, EMCY and
// expedited SDO. Pure encode/decode, no I/O, no clocks, no allocation; callable from any rate.
// Wire facts: docs/can-protocol.md (arm bus); the standard is CiA 301 (docs/references.md).
// All multi-byte CANopen values are little-endian.

#include <array>
#include <cstdint>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"

namespace gk::proto::canopen {

inline constexpr std::uint8_t kMinNode = 1;
inline constexpr std::uint8_t kMaxNode = 127;
constexpr bool is_valid_node(std::uint8_t node) {
  return node >= kMinNode && node <= kMaxNode;
}

// Function codes of the pre-defined connection set (COB-ID = function + node id).
enum class Function : std::uint16_t {
  kNmt = 0x000,
  kSync = 0x080,  // node 0 only; 0x081..0x0FF is EMCY
  kEmcy = 0x080,
  kTime = 0x100,
  kTpdo1 = 0x180,
  kRpdo1 = 0x200,
  kTpdo2 = 0x280,
  kRpdo2 = 0x300,
  kTpdo3 = 0x380,
  kRpdo3 = 0x400,
  kTpdo4 = 0x480,
  kRpdo4 = 0x500,
  kSdoTx = 0x580,            // server (device) -> client (master)
  kSdoRx = 0x600,            // client (master) -> server (device)
  kNmtErrorControl = 0x700,  // heartbeat, boot-up, node guarding
};

constexpr std::uint32_t cob_id(Function f, std::uint8_t node) {
  return static_cast<std::uint32_t>(f) + node;
}

// What a standard 11-bit identifier means in the pre-defined connection set.
enum class CobKind : std::uint8_t {
  kNmt,
  kSync,
  kEmcy,
  kTime,
  kTpdo1,
  kRpdo1,
  kTpdo2,
  kRpdo2,
  kTpdo3,
  kRpdo3,
  kTpdo4,
  kRpdo4,
  kSdoTx,
  kSdoRx,
  kNmtErrorControl,
  kUnknown,
};
struct CobIdInfo {
  CobKind kind = CobKind::kUnknown;
  std::uint8_t node = 0;  // 0 for NMT, SYNC, TIME
};
CobIdInfo classify_cob_id(std::uint32_t id);

// ---- NMT (COB-ID 0x000, DLC 2: [command, node], node 0 = all nodes) ----
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
constexpr bool is_valid_nmt_command(std::uint8_t v) {
  return v == 0x01 || v == 0x02 || v == 0x80 || v == 0x81 || v == 0x82;
}
struct NmtRequest {
  NmtCommand command = NmtCommand::kStart;
  std::uint8_t node = 0;  // 0 = broadcast
};
hal::CanFrame encode_nmt(NmtCommand command, std::uint8_t node);
// kMalformed on wrong id/length/command, kInvalid on node > 127.
Expected<NmtRequest> decode_nmt(const hal::CanFrame& frame);

// NMT state as carried in the heartbeat byte (bit 7 is the node-guarding toggle, 0 for heartbeat).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
constexpr bool is_valid_nmt_state(std::uint8_t v) {
  return v == 0x00 || v == 0x04 || v == 0x05 || v == 0x7F;
}
constexpr const char* to_string(NmtState s) {
  switch (s) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
  }
  return "unknown";
}

// ---- Heartbeat / boot-up (COB-ID 0x700 + node, DLC 1) ----
struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state = NmtState::kBootUp;
  bool toggle = false;  // node-guarding toggle bit (always false in a heartbeat)
};
// kInvalid on a node outside 1..127.
Expected<hal::CanFrame> encode_heartbeat(std::uint8_t node, NmtState state);
Expected<Heartbeat> decode_heartbeat(const hal::CanFrame& frame);

// ---- SYNC (COB-ID 0x080, DLC 0, or DLC 1 with a counter 1..240 when 0x1019 > 0) ----
inline constexpr std::uint8_t kSyncCounterMax = 240;
hal::CanFrame encode_sync();
// counter must be 1..240 (kInvalid otherwise).
Expected<hal::CanFrame> encode_sync(std::uint8_t counter);
struct Sync {
  bool has_counter = false;
  std::uint8_t counter = 0;
};
Expected<Sync> decode_sync(const hal::CanFrame& frame);

// ---- EMCY (COB-ID 0x080 + node, DLC 8) ----
// Error codes (CiA 301 table 21, CiA 402 additions). The high byte names the class.
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;  // "error reset": sent when the last error clears
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kCurrent = 0x2000;
inline constexpr std::uint16_t kContinuousOverCurrent = 0x2310;
inline constexpr std::uint16_t kVoltage = 0x3000;
inline constexpr std::uint16_t kDcLinkOverVoltage = 0x3210;
inline constexpr std::uint16_t kDcLinkUnderVoltage = 0x3220;
inline constexpr std::uint16_t kTemperature = 0x4000;
inline constexpr std::uint16_t kExcessTemperatureDevice = 0x4210;
inline constexpr std::uint16_t kDeviceHardware = 0x5000;
inline constexpr std::uint16_t kDeviceSoftware = 0x6000;
inline constexpr std::uint16_t kAdditionalModules = 0x7000;
inline constexpr std::uint16_t kSensor = 0x7300;
inline constexpr std::uint16_t kCommunication = 0x8100;
inline constexpr std::uint16_t kCanOverrun = 0x8110;
inline constexpr std::uint16_t kCanErrorPassive = 0x8120;
inline constexpr std::uint16_t kHeartbeatError = 0x8130;  // life guard or heartbeat consumer timeout
inline constexpr std::uint16_t kRecoveredFromBusOff = 0x8140;
inline constexpr std::uint16_t kPdoLengthError = 0x8210;
inline constexpr std::uint16_t kFollowingError = 0x8611;  // CiA 402
inline constexpr std::uint16_t kExternal = 0x9000;
inline constexpr std::uint16_t kDeviceSpecific = 0xFF00;
}  // namespace emcy_code

// Error register bits (object 0x1001, EMCY byte 2).
namespace error_register {
inline constexpr std::uint8_t kGeneric = 0x01;
inline constexpr std::uint8_t kCurrent = 0x02;
inline constexpr std::uint8_t kVoltage = 0x04;
inline constexpr std::uint8_t kTemperature = 0x08;
inline constexpr std::uint8_t kCommunication = 0x10;
inline constexpr std::uint8_t kDeviceProfile = 0x20;
inline constexpr std::uint8_t kManufacturer = 0x80;
}  // namespace error_register

struct Emcy {
  std::uint8_t node = 0;                       // filled by decode; ignored by encode
  std::uint16_t error_code = 0;                // bytes 0..1 LE
  std::uint8_t error_register = 0;             // byte 2 (object 0x1001)
  std::array<std::uint8_t, 5> manufacturer{};  // bytes 3..7
};
Expected<hal::CanFrame> encode_emcy(std::uint8_t node, const Emcy& emcy);
Expected<Emcy> decode_emcy(const hal::CanFrame& frame);

// ---- Expedited SDO (client request 0x600 + node, server response 0x580 + node, DLC 8) ----
// Byte 0 is the command specifier, bytes 1..2 the index (LE), byte 3 the sub-index, bytes 4..7 data.
namespace sdo_cs {
inline constexpr std::uint8_t kDownload4 = 0x23;  // initiate download, expedited, 4 bytes
inline constexpr std::uint8_t kDownload3 = 0x27;
inline constexpr std::uint8_t kDownload2 = 0x2B;
inline constexpr std::uint8_t kDownload1 = 0x2F;
inline constexpr std::uint8_t kDownloadResponse = 0x60;
inline constexpr std::uint8_t kUploadRequest = 0x40;
inline constexpr std::uint8_t kUpload4 = 0x43;  // initiate upload response, expedited, 4 bytes
inline constexpr std::uint8_t kUpload3 = 0x47;
inline constexpr std::uint8_t kUpload2 = 0x4B;
inline constexpr std::uint8_t kUpload1 = 0x4F;
inline constexpr std::uint8_t kAbort = 0x80;
}  // namespace sdo_cs

// SDO abort codes (CiA 301 table 22).
namespace sdo_abort {
inline constexpr std::uint32_t kToggleBit = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kInvalidCommand = 0x05040001;
inline constexpr std::uint32_t kOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;  // attempt to read a write-only object
inline constexpr std::uint32_t kReadOnly = 0x06010002;   // attempt to write a read-only object
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kParameterIncompatible = 0x06040043;
inline constexpr std::uint32_t kInternalIncompatible = 0x06040047;
inline constexpr std::uint32_t kHardwareError = 0x06060000;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kLengthTooHigh = 0x06070012;
inline constexpr std::uint32_t kLengthTooLow = 0x06070013;
inline constexpr std::uint32_t kNoSubIndex = 0x06090011;
inline constexpr std::uint32_t kInvalidValue = 0x06090030;
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kValueTooLow = 0x06090032;
inline constexpr std::uint32_t kMaxBelowMin = 0x06090036;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kCannotStore = 0x08000020;
inline constexpr std::uint32_t kCannotStoreLocalControl = 0x08000021;
inline constexpr std::uint32_t kCannotStoreDeviceState = 0x08000022;
inline constexpr std::uint32_t kNoObjectDictionary = 0x08000023;
}  // namespace sdo_abort
// Short description of an abort code ("unknown abort code" when not in the table).
const char* sdo_abort_name(std::uint32_t code);

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   // client writes `size` bytes of `data`
  kDownloadResponse,  // server confirms the write
  kUploadRequest,     // client reads
  kUploadResponse,    // server returns `size` bytes of `data`
  kAbort,             // either side; `data` is the abort code
};
enum class SdoDirection : std::uint8_t {
  kClientToServer,  // COB-ID 0x600 + node
  kServerToClient,  // COB-ID 0x580 + node
};
struct Sdo {
  SdoKind kind = SdoKind::kUploadRequest;
  std::uint8_t node = 0;  // filled by decode
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size = 0;   // 1..4 for download request / upload response, 0 otherwise
  std::uint32_t data = 0;  // value (LE, upper bytes zero) or abort code
};

// Builders (all DLC 8, unused bytes zero). kInvalid on a bad node or size.
Expected<hal::CanFrame> encode_sdo(std::uint8_t node, const Sdo& sdo,
                                   SdoDirection abort_direction = SdoDirection::kServerToClient);
inline Expected<hal::CanFrame> sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                            std::uint32_t value, std::uint8_t size) {
  return encode_sdo(node, Sdo{SdoKind::kDownloadRequest, node, index, sub, size, value});
}
inline Expected<hal::CanFrame> sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) {
  return encode_sdo(node, Sdo{SdoKind::kUploadRequest, node, index, sub, 0, 0});
}
inline Expected<hal::CanFrame> sdo_download_response(std::uint8_t node, std::uint16_t index,
                                                     std::uint8_t sub) {
  return encode_sdo(node, Sdo{SdoKind::kDownloadResponse, node, index, sub, 0, 0});
}
inline Expected<hal::CanFrame> sdo_upload_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                                   std::uint32_t value, std::uint8_t size) {
  return encode_sdo(node, Sdo{SdoKind::kUploadResponse, node, index, sub, size, value});
}
inline Expected<hal::CanFrame> sdo_abort_frame(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                               std::uint32_t code, SdoDirection direction) {
  return encode_sdo(node, Sdo{SdoKind::kAbort, node, index, sub, 0, code}, direction);
}

// Decodes an expedited SDO frame on 0x580+n or 0x600+n. Segmented/block transfers give kUnsupported;
// unknown command specifiers and short frames give kMalformed. An expedited transfer without size
// indication (e=1, s=0) decodes as 4 bytes.
Expected<Sdo> decode_sdo(const hal::CanFrame& frame);
// The direction a decoded SDO frame travelled (by COB-ID); kMalformed if not an SDO id.
Expected<SdoDirection> sdo_direction(const hal::CanFrame& frame);

// Signed views of an SDO value of `size` bytes (sign-extended).
constexpr std::int32_t sdo_value_signed(std::uint32_t data, std::uint8_t size) {
  if (size == 0 || size >= 4) return static_cast<std::int32_t>(data);
  const unsigned bits = 8u * size;
  const std::uint32_t sign = 1u << (bits - 1);
  const std::uint32_t masked = data & ((1u << bits) - 1u);
  return static_cast<std::int32_t>((masked ^ sign) - sign);
}

// ---- Communication objects of the object dictionary ----
namespace object {
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kCobIdSync = 0x1005;
inline constexpr std::uint16_t kCommunicationCyclePeriod = 0x1006;  // us
inline constexpr std::uint16_t kCobIdEmcy = 0x1014;
inline constexpr std::uint16_t kConsumerHeartbeatTime = 0x1016;  // sub n: node << 16 | ms
inline constexpr std::uint16_t kProducerHeartbeatTime = 0x1017;  // u16 ms, 0 = off
inline constexpr std::uint16_t kIdentity = 0x1018;
inline constexpr std::uint16_t kSyncCounterOverflow = 0x1019;
inline constexpr std::uint16_t kRpdoCommunication = 0x1400;  // + pdo number - 1
inline constexpr std::uint16_t kRpdoMapping = 0x1600;
inline constexpr std::uint16_t kTpdoCommunication = 0x1800;
inline constexpr std::uint16_t kTpdoMapping = 0x1A00;
}  // namespace object

// PDO communication parameter values.
inline constexpr std::uint32_t kPdoCobIdInvalid = 0x80000000;  // sub 1 bit 31: PDO disabled
inline constexpr std::uint8_t kTransmissionSyncCyclic = 1;     // sub 2: every SYNC
inline constexpr std::uint8_t kTransmissionEventManufacturer = 0xFE;
inline constexpr std::uint8_t kTransmissionEventProfile = 0xFF;

// PDO mapping entry (index << 16 | sub << 8 | bit length).
struct PdoMapEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t bits = 0;
};
constexpr std::uint32_t pdo_map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
constexpr PdoMapEntry decode_pdo_map_entry(std::uint32_t v) {
  return PdoMapEntry{static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>((v >> 8) & 0xFF),
                     static_cast<std::uint8_t>(v & 0xFF)};
}

// Consumer heartbeat entry of 0x1016 (node << 16 | time ms), e.g. 0x7F0064 = node 127, 100 ms.
struct ConsumerHeartbeat {
  std::uint8_t node = 0;
  std::uint16_t time_ms = 0;
};
constexpr std::uint32_t consumer_heartbeat_entry(std::uint8_t node, std::uint16_t time_ms) {
  return (static_cast<std::uint32_t>(node) << 16) | time_ms;
}
constexpr ConsumerHeartbeat decode_consumer_heartbeat_entry(std::uint32_t v) {
  return ConsumerHeartbeat{static_cast<std::uint8_t>((v >> 16) & 0xFF),
                           static_cast<std::uint16_t>(v & 0xFFFF)};
}

}  // namespace gk::proto::canopen
