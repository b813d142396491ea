// CanFrame <-> struct canfd_frame, error-frame decoding, filter mapping.
#include "hal/backends/socketcan/kernel_frame.hpp"

#include <cstring>

namespace gk::hal::socketcan {

std::size_t to_kernel(const CanFrame& f, canfd_frame& out) {
  if (!is_well_formed(f) || f.error) return 0;
  canfd_frame k;
  std::memset(&k, 0, sizeof k);
  k.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.fd) {
    k.len = f.len;
    k.flags = static_cast<__u8>(CANFD_FDF | (f.brs ? CANFD_BRS : 0) | (f.esi ? CANFD_ESI : 0));
    std::memcpy(k.data, f.data.data(), f.len);
    out = k;
    return CANFD_MTU;
  }
  if (f.rtr) k.can_id |= CAN_RTR_FLAG;
  k.len = f.len;  // can_frame.len (can_dlc in older kernel headers); for RTR the requested length
  if (!f.rtr) std::memcpy(k.data, f.data.data(), f.len);
  out = k;
  return CAN_MTU;
}

Status from_kernel(const canfd_frame& in, std::size_t nbytes, CanFrame& out) {
  if (nbytes != CAN_MTU && nbytes != CANFD_MTU) return Status::kMalformed;
  CanFrame f;
  const bool fd = nbytes == CANFD_MTU;
  if ((in.can_id & CAN_ERR_FLAG) != 0) {
    if (fd || in.len > CAN_ERR_DLC) return Status::kMalformed;
    f.error = true;
    f.id = in.can_id & CAN_ERR_MASK;
    f.len = CAN_ERR_DLC;
    std::memcpy(f.data.data(), in.data, CAN_ERR_DLC);
    out = f;
    return Status::kOk;
  }
  f.extended = (in.can_id & CAN_EFF_FLAG) != 0;
  f.id = in.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.len = in.len;
  if (fd) {
    if (!is_valid_fd_len(in.len)) return Status::kMalformed;
    f.fd = true;
    f.brs = (in.flags & CANFD_BRS) != 0;
    f.esi = (in.flags & CANFD_ESI) != 0;
    std::memcpy(f.data.data(), in.data, in.len);
  } else {
    if (in.len > CAN_MAX_DLEN) return Status::kMalformed;
    f.rtr = (in.can_id & CAN_RTR_FLAG) != 0;
    if (!f.rtr) std::memcpy(f.data.data(), in.data, in.len);
  }
  out = f;
  return Status::kOk;
}

Status decode_error_frame(const CanFrame& f, ErrorFrameInfo& out) {
  if (!f.error) return Status::kInvalid;
  ErrorFrameInfo e;
  e.classes = f.id;
  e.controller = f.data[1];
  e.protocol_type = f.data[2];
  e.protocol_location = f.data[3];
  if ((e.classes & CAN_ERR_CNT) != 0) {
    e.has_counters = true;
    e.tec = f.data[6];
    e.rec = f.data[7];
  }
  const bool crtl = (e.classes & CAN_ERR_CRTL) != 0;
  if ((e.classes & CAN_ERR_BUSOFF) != 0) {
    e.has_state = true;
    e.state = BusErrorState::kBusOff;
  } else if (crtl && (e.controller & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
    e.has_state = true;
    e.state = BusErrorState::kErrorPassive;
  } else if (crtl && (e.controller & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
    e.has_state = true;
    e.state = BusErrorState::kErrorWarning;
  } else if ((crtl && (e.controller & CAN_ERR_CRTL_ACTIVE) != 0) || (e.classes & CAN_ERR_RESTARTED) != 0) {
    e.has_state = true;
    e.state = BusErrorState::kErrorActive;
  } else if (e.has_counters) {
    e.has_state = true;
    e.state = error_state_from_counters(e.tec, e.rec);
  }
  out = e;
  return Status::kOk;
}

can_filter to_kernel(const CanFilter& flt) {
  can_filter k{};
  k.can_id = flt.id & CAN_EFF_MASK;
  k.can_mask = flt.mask & CAN_EFF_MASK;
  if (flt.match_extended) {
    k.can_mask |= CAN_EFF_FLAG;
    if (flt.extended) k.can_id |= CAN_EFF_FLAG;
  }
  if (flt.invert) k.can_id |= CAN_INV_FILTER;
  return k;
}

}  // namespace gk::hal::socketcan
