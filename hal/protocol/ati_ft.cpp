#include "hal/protocol/ati_ft.hpp"

#include "hal/protocol/byte_order.hpp"

namespace gk::proto::ati_ft {

namespace {

// A standard data frame of `len` bytes on base/opcode.
bool is(const hal::CanFrame& f, std::uint8_t base, std::uint8_t op, std::uint8_t len) {
  return is_data(f, len) && f.id == can_id(base, op);
}

}  // namespace

Kind classify(const hal::CanFrame& f, std::uint8_t base) {
  if (f.extended || f.rtr || f.error || f.fd || (f.id >> 4) != (base & kMaxBase) || f.id > hal::kSffMask) {
    return Kind::kUnknown;
  }
  const auto op = static_cast<std::uint8_t>(f.id & 0xF);
  switch (op) {
    case opcode::kReadGauges:
      return f.len == 0 ? Kind::kReadGaugesRequest : f.len == 8 ? Kind::kGauges1 : Kind::kUnknown;
    case opcode::kGauges2:
      return f.len == 6 ? Kind::kGauges2 : Kind::kUnknown;
    case opcode::kReadMatrix:
      return f.len == 1 ? Kind::kReadMatrixRequest : f.len == 8 ? Kind::kMatrixPart : Kind::kUnknown;
    case opcode::kMatrix2:
    case opcode::kMatrix3:
      return f.len == 8 ? Kind::kMatrixPart : Kind::kUnknown;
    case opcode::kSerial:
      return f.len == 0 ? Kind::kSerialRequest : f.len == 8 ? Kind::kSerial : Kind::kUnknown;
    case opcode::kActiveCalibration:
      return f.len == 1 ? Kind::kActiveCalibration : Kind::kUnknown;
    case opcode::kCountsPerUnit:
      return f.len == 0 ? Kind::kCountsPerUnitRequest : f.len == 8 ? Kind::kCountsPerUnit : Kind::kUnknown;
    case opcode::kUnitCodes:
      return f.len == 0 ? Kind::kUnitCodesRequest : f.len == 2 ? Kind::kUnitCodes : Kind::kUnknown;
    case opcode::kReset:
      return f.len == 0 ? Kind::kReset : Kind::kUnknown;
    case opcode::kFirmwareVersion:
      return f.len == 0   ? Kind::kFirmwareVersionRequest
             : f.len == 4 ? Kind::kFirmwareVersion
                          : Kind::kUnknown;
    default:
      return Kind::kUnknown;
  }
}

// ---- Requests ----
hal::CanFrame encode_read_gauges(std::uint8_t base) {
  return make_frame(can_id(base, opcode::kReadGauges), 0);
}
Expected<hal::CanFrame> encode_read_matrix(std::uint8_t row, std::uint8_t base) {
  if (row > 5) return Status::kInvalid;
  hal::CanFrame f = make_frame(can_id(base, opcode::kReadMatrix), 1);
  f.data[0] = row;
  return f;
}
hal::CanFrame encode_read_serial(std::uint8_t base) {
  return make_frame(can_id(base, opcode::kSerial), 0);
}
hal::CanFrame encode_set_active_calibration(std::uint8_t index, std::uint8_t base) {
  hal::CanFrame f = make_frame(can_id(base, opcode::kActiveCalibration), 1);
  f.data[0] = index;
  return f;
}
hal::CanFrame encode_read_counts_per_unit(std::uint8_t base) {
  return make_frame(can_id(base, opcode::kCountsPerUnit), 0);
}
hal::CanFrame encode_read_unit_codes(std::uint8_t base) {
  return make_frame(can_id(base, opcode::kUnitCodes), 0);
}
hal::CanFrame encode_reset(std::uint8_t base) {
  return make_frame(can_id(base, opcode::kReset), 0);
}
hal::CanFrame encode_read_firmware_version(std::uint8_t base) {
  return make_frame(can_id(base, opcode::kFirmwareVersion), 0);
}

Expected<std::uint8_t> decode_read_matrix(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kReadMatrix, 1) || frame.data[0] > 5) return Status::kMalformed;
  return frame.data[0];
}

Expected<std::uint8_t> decode_active_calibration(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kActiveCalibration, 1)) return Status::kMalformed;
  return frame.data[0];
}

// ---- Gauges ----
bool GaugeSample::saturated() const {
  for (const std::int16_t g : gauges) {
    if (is_saturated(g)) return true;
  }
  return false;
}

GaugeFrames encode_gauges(const GaugeSample& s, std::uint8_t base) {
  GaugeFrames out{make_frame(can_id(base, opcode::kReadGauges), 8),
                  make_frame(can_id(base, opcode::kGauges2), 6)};
  put_u16_be(&out.first.data[0], s.status);
  put_i16_be(&out.first.data[2], s.gauges[0]);
  put_i16_be(&out.first.data[4], s.gauges[2]);
  put_i16_be(&out.first.data[6], s.gauges[4]);
  put_i16_be(&out.second.data[0], s.gauges[1]);
  put_i16_be(&out.second.data[2], s.gauges[3]);
  put_i16_be(&out.second.data[4], s.gauges[5]);
  return out;
}

Expected<Gauges1> decode_gauges1(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kReadGauges, 8)) return Status::kMalformed;
  Gauges1 g;
  g.status = get_u16_be(&frame.data[0]);
  for (std::size_t i = 0; i < 3; ++i) g.even[i] = get_i16_be(&frame.data[2 + 2 * i]);
  return g;
}

Expected<Gauges2> decode_gauges2(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kGauges2, 6)) return Status::kMalformed;
  Gauges2 g;
  for (std::size_t i = 0; i < 3; ++i) g.odd[i] = get_i16_be(&frame.data[2 * i]);
  return g;
}

bool GaugeAssembler::feed(const hal::CanFrame& frame) {
  if (const Expected<Gauges1> g1 = decode_gauges1(frame, base_)) {
    if (have_first_) ++replaced_;
    first_ = *g1;
    have_first_ = true;
    return false;
  }
  if (const Expected<Gauges2> g2 = decode_gauges2(frame, base_)) {
    if (!have_first_) {
      ++orphans_;
      return false;
    }
    have_first_ = false;
    sample_.status = first_.status;
    for (std::size_t i = 0; i < 3; ++i) {
      sample_.gauges[2 * i] = first_.even[i];
      sample_.gauges[2 * i + 1] = g2->odd[i];
    }
    return true;
  }
  return false;
}

// ---- Calibration data ----
MatrixRowFrames encode_matrix_row(const std::array<float, 6>& row, std::uint8_t base) {
  MatrixRowFrames out;
  for (std::size_t p = 0; p < 3; ++p) {
    hal::CanFrame f = make_frame(can_id(base, static_cast<std::uint8_t>(opcode::kReadMatrix + p)), 8);
    put_f32_be(&f.data[0], row[2 * p]);
    put_f32_be(&f.data[4], row[2 * p + 1]);
    out.frames[p] = f;
  }
  return out;
}

Expected<MatrixPart> decode_matrix_part(const hal::CanFrame& frame, std::uint8_t base) {
  if (classify(frame, base) != Kind::kMatrixPart) return Status::kMalformed;
  MatrixPart m;
  m.part = static_cast<std::uint8_t>((frame.id & 0xF) - opcode::kReadMatrix);
  m.values[0] = get_f32_be(&frame.data[0]);
  m.values[1] = get_f32_be(&frame.data[4]);
  return m;
}

hal::CanFrame encode_counts_per_unit(const CountsPerUnit& cpu, std::uint8_t base) {
  hal::CanFrame f = make_frame(can_id(base, opcode::kCountsPerUnit), 8);
  put_u32_be(&f.data[0], cpu.force);
  put_u32_be(&f.data[4], cpu.torque);
  return f;
}

Expected<CountsPerUnit> decode_counts_per_unit(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kCountsPerUnit, 8)) return Status::kMalformed;
  return CountsPerUnit{get_u32_be(&frame.data[0]), get_u32_be(&frame.data[4])};
}

hal::CanFrame encode_unit_codes(const UnitCodes& units, std::uint8_t base) {
  hal::CanFrame f = make_frame(can_id(base, opcode::kUnitCodes), 2);
  f.data[0] = units.force;
  f.data[1] = units.torque;
  return f;
}

Expected<UnitCodes> decode_unit_codes(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kUnitCodes, 2)) return Status::kMalformed;
  return UnitCodes{frame.data[0], frame.data[1]};
}

Expected<double> force_unit_to_newton(std::uint8_t code) {
  switch (static_cast<ForceUnit>(code)) {
    case ForceUnit::kLbf:
      return 4.4482216152605;
    case ForceUnit::kN:
      return 1.0;
    case ForceUnit::kKlbf:
      return 4448.2216152605;
    case ForceUnit::kKN:
      return 1000.0;
    case ForceUnit::kKgf:
      return 9.80665;
    case ForceUnit::kGf:
      return 0.00980665;
  }
  return Status::kUnsupported;
}

Expected<double> torque_unit_to_newton_metre(std::uint8_t code) {
  switch (static_cast<TorqueUnit>(code)) {
    case TorqueUnit::kLbfIn:
      return 0.112984829027617;
    case TorqueUnit::kLbfFt:
      return 1.3558179483314;
    case TorqueUnit::kNm:
      return 1.0;
    case TorqueUnit::kNmm:
      return 0.001;
    case TorqueUnit::kKgfCm:
      return 0.0980665;
    case TorqueUnit::kKNm:
      return 1000.0;
  }
  return Status::kUnsupported;
}

hal::CanFrame encode_serial(const SerialNumber& serial, std::uint8_t base) {
  hal::CanFrame f = make_frame(can_id(base, opcode::kSerial), 8);
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(serial[i]);
  return f;
}

Expected<SerialNumber> decode_serial(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kSerial, 8)) return Status::kMalformed;
  SerialNumber s{};
  for (std::size_t i = 0; i < 8; ++i) s[i] = static_cast<char>(frame.data[i]);
  return s;
}

hal::CanFrame encode_firmware_version(const FirmwareVersion& v, std::uint8_t base) {
  hal::CanFrame f = make_frame(can_id(base, opcode::kFirmwareVersion), 4);
  f.data[0] = v.major;
  f.data[1] = v.minor;
  put_u16_be(&f.data[2], v.build);
  return f;
}

Expected<FirmwareVersion> decode_firmware_version(const hal::CanFrame& frame, std::uint8_t base) {
  if (!is(frame, base, opcode::kFirmwareVersion, 4)) return Status::kMalformed;
  return FirmwareVersion{frame.data[0], frame.data[1], get_u16_be(&frame.data[2])};
}

// ---- Conversion ----
Expected<Wrench> compute_ft_raw(const Calibration& cal, const std::array<std::int16_t, 6>& gauges,
                                const std::array<std::int16_t, 6>& bias) {
  if (cal.counts_per_unit.force == 0 || cal.counts_per_unit.torque == 0) return Status::kInvalid;
  std::array<double, 6> d{};
  for (std::size_t j = 0; j < 6; ++j) d[j] = static_cast<double>(gauges[j]) - static_cast<double>(bias[j]);
  std::array<double, 6> out{};
  for (std::size_t i = 0; i < 6; ++i) {
    double acc = 0.0;
    for (std::size_t j = 0; j < 6; ++j) acc += static_cast<double>(cal.matrix[i][j]) * d[j];
    const double cpu = static_cast<double>(i < 3 ? cal.counts_per_unit.force : cal.counts_per_unit.torque);
    out[i] = acc / cpu;
  }
  return Wrench{{out[0], out[1], out[2]}, {out[3], out[4], out[5]}};
}

Expected<Wrench> compute_ft(const Calibration& cal, const GaugeSample& sample,
                            const std::array<std::int16_t, 6>& bias) {
  if (sample.saturated()) return Status::kOutOfRange;
  const Expected<double> kf = force_unit_to_newton(cal.units.force);
  const Expected<double> kt = torque_unit_to_newton_metre(cal.units.torque);
  if (!kf || !kt) return Status::kUnsupported;
  Expected<Wrench> w = compute_ft_raw(cal, sample.gauges, bias);
  if (!w) return w;
  Wrench out = *w;
  for (double& f : out.force) f *= *kf;
  for (double& t : out.torque) t *= *kt;
  return out;
}

}  // namespace gk::proto::ati_ft
