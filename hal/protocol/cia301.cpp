#include "hal/protocol/cia301.hpp"

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::canopen {

CobIdInfo classify_cob_id(std::uint32_t id) {
  if (id > hal::kSffMask) return {};
  if (id == 0x000) return {CobKind::kNmt, 0};
  if (id == 0x080) return {CobKind::kSync, 0};
  if (id == 0x100) return {CobKind::kTime, 0};
  const auto node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) return {};
  switch (id & 0x780) {
    case 0x080:
      return {CobKind::kEmcy, node};
    case 0x180:
      return {CobKind::kTpdo1, node};
    case 0x200:
      return {CobKind::kRpdo1, node};
    case 0x280:
      return {CobKind::kTpdo2, node};
    case 0x300:
      return {CobKind::kRpdo2, node};
    case 0x380:
      return {CobKind::kTpdo3, node};
    case 0x400:
      return {CobKind::kRpdo3, node};
    case 0x480:
      return {CobKind::kTpdo4, node};
    case 0x500:
      return {CobKind::kRpdo4, node};
    case 0x580:
      return {CobKind::kSdoTx, node};
    case 0x600:
      return {CobKind::kSdoRx, node};
    case 0x700:
      return {CobKind::kNmtErrorControl, node};
    default:
      return {};
  }
}

// ---- NMT ----
hal::CanFrame encode_nmt(NmtCommand command, std::uint8_t node) {
  hal::CanFrame f = make_frame(0x000, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

Expected<NmtRequest> decode_nmt(const hal::CanFrame& frame) {
  if (frame.id != 0x000 || !is_data(frame, 2)) return Status::kMalformed;
  if (!is_valid_nmt_command(frame.data[0])) return Status::kMalformed;
  if (frame.data[1] > kMaxNode) return Status::kInvalid;
  return NmtRequest{static_cast<NmtCommand>(frame.data[0]), frame.data[1]};
}

// ---- Heartbeat ----
Expected<hal::CanFrame> encode_heartbeat(std::uint8_t node, NmtState state) {
  if (!is_valid_node(node)) return Status::kInvalid;
  hal::CanFrame f = make_frame(cob_id(Function::kNmtErrorControl, node), 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

Expected<Heartbeat> decode_heartbeat(const hal::CanFrame& frame) {
  const CobIdInfo info = classify_cob_id(frame.id);
  if (info.kind != CobKind::kNmtErrorControl || !is_data(frame, 1)) return Status::kMalformed;
  const std::uint8_t state = frame.data[0] & 0x7F;
  if (!is_valid_nmt_state(state)) return Status::kMalformed;
  return Heartbeat{info.node, static_cast<NmtState>(state), (frame.data[0] & 0x80) != 0};
}

// ---- SYNC ----
hal::CanFrame encode_sync() {
  return make_frame(0x080, 0);
}

Expected<hal::CanFrame> encode_sync(std::uint8_t counter) {
  if (counter < 1 || counter > kSyncCounterMax) return Status::kInvalid;
  hal::CanFrame f = make_frame(0x080, 1);
  f.data[0] = counter;
  return f;
}

Expected<Sync> decode_sync(const hal::CanFrame& frame) {
  if (frame.id != 0x080 || !is_data_between(frame, 0, 1)) return Status::kMalformed;
  if (frame.len == 0) return Sync{};
  if (frame.data[0] < 1 || frame.data[0] > kSyncCounterMax) return Status::kMalformed;
  return Sync{true, frame.data[0]};
}

// ---- EMCY ----
Expected<hal::CanFrame> encode_emcy(std::uint8_t node, const Emcy& emcy) {
  if (!is_valid_node(node)) return Status::kInvalid;
  hal::CanFrame f = make_frame(cob_id(Function::kEmcy, node), 8);
  put_u16_le(&f.data[0], emcy.error_code);
  f.data[2] = emcy.error_register;
  for (std::size_t i = 0; i < emcy.manufacturer.size(); ++i) f.data[3 + i] = emcy.manufacturer[i];
  return f;
}

Expected<Emcy> decode_emcy(const hal::CanFrame& frame) {
  const CobIdInfo info = classify_cob_id(frame.id);
  if (info.kind != CobKind::kEmcy || !is_data(frame, 8)) return Status::kMalformed;
  Emcy e;
  e.node = info.node;
  e.error_code = get_u16_le(&frame.data[0]);
  e.error_register = frame.data[2];
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) e.manufacturer[i] = frame.data[3 + i];
  return e;
}

// ---- SDO ----
const char* sdo_abort_name(std::uint32_t code) {
  switch (code) {
    case sdo_abort::kToggleBit:
      return "toggle bit not alternated";
    case sdo_abort::kTimeout:
      return "SDO protocol timed out";
    case sdo_abort::kInvalidCommand:
      return "command specifier not valid or unknown";
    case sdo_abort::kOutOfMemory:
      return "out of memory";
    case sdo_abort::kUnsupportedAccess:
      return "unsupported access to an object";
    case sdo_abort::kWriteOnly:
      return "attempt to read a write-only object";
    case sdo_abort::kReadOnly:
      return "attempt to write a read-only object";
    case sdo_abort::kNoObject:
      return "object does not exist in the object dictionary";
    case sdo_abort::kNotMappable:
      return "object cannot be mapped to the PDO";
    case sdo_abort::kPdoTooLong:
      return "number and length of mapped objects exceed PDO length";
    case sdo_abort::kParameterIncompatible:
      return "general parameter incompatibility";
    case sdo_abort::kInternalIncompatible:
      return "general internal incompatibility in the device";
    case sdo_abort::kHardwareError:
      return "access failed due to a hardware error";
    case sdo_abort::kLengthMismatch:
      return "data type does not match, length does not match";
    case sdo_abort::kLengthTooHigh:
      return "data type does not match, length too high";
    case sdo_abort::kLengthTooLow:
      return "data type does not match, length too low";
    case sdo_abort::kNoSubIndex:
      return "sub-index does not exist";
    case sdo_abort::kInvalidValue:
      return "invalid value for parameter";
    case sdo_abort::kValueTooHigh:
      return "value of parameter written too high";
    case sdo_abort::kValueTooLow:
      return "value of parameter written too low";
    case sdo_abort::kMaxBelowMin:
      return "maximum value is less than minimum value";
    case sdo_abort::kGeneral:
      return "general error";
    case sdo_abort::kCannotStore:
      return "data cannot be transferred or stored";
    case sdo_abort::kCannotStoreLocalControl:
      return "data cannot be stored because of local control";
    case sdo_abort::kCannotStoreDeviceState:
      return "data cannot be stored in the present device state";
    case sdo_abort::kNoObjectDictionary:
      return "no object dictionary present";
    default:
      return "unknown abort code";
  }
}

namespace {

constexpr std::uint32_t mask_for_size(std::uint8_t size) {
  return size >= 4 ? 0xFFFFFFFFu : ((1u << (8u * size)) - 1u);
}

// Expedited command byte with size indicated: base | (4 - size) << 2 | e | s.
constexpr std::uint8_t expedited_cs(std::uint8_t base, std::uint8_t size) {
  return static_cast<std::uint8_t>(base | ((4 - size) << 2) | 0x03);
}

}  // namespace

Expected<hal::CanFrame> encode_sdo(std::uint8_t node, const Sdo& sdo, SdoDirection abort_direction) {
  if (!is_valid_node(node)) return Status::kInvalid;
  SdoDirection dir = SdoDirection::kClientToServer;
  std::uint8_t cs = 0;
  std::uint32_t data = 0;
  switch (sdo.kind) {
    case SdoKind::kDownloadRequest:
      if (sdo.size < 1 || sdo.size > 4) return Status::kInvalid;
      cs = expedited_cs(0x20, sdo.size);
      data = sdo.data & mask_for_size(sdo.size);
      break;
    case SdoKind::kUploadRequest:
      cs = sdo_cs::kUploadRequest;
      break;
    case SdoKind::kDownloadResponse:
      dir = SdoDirection::kServerToClient;
      cs = sdo_cs::kDownloadResponse;
      break;
    case SdoKind::kUploadResponse:
      if (sdo.size < 1 || sdo.size > 4) return Status::kInvalid;
      dir = SdoDirection::kServerToClient;
      cs = expedited_cs(0x40, sdo.size);
      data = sdo.data & mask_for_size(sdo.size);
      break;
    case SdoKind::kAbort:
      dir = abort_direction;
      cs = sdo_cs::kAbort;
      data = sdo.data;
      break;
    default:
      return Status::kInvalid;
  }
  const Function fn = dir == SdoDirection::kClientToServer ? Function::kSdoRx : Function::kSdoTx;
  hal::CanFrame f = make_frame(cob_id(fn, node), 8);
  f.data[0] = cs;
  put_u16_le(&f.data[1], sdo.index);
  f.data[3] = sdo.subindex;
  put_u32_le(&f.data[4], data);
  return f;
}

Expected<SdoDirection> sdo_direction(const hal::CanFrame& frame) {
  const CobIdInfo info = classify_cob_id(frame.id);
  if (info.kind == CobKind::kSdoRx) return SdoDirection::kClientToServer;
  if (info.kind == CobKind::kSdoTx) return SdoDirection::kServerToClient;
  return Status::kMalformed;
}

Expected<Sdo> decode_sdo(const hal::CanFrame& frame) {
  const Expected<SdoDirection> dir = sdo_direction(frame);
  if (!dir || !is_data(frame, 8)) return Status::kMalformed;
  Sdo s;
  s.node = classify_cob_id(frame.id).node;
  s.index = get_u16_le(&frame.data[1]);
  s.subindex = frame.data[3];
  const std::uint8_t cs = frame.data[0];
  const std::uint32_t raw = get_u32_le(&frame.data[4]);
  const std::uint8_t specifier = cs >> 5;
  if (cs == sdo_cs::kAbort) {
    s.kind = SdoKind::kAbort;
    s.data = raw;
    return s;
  }
  const bool expedited = (cs & 0x02) != 0;
  const bool size_indicated = (cs & 0x01) != 0;
  const auto expedited_size = [&]() -> std::uint8_t {
    return size_indicated ? static_cast<std::uint8_t>(4 - ((cs >> 2) & 0x03)) : 4;
  };
  if (*dir == SdoDirection::kClientToServer) {
    if (specifier == 1) {                               // initiate download
      if ((cs & 0x10) != 0) return Status::kMalformed;  // reserved bit
      if (!expedited) return Status::kUnsupported;      // segmented
      s.kind = SdoKind::kDownloadRequest;
      s.size = expedited_size();
      s.data = raw & mask_for_size(s.size);
      return s;
    }
    if (specifier == 2) {  // initiate upload
      if ((cs & 0x1F) != 0) return Status::kMalformed;
      s.kind = SdoKind::kUploadRequest;
      return s;
    }
    if (specifier == 0 || specifier == 3 || specifier == 5 || specifier == 6) return Status::kUnsupported;
    return Status::kMalformed;
  }
  // Server -> client.
  if (specifier == 3) {  // initiate download response
    if ((cs & 0x1F) != 0) return Status::kMalformed;
    s.kind = SdoKind::kDownloadResponse;
    return s;
  }
  if (specifier == 2) {  // initiate upload response
    if ((cs & 0x10) != 0) return Status::kMalformed;
    if (!expedited) return Status::kUnsupported;
    s.kind = SdoKind::kUploadResponse;
    s.size = expedited_size();
    s.data = raw & mask_for_size(s.size);
    return s;
  }
  if (specifier == 0 || specifier == 1 || specifier == 5 || specifier == 6) return Status::kUnsupported;
  return Status::kMalformed;
}

}  // namespace gk::proto::canopen
