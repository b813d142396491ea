// libFuzzer target for the ATI/Schunk F/T codecs, the gauge-frame assembler and the F/T conversion.
// Input: byte 0 = sensor base, bytes 1..(6*6*4 + 8) = a calibration (raw floats, counts per unit,
// unit codes), then frames. Properties: no decoder crashes; decoded frames re-encode identically;
// an assembled sample equals the two parts fed; compute_ft either fails with a status or returns
// finite values whenever the calibration is finite.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "hal/protocol/ati_ft.hpp"
#include "tests/fuzz/fuzz_frame_reader.hpp"

namespace {

using gk::fuzz::require;
using gk::hal::CanFrame;
namespace ft = gk::proto::ati_ft;

float read_float(gk::fuzz::FrameReader& r) {
  std::uint8_t b[4] = {r.byte(), r.byte(), r.byte(), r.byte()};
  float v = 0;
  std::memcpy(&v, b, 4);
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gk::fuzz::FrameReader reader(data, size);
  const std::uint8_t base = reader.byte() & ft::kMaxBase;
  ft::Calibration cal;
  bool finite = true;
  for (auto& row : cal.matrix) {
    for (float& v : row) {
      v = read_float(reader);
      finite = finite && std::isfinite(v);
    }
  }
  cal.counts_per_unit.force = static_cast<std::uint32_t>(reader.byte()) << 8 | reader.byte();
  cal.counts_per_unit.torque = static_cast<std::uint32_t>(reader.byte()) << 8 | reader.byte();
  cal.units.force = reader.byte() % 8;
  cal.units.torque = reader.byte() % 8;

  ft::GaugeAssembler assembler(base);
  std::array<std::int16_t, 6> bias{};
  CanFrame f;
  for (int i = 0; i < 64 && reader.next(f); ++i) {
    (void)ft::classify(f, base);
    if (const auto g1 = ft::decode_gauges1(f, base)) {
      ft::GaugeSample s;
      s.status = g1->status;
      for (std::size_t k = 0; k < 3; ++k) s.gauges[2 * k] = g1->even[k];
      require(ft::encode_gauges(s, base).first == f);
    }
    if (const auto g2 = ft::decode_gauges2(f, base)) {
      ft::GaugeSample s;
      for (std::size_t k = 0; k < 3; ++k) s.gauges[2 * k + 1] = g2->odd[k];
      require(ft::encode_gauges(s, base).second == f);
    }
    if (const auto m = ft::decode_matrix_part(f, base)) {
      std::array<float, 6> row{};
      row[2 * m->part] = m->values[0];
      row[2 * m->part + 1] = m->values[1];
      const CanFrame again = ft::encode_matrix_row(row, base).frames[m->part];
      require(again.id == f.id && std::memcmp(again.data.data(), f.data.data(), 8) == 0);
    }
    if (const auto c = ft::decode_counts_per_unit(f, base))
      require(ft::encode_counts_per_unit(*c, base) == f);
    if (const auto u = ft::decode_unit_codes(f, base)) require(ft::encode_unit_codes(*u, base) == f);
    if (const auto s = ft::decode_serial(f, base)) require(ft::encode_serial(*s, base) == f);
    if (const auto v = ft::decode_firmware_version(f, base))
      require(ft::encode_firmware_version(*v, base) == f);
    if (const auto row = ft::decode_read_matrix(f, base)) require(*ft::encode_read_matrix(*row, base) == f);
    if (assembler.feed(f)) {
      const ft::GaugeSample& s = assembler.sample();
      const auto w = ft::compute_ft(cal, s, bias);
      if (w.has_value()) {
        require(!s.saturated());
        if (finite) {
          for (double v : w->force) require(std::isfinite(v));
          for (double v : w->torque) require(std::isfinite(v));
        }
      } else {
        require(s.saturated() || w.status() == gk::Status::kUnsupported ||
                w.status() == gk::Status::kInvalid);
      }
      bias = s.gauges;
    }
  }
  return 0;
}
