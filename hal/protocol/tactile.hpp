#pragma once
// gripkit fingertip tactile extension of the Allegro v4 hand bus (not part of Wonik's protocol).
// One 8-byte frame per fingertip per period (sent with the position frames, 333 Hz by default):
//   id = (0x70 + finger) << 2 | device      -> 0x1C0, 0x1C4, 0x1C8, 0x1CC for device 0
//   byte 0    flags: bit0 contact, bit1 force saturated, bit2 sensor fault (bits 3..7 reserved, 0)
//   byte 1    sequence u8, +1 per frame of this fingertip (wraps), for staleness/loss detection
//   bytes 2-3 contact location u, int16 LE, 0.1 mm
//   bytes 4-5 contact location v, int16 LE, 0.1 mm
//   bytes 6-7 normal force, u16 LE, mN (0 .. 65.535 N)
// Pad coordinates: surface (arc-length) coordinates on the fingertip pad, origin at the pad centre,
// u along the finger's distal axis (positive towards the tip), v lateral so that (u, v, outward
// normal) is right-handed. Location is meaningful only with the contact flag; otherwise it is 0.
// The API is in metres and newtons. Pure, allocation-free, no clocks.

#include <cstdint>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"
#include "hal/protocol/allegro.hpp"

namespace gk::proto::tactile {

inline constexpr std::uint8_t kCommandBase = allegro::cmd::kTactile1;  // 0x70..0x73
inline constexpr std::uint8_t kFrameLen = 8;
inline constexpr double kLocationUnitM = 1e-4;  // 0.1 mm per count
inline constexpr double kForceUnitN = 1e-3;     // 1 mN per count
inline constexpr double kMaxForceN = 65.535;

namespace flag {
inline constexpr std::uint8_t kContact = 0x01;
inline constexpr std::uint8_t kSaturated = 0x02;
inline constexpr std::uint8_t kFault = 0x04;
inline constexpr std::uint8_t kReservedMask = 0xF8;
}  // namespace flag

constexpr std::uint32_t can_id(std::uint8_t finger, std::uint8_t device = 0) {
  return allegro::can_id(static_cast<std::uint8_t>(kCommandBase + finger), device);
}

struct Tip {
  std::uint8_t device = 0;
  std::uint8_t finger = 0;  // 0..3
  bool contact = false;
  bool saturated = false;  // force at or beyond the sensor's range (encode also sets it on clamping)
  bool fault = false;      // sensor reports itself unusable
  std::uint8_t sequence = 0;
  double u_m = 0.0;  // location on the pad (m), valid when contact
  double v_m = 0.0;
  double normal_force_n = 0.0;  // >= 0
};

// kInvalid for finger/device out of range or a non-finite value. Location saturates at +-3.2767 m,
// force at [0, 65.535] N (clamping above the range sets the saturated flag). Without contact the
// location bytes are written as 0.
Expected<hal::CanFrame> encode(const Tip& tip);
// kMalformed unless an 8-byte data frame on 0x70..0x73 with reserved flag bits clear.
Expected<Tip> decode(const hal::CanFrame& frame);

}  // namespace gk::proto::tactile
