#include "sim/devices/object_dictionary.hpp"

#include "hal/protocol/cia301.hpp"

namespace gk::sim {
namespace co = proto::canopen;

namespace {
std::uint32_t mask_for(std::uint8_t size) {
  return size >= 4 ? 0xFFFFFFFFu : ((1u << (8u * size)) - 1u);
}
}  // namespace

void ObjectDictionary::add(Def def) {
  Entry e;
  e.value = def.value & mask_for(def.size);
  e.def = std::move(def);
  entries_[key(e.def.index, e.def.sub)] = std::move(e);
}

bool ObjectDictionary::has_index(std::uint16_t index) const {
  const auto it = entries_.lower_bound(key(index, 0));
  return it != entries_.end() && (it->first >> 8) == index;
}

bool ObjectDictionary::has(std::uint16_t index, std::uint8_t sub) const {
  return entries_.count(key(index, sub)) != 0;
}

OdResult ObjectDictionary::read(std::uint16_t index, std::uint8_t sub) const {
  const auto it = entries_.find(key(index, sub));
  if (it == entries_.end()) {
    return {has_index(index) ? co::sdo_abort::kNoSubIndex : co::sdo_abort::kNoObject, 0, 0};
  }
  const Entry& e = it->second;
  if (e.def.access == OdAccess::kWriteOnly) return {co::sdo_abort::kWriteOnly, 0, 0};
  const std::uint32_t v = e.def.read ? e.def.read() : e.value;
  return {0, v & mask_for(e.def.size), e.def.size};
}

OdResult ObjectDictionary::write(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                 std::uint8_t size) {
  const auto it = entries_.find(key(index, sub));
  if (it == entries_.end()) {
    return {has_index(index) ? co::sdo_abort::kNoSubIndex : co::sdo_abort::kNoObject, 0, 0};
  }
  Entry& e = it->second;
  if (e.def.access == OdAccess::kConst || e.def.access == OdAccess::kReadOnly) {
    return {co::sdo_abort::kReadOnly, 0, 0};
  }
  if (size != 0 && size != e.def.size) return {co::sdo_abort::kLengthMismatch, 0, 0};
  const std::uint32_t v = value & mask_for(e.def.size);
  if (e.def.write) {
    const std::uint32_t abort = e.def.write(v);
    if (abort != 0) return {abort, 0, 0};
  }
  e.value = v;
  return {0, v, e.def.size};
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t sub) const {
  const auto it = entries_.find(key(index, sub));
  return it == entries_.end() ? 0 : it->second.value;
}

void ObjectDictionary::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  const auto it = entries_.find(key(index, sub));
  if (it != entries_.end()) it->second.value = value & mask_for(it->second.def.size);
}

void ObjectDictionary::reset(OdArea scope) {
  for (auto& [k, e] : entries_) {
    (void)k;
    if (scope == OdArea::kApplication || e.def.area == OdArea::kCommunication)
      e.value = e.def.value & mask_for(e.def.size);
  }
}

Expected<hal::CanFrame> serve_sdo(ObjectDictionary& od, std::uint8_t node, const hal::CanFrame& request) {
  if (request.extended || request.rtr || request.error || request.fd ||
      request.id != co::cob_id(co::Function::kSdoRx, node)) {
    return Status::kMalformed;
  }
  if (request.len < 8) return Status::kMalformed;  // CiA 301: SDO frames are 8 bytes; no answer
  const std::uint16_t index = static_cast<std::uint16_t>(request.data[1] | (request.data[2] << 8));
  const std::uint8_t sub = request.data[3];
  const auto abort = [&](std::uint32_t code) {
    return co::sdo_abort_frame(node, index, sub, code, co::SdoDirection::kServerToClient);
  };
  const Expected<co::Sdo> sdo = co::decode_sdo(request);
  if (!sdo) return abort(co::sdo_abort::kInvalidCommand);
  switch (sdo->kind) {
    case co::SdoKind::kAbort:
      return Status::kEmpty;  // nothing in progress to abort (expedited only)
    case co::SdoKind::kUploadRequest: {
      const OdResult r = od.read(index, sub);
      if (!r.ok()) return abort(r.abort);
      return co::sdo_upload_response(node, index, sub, r.value, r.size);
    }
    case co::SdoKind::kDownloadRequest: {
      const bool size_indicated = (request.data[0] & 0x01) != 0;
      const OdResult r = od.write(index, sub, sdo->data, size_indicated ? sdo->size : 0);
      if (!r.ok()) return abort(r.abort);
      return co::sdo_download_response(node, index, sub);
    }
    default:
      return abort(co::sdo_abort::kInvalidCommand);
  }
}

}  // namespace gk::sim
