// libFuzzer target for the Allegro v4 codecs and the fingertip tactile extension.
// Properties: classify and every decoder accept any well-formed frame without crashing; what decodes
// re-encodes to the identical frame (positions and torques on raw counts, tactile frames whenever the
// location bytes are canonical), and decoded values respect their documented ranges.
#include <cmath>
#include <cstdint>

#include "hal/protocol/allegro.hpp"
#include "hal/protocol/tactile.hpp"
#include "tests/fuzz/fuzz_frame_reader.hpp"

namespace {

using gk::fuzz::require;
using gk::hal::CanFrame;
namespace al = gk::proto::allegro;
namespace tt = gk::proto::tactile;

void check(const CanFrame& f) {
  const al::Kind kind = al::classify(f);
  if (const auto p = al::decode_positions(f)) {
    require(kind == al::Kind::kPosition && p->finger < 4 && p->device < 4);
    require(*al::encode_positions(*p) == f);
    for (double r : p->rad) require(std::fabs(r) <= 32768 * al::kRadiansPerCount);
  }
  if (const auto t = al::decode_torques(f)) {
    require(kind == al::Kind::kSetTorque);
    const auto raw = al::decode_torque_pwm(f);
    require(*al::encode_torque_pwm(t->finger, *raw, t->device) == f);
    // Scale 1200 with the widest clamp (+-32767) reproduces every PWM but -32768.
    bool has_min = false;
    for (std::int16_t v : *raw) has_min = has_min || v == -32768;
    if (!has_min) require(*al::encode_torques(*t, {al::kTorqueScaleV4, 32767}) == f);
    for (double tau : t->torque) require(std::isfinite(tau));
    // Clamped encoding stays within the limit.
    const auto clamped = al::encode_torques(*t);
    const auto pwm = al::decode_torque_pwm(*clamped);
    for (std::int16_t v : *pwm) require(v >= -al::kPwmLimitV4 && v <= al::kPwmLimitV4);
  }
  if (const auto i = al::decode_info(f)) require(al::encode_info(*i, al::split_id(f.id).device) == f);
  if (const auto p = al::decode_set_period(f))
    require(al::encode_set_period(*p, al::split_id(f.id).device) == f);
  if (const auto s = al::decode_serial(f)) require(al::encode_serial(*s, al::split_id(f.id).device) == f);
  if (const auto t = al::decode_temperatures(f)) require(*al::encode_temperatures(*t) == f);
  if (const auto tip = tt::decode(f)) {
    require(kind == al::Kind::kTactile && tip->finger < 4);
    require(tip->normal_force_n >= 0.0 && tip->normal_force_n <= tt::kMaxForceN + 1e-9);
    const auto again = tt::encode(*tip);
    require(again.has_value());
    const auto back = tt::decode(*again);
    require(back.has_value());
    require(back->contact == tip->contact && back->saturated == tip->saturated && back->fault == tip->fault &&
            back->sequence == tip->sequence && back->normal_force_n == tip->normal_force_n);
    if (tip->contact) require(*again == f && back->u_m == tip->u_m && back->v_m == tip->v_m);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gk::fuzz::FrameReader reader(data, size);
  CanFrame f;
  for (int i = 0; i < 64 && reader.next(f); ++i) check(f);
  return 0;
}
