// libFuzzer target for the CANopen codecs (CiA 301 NMT/heartbeat/SYNC/EMCY/SDO, CiA 402 PDO1).
// Properties: decoders never crash on any well-formed frame; whatever decodes re-encodes to a frame
// that decodes to the same value (byte-identical where the wire form is canonical); statusword and
// controlword decodes are total and consistent with their canonical encodings.
#include <cstdint>

#include "hal/protocol/cia301.hpp"
#include "hal/protocol/cia402.hpp"
#include "tests/fuzz/fuzz_frame_reader.hpp"

namespace {

using gk::fuzz::require;
using gk::hal::CanFrame;
namespace co = gk::proto::canopen;
namespace ds = gk::proto::cia402;

void check(const CanFrame& f) {
  (void)co::classify_cob_id(f.id);
  if (const auto nmt = co::decode_nmt(f)) require(co::encode_nmt(nmt->command, nmt->node) == f);
  if (const auto hb = co::decode_heartbeat(f)) {
    const auto again = co::encode_heartbeat(hb->node, hb->state);
    require(again.has_value());
    if (!hb->toggle) require(*again == f);
  }
  if (const auto sync = co::decode_sync(f)) {
    require(sync->has_counter ? *co::encode_sync(sync->counter) == f : co::encode_sync() == f);
  }
  if (const auto emcy = co::decode_emcy(f)) require(*co::encode_emcy(emcy->node, *emcy) == f);
  if (const auto sdo = co::decode_sdo(f)) {
    const auto dir = co::sdo_direction(f);
    require(dir.has_value());
    const auto again = co::encode_sdo(sdo->node, *sdo, *dir);
    require(again.has_value() && again->id == f.id);
    const auto back = co::decode_sdo(*again);
    require(back.has_value());
    require(back->kind == sdo->kind && back->index == sdo->index && back->subindex == sdo->subindex &&
            back->size == sdo->size && back->data == sdo->data && back->node == sdo->node);
    if (sdo->size != 0) {
      const std::int32_t v = co::sdo_value_signed(sdo->data, sdo->size);
      (void)v;
    }
  }
  if (const auto r = ds::decode_rpdo1(f)) {
    const auto counts = ds::pdo1_position_counts(f);
    require(counts.has_value());
    require(*ds::rad_to_counts(r->target_position_rad) == *counts);
    require(*ds::encode_rpdo1(r->node, r->controlword, r->target_position_rad) == f);
    const ds::Command c = ds::decode_command(r->controlword);
    require(ds::decode_command(ds::controlword(c)) == c);
  }
  if (const auto t = ds::decode_tpdo1(f)) {
    require(*ds::encode_tpdo1_counts(t->node, t->statusword, *ds::pdo1_position_counts(f)) == f);
    const ds::State s = ds::decode_state(t->statusword);
    if (s != ds::State::kUnknown) require(ds::decode_state(ds::statusword_bits(s)) == s);
    require(ds::decode_status(t->statusword).state == s);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gk::fuzz::FrameReader reader(data, size);
  CanFrame f;
  for (int i = 0; i < 64 && reader.next(f); ++i) check(f);
  return 0;
}
