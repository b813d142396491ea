// libFuzzer target for the Schunk Motion Protocol codecs.
// Properties: decode_request/decode_reply never crash; a decoded message with finite values
// re-encodes to a frame that decodes to the same message, byte-identical in its D-Len + 1 bytes.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "hal/protocol/smp.hpp"
#include "tests/fuzz/fuzz_frame_reader.hpp"

namespace {

using gk::fuzz::require;
using gk::hal::CanFrame;
namespace smp = gk::proto::smp;

// Same D-Len + 1 leading bytes (the codec tolerates trailing padding on input).
bool same_prefix(const CanFrame& encoded, const CanFrame& input) {
  return encoded.id == input.id && encoded.len <= input.len &&
         std::memcmp(encoded.data.data(), input.data.data(), encoded.len) == 0;
}

bool sane(double v) {
  return std::isfinite(v) && std::fabs(v) < 1e30;
}

void check(const CanFrame& f) {
  if (const auto r = smp::decode_request(f)) {
    const auto again = smp::encode_request(r->module, *r);
    if (sane(r->value) && !(r->command == smp::cmd::kGetState && r->value < 0.0)) {
      require(again.has_value() && same_prefix(*again, f));
      const auto back = smp::decode_request(*again);
      require(back.has_value() && back->command == r->command && back->value == r->value &&
              back->mode == r->mode);
    }
  }
  if (const auto r = smp::decode_reply(f)) {
    const auto again = smp::encode_reply(r->module, *r);
    if (sane(r->value)) {
      require(again.has_value());
      const auto back = smp::decode_reply(*again);
      require(back.has_value() && back->kind == r->kind && back->value == r->value &&
              back->state == r->state && back->error == r->error && back->module == r->module);
      // Canonical form except the error impulse, which is always emitted on 0x300|id.
      if (r->kind != smp::ReplyKind::kError) require(same_prefix(*again, f));
    }
    (void)smp::error_name(r->error);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gk::fuzz::FrameReader reader(data, size);
  CanFrame f;
  for (int i = 0; i < 64 && reader.next(f); ++i) check(f);
  return 0;
}
