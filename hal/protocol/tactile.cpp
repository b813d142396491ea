#include "hal/protocol/tactile.hpp"

#include <cmath>

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::tactile {

// The tactile command range must stay clear of every Allegro v4 command.
static_assert(kCommandBase + 3 < allegro::cmd::kHandInfo && kCommandBase > allegro::cmd::kConfig);
static_assert(can_id(0) == 0x1C0 && can_id(3, 3) == 0x1CF);

Expected<hal::CanFrame> encode(const Tip& tip) {
  if (tip.finger >= allegro::kNumFingers || tip.device > allegro::kMaxDevice) return Status::kInvalid;
  if (!std::isfinite(tip.u_m) || !std::isfinite(tip.v_m) || !std::isfinite(tip.normal_force_n)) {
    return Status::kInvalid;
  }
  hal::CanFrame f = make_frame(can_id(tip.finger, tip.device), kFrameLen);
  bool saturated = tip.saturated;
  double force = tip.normal_force_n < 0.0 ? 0.0 : tip.normal_force_n;
  if (force > kMaxForceN) {
    force = kMaxForceN;
    saturated = true;
  }
  f.data[0] = static_cast<std::uint8_t>((tip.contact ? flag::kContact : 0) |
                                        (saturated ? flag::kSaturated : 0) | (tip.fault ? flag::kFault : 0));
  f.data[1] = tip.sequence;
  if (tip.contact) {
    put_i16_le(&f.data[2], saturate_round<std::int16_t>(tip.u_m / kLocationUnitM));
    put_i16_le(&f.data[4], saturate_round<std::int16_t>(tip.v_m / kLocationUnitM));
  }
  put_u16_le(&f.data[6], saturate_round<std::uint16_t>(force / kForceUnitN));
  return f;
}

Expected<Tip> decode(const hal::CanFrame& frame) {
  if (allegro::classify(frame) != allegro::Kind::kTactile || !is_data(frame, kFrameLen))
    return Status::kMalformed;
  const std::uint8_t flags = frame.data[0];
  if ((flags & flag::kReservedMask) != 0) return Status::kMalformed;
  const allegro::IdParts id = allegro::split_id(frame.id);
  Tip t;
  t.device = id.device;
  t.finger = static_cast<std::uint8_t>(id.command - kCommandBase);
  t.contact = (flags & flag::kContact) != 0;
  t.saturated = (flags & flag::kSaturated) != 0;
  t.fault = (flags & flag::kFault) != 0;
  t.sequence = frame.data[1];
  t.u_m = get_i16_le(&frame.data[2]) * kLocationUnitM;
  t.v_m = get_i16_le(&frame.data[4]) * kLocationUnitM;
  t.normal_force_n = get_u16_le(&frame.data[6]) * kForceUnitN;
  return t;
}

}  // namespace gk::proto::tactile
