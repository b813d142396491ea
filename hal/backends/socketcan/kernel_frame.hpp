#pragma once
// Pure conversions between gripkit's CanFrame/CanFilter and the kernel's SocketCAN structures, and the
// decoding of SocketCAN error frames. No socket needed; unit-tested everywhere.
// This folder is the only gripkit code that includes <linux/can.h>.
//
// Real-time safe: no allocation, no OS calls.

#include <linux/can.h>
#include <linux/can/error.h>

#include <cstddef>
#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"

namespace gk::hal::socketcan {

// CanFrame -> kernel frame. Classic frames fill the first CAN_MTU (16) bytes of `out` (a struct can_frame
// has the layout of the first 16 bytes of canfd_frame); FD frames all CANFD_MTU (72) bytes with
// CANFD_FDF, and CANFD_BRS / CANFD_ESI as set. Returns the number of bytes to write(), or 0 (and writes
// nothing) when the frame is not well formed or is an error frame (those cannot be sent).
std::size_t to_kernel(const CanFrame& frame, canfd_frame& out);

// Kernel frame (`nbytes` as read(): CAN_MTU or CANFD_MTU) -> CanFrame. Error frames (CAN_ERR_FLAG) become
// frame.error with frame.id = the CAN_ERR class bits and the 8 data bytes. timestamp_ns is left 0.
// Returns kMalformed for any other size or a length the frame kind cannot have.
Status from_kernel(const canfd_frame& in, std::size_t nbytes, CanFrame& out);

// What an error frame says (kernel Documentation/networking/can.rst, linux/can/error.h).
struct ErrorFrameInfo {
  std::uint32_t classes = 0;  // CAN_ERR_* class bits
  bool has_state = false;     // the frame tells the controller's fault-confinement state
  BusErrorState state = BusErrorState::kErrorActive;
  bool has_counters = false;  // CAN_ERR_CNT: data[6] = TEC, data[7] = REC
  std::uint8_t tec = 0;
  std::uint8_t rec = 0;
  std::uint8_t controller = 0;         // data[1] (CAN_ERR_CRTL_*)
  std::uint8_t protocol_type = 0;      // data[2] (CAN_ERR_PROT_*)
  std::uint8_t protocol_location = 0;  // data[3]
};

// Decodes an error frame (frame.error must be set; returns kInvalid otherwise).
// State, strongest evidence first: BUSOFF -> bus-off; CRTL RX/TX passive -> error-passive;
// CRTL RX/TX warning -> error-warning; CRTL ACTIVE or RESTARTED -> error-active; otherwise, with
// CAN_ERR_CNT, the state the counters imply (warning 96, passive 128); otherwise no state.
Status decode_error_frame(const CanFrame& frame, ErrorFrameInfo& out);

// CanFilter -> struct can_filter with the kernel's matching rule
//   ((rx_can_id & can_mask) == (can_id & can_mask)) xor (can_id & CAN_INV_FILTER)
// where rx_can_id carries CAN_EFF_FLAG / CAN_RTR_FLAG. match_extended puts CAN_EFF_FLAG into the mask;
// identifier bits above 29 are ignored.
can_filter to_kernel(const CanFilter& filter);

// Mask of error classes the bus subscribes to with CAN_RAW_ERR_FILTER (everything but BUSERROR, which
// may flood: one per bit error).
inline constexpr can_err_mask_t kDefaultErrorMask =
    CAN_ERR_MASK & ~static_cast<can_err_mask_t>(CAN_ERR_BUSERROR);

}  // namespace gk::hal::socketcan
