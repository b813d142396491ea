#pragma once
// ATI / Schunk F/T sensor CAN protocol (Net CAN interface, FTM-115-class).
//   id = base << 4 | opcode, base 7 bits (default 0x01 -> ids 0x010..0x01F); DLC is part of the
//   message type. Multi-byte values are big-endian.
// Read gauges: request opcode 0, DLC 0 -> two replies
//   opcode 0, DLC 8: status u16, SG0, SG2, SG4 (int16)
//   opcode 1, DLC 6: SG1, SG3, SG5
// Gauge value -32768 or 32767 marks a saturated gauge (sample unusable).
// F/T = C (6x6) * (SG - bias) / counts-per-unit (force rows / counts per force, torque rows /
// counts per torque), in the sensor's unit codes; SI helpers convert to N and N*m.
// Pure, allocation-free, no clocks.

#include <array>
#include <cstdint>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"

namespace gk::proto::ati_ft {

inline constexpr std::uint8_t kDefaultBase = 0x01;
inline constexpr std::uint8_t kMaxBase = 0x7F;
constexpr std::uint32_t can_id(std::uint8_t base, std::uint8_t opcode) {
  return (static_cast<std::uint32_t>(base & kMaxBase) << 4) | (opcode & 0xFu);
}
// True when base's 16 ids stay clear of SMP (0x3xx errors, 0x5xx, 0x7xx) on a shared tool bus.
constexpr bool is_base_clear_of_smp(std::uint8_t base) {
  const std::uint32_t hi = (static_cast<std::uint32_t>(base) << 4) & 0x700;
  return base <= kMaxBase && hi != 0x300 && hi != 0x500 && hi != 0x700;
}
static_assert(is_base_clear_of_smp(kDefaultBase));

namespace opcode {
inline constexpr std::uint8_t kReadGauges = 0x0;  // req DLC 0; reply opcode 0 (DLC 8) + opcode 1 (DLC 6)
inline constexpr std::uint8_t kGauges2 = 0x1;     // second gauge reply
inline constexpr std::uint8_t kReadMatrix = 0x2;  // req DLC 1 (row); replies opcodes 2, 3, 4 (DLC 8)
inline constexpr std::uint8_t kMatrix2 = 0x3;
inline constexpr std::uint8_t kMatrix3 = 0x4;
inline constexpr std::uint8_t kSerial = 0x5;             // req DLC 0; reply DLC 8 ASCII
inline constexpr std::uint8_t kActiveCalibration = 0x6;  // req DLC 1 (index); reply DLC 1 (echo)
inline constexpr std::uint8_t kCountsPerUnit = 0x7;      // req DLC 0; reply DLC 8 (u32 CpF, u32 CpT)
inline constexpr std::uint8_t kUnitCodes = 0x8;          // req DLC 0; reply DLC 2 (force, torque)
inline constexpr std::uint8_t kReset = 0xC;              // req DLC 0; no reply
inline constexpr std::uint8_t kFirmwareVersion = 0xF;    // req DLC 0; reply DLC 4 (major, minor, build u16)
}  // namespace opcode

// Status word bits (first gauge reply).
namespace status_bit {
inline constexpr std::uint16_t kWatchdogReset = 1u << 0;
inline constexpr std::uint16_t kDacAdcTooHigh = 1u << 1;
inline constexpr std::uint16_t kDacAdcTooLow = 1u << 2;
inline constexpr std::uint16_t kArtificialGround = 1u << 3;
inline constexpr std::uint16_t kSupplyHigh = 1u << 4;
inline constexpr std::uint16_t kSupplyLow = 1u << 5;
inline constexpr std::uint16_t kBadActiveCalibration = 1u << 6;
inline constexpr std::uint16_t kEepromFailure = 1u << 7;
inline constexpr std::uint16_t kConfigInvalid = 1u << 8;
inline constexpr std::uint16_t kTempHigh = 1u << 11;
inline constexpr std::uint16_t kTempLow = 1u << 12;
inline constexpr std::uint16_t kCanError = 1u << 14;
inline constexpr std::uint16_t kAnyError = 1u << 15;
// Conditions after which readings are not to be trusted (per the reference driver).
inline constexpr std::uint16_t kCriticalMask = kDacAdcTooHigh | kDacAdcTooLow | kArtificialGround |
                                               kSupplyHigh | kSupplyLow | kBadActiveCalibration |
                                               kEepromFailure | kTempHigh | kTempLow;
}  // namespace status_bit

inline constexpr std::int16_t kSaturatedLow = -32768;
inline constexpr std::int16_t kSaturatedHigh = 32767;
constexpr bool is_saturated(std::int16_t gauge) {
  return gauge == kSaturatedLow || gauge == kSaturatedHigh;
}

// What a frame with the configured base is. Requests and replies of opcode 0 share an id and are
// told apart by DLC.
enum class Kind : std::uint8_t {
  kReadGaugesRequest,
  kGauges1,
  kGauges2,
  kReadMatrixRequest,
  kMatrixPart,  // part 0..2 by opcode 2..4
  kSerialRequest,
  kSerial,
  kActiveCalibration,  // request or echo reply (both DLC 1)
  kCountsPerUnitRequest,
  kCountsPerUnit,
  kUnitCodesRequest,
  kUnitCodes,
  kReset,
  kFirmwareVersionRequest,
  kFirmwareVersion,
  kUnknown,
};
Kind classify(const hal::CanFrame& frame, std::uint8_t base);

// ---- Requests (host -> sensor) ----
hal::CanFrame encode_read_gauges(std::uint8_t base = kDefaultBase);
Expected<hal::CanFrame> encode_read_matrix(std::uint8_t row, std::uint8_t base = kDefaultBase);  // row 0..5
hal::CanFrame encode_read_serial(std::uint8_t base = kDefaultBase);
hal::CanFrame encode_set_active_calibration(std::uint8_t index, std::uint8_t base = kDefaultBase);
hal::CanFrame encode_read_counts_per_unit(std::uint8_t base = kDefaultBase);
hal::CanFrame encode_read_unit_codes(std::uint8_t base = kDefaultBase);
hal::CanFrame encode_reset(std::uint8_t base = kDefaultBase);
hal::CanFrame encode_read_firmware_version(std::uint8_t base = kDefaultBase);
// The row index of a READ_MATRIX request.
Expected<std::uint8_t> decode_read_matrix(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);
Expected<std::uint8_t> decode_active_calibration(const hal::CanFrame& frame,
                                                 std::uint8_t base = kDefaultBase);

// ---- Gauge replies ----
struct GaugeSample {
  std::uint16_t status = 0;
  std::array<std::int16_t, 6> gauges{};  // SG0..SG5
  bool saturated() const;                // any gauge at a saturation marker
  bool status_error() const { return (status & status_bit::kAnyError) != 0; }
};
// The two reply frames of one sample: opcode 0 DLC 8, then opcode 1 DLC 6.
struct GaugeFrames {
  hal::CanFrame first;
  hal::CanFrame second;
};
GaugeFrames encode_gauges(const GaugeSample& sample, std::uint8_t base = kDefaultBase);
struct Gauges1 {
  std::uint16_t status = 0;
  std::array<std::int16_t, 3> even{};  // SG0, SG2, SG4
};
struct Gauges2 {
  std::array<std::int16_t, 3> odd{};  // SG1, SG3, SG5
};
Expected<Gauges1> decode_gauges1(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);
Expected<Gauges2> decode_gauges2(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);

// Pairs the two gauge replies into samples. Pure bookkeeping, no clock: the caller decides
// staleness. A second part without a preceding first part is counted and dropped.
class GaugeAssembler {
 public:
  explicit GaugeAssembler(std::uint8_t base = kDefaultBase) : base_(base) {}
  // Feeds any frame; returns true when `frame` completed a sample (read it with sample()).
  bool feed(const hal::CanFrame& frame);
  const GaugeSample& sample() const { return sample_; }
  void reset() { have_first_ = false; }
  std::uint32_t orphan_second_parts() const { return orphans_; }
  std::uint32_t replaced_first_parts() const { return replaced_; }

 private:
  std::uint8_t base_;
  bool have_first_ = false;
  Gauges1 first_{};
  GaugeSample sample_{};
  std::uint32_t orphans_ = 0;
  std::uint32_t replaced_ = 0;
};

// ---- Calibration data ----
// One matrix row arrives as three frames (opcodes 2, 3, 4), each with two big-endian floats.
struct MatrixPart {
  std::uint8_t part = 0;  // 0..2: columns 2*part, 2*part+1
  std::array<float, 2> values{};
};
struct MatrixRowFrames {
  std::array<hal::CanFrame, 3> frames;
};
MatrixRowFrames encode_matrix_row(const std::array<float, 6>& row, std::uint8_t base = kDefaultBase);
Expected<MatrixPart> decode_matrix_part(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);

struct CountsPerUnit {
  std::uint32_t force = 1;   // counts per force unit
  std::uint32_t torque = 1;  // counts per torque unit
};
hal::CanFrame encode_counts_per_unit(const CountsPerUnit& cpu, std::uint8_t base = kDefaultBase);
Expected<CountsPerUnit> decode_counts_per_unit(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);

// ATI unit codes.
enum class ForceUnit : std::uint8_t { kLbf = 1, kN = 2, kKlbf = 3, kKN = 4, kKgf = 5, kGf = 6 };
enum class TorqueUnit : std::uint8_t { kLbfIn = 1, kLbfFt = 2, kNm = 3, kNmm = 4, kKgfCm = 5, kKNm = 6 };
struct UnitCodes {
  std::uint8_t force = static_cast<std::uint8_t>(ForceUnit::kN);
  std::uint8_t torque = static_cast<std::uint8_t>(TorqueUnit::kNm);
};
hal::CanFrame encode_unit_codes(const UnitCodes& units, std::uint8_t base = kDefaultBase);
Expected<UnitCodes> decode_unit_codes(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);
// Factor from the unit to N / N*m; kUnsupported for an unknown code.
Expected<double> force_unit_to_newton(std::uint8_t code);
Expected<double> torque_unit_to_newton_metre(std::uint8_t code);

using SerialNumber = std::array<char, 8>;
hal::CanFrame encode_serial(const SerialNumber& serial, std::uint8_t base = kDefaultBase);
Expected<SerialNumber> decode_serial(const hal::CanFrame& frame, std::uint8_t base = kDefaultBase);

struct FirmwareVersion {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint16_t build = 0;
};
hal::CanFrame encode_firmware_version(const FirmwareVersion& v, std::uint8_t base = kDefaultBase);
Expected<FirmwareVersion> decode_firmware_version(const hal::CanFrame& frame,
                                                  std::uint8_t base = kDefaultBase);

// ---- Conversion ----
struct Calibration {
  std::array<std::array<float, 6>, 6> matrix{};  // rows Fx, Fy, Fz, Tx, Ty, Tz
  CountsPerUnit counts_per_unit{};
  UnitCodes units{};
};
struct Wrench {
  std::array<double, 3> force{};   // N (or sensor units for compute_ft_raw)
  std::array<double, 3> torque{};  // N*m
};
// F/T in the sensor's units: C * (SG - bias) / counts-per-unit. kInvalid for zero counts-per-unit.
Expected<Wrench> compute_ft_raw(const Calibration& cal, const std::array<std::int16_t, 6>& gauges,
                                const std::array<std::int16_t, 6>& bias);
// Same, converted to N and N*m with the unit codes; kUnsupported for unknown unit codes, kOutOfRange
// for a saturated sample.
Expected<Wrench> compute_ft(const Calibration& cal, const GaugeSample& sample,
                            const std::array<std::int16_t, 6>& bias);

}  // namespace gk::proto::ati_ft
