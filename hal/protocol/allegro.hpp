#pragma once
// Allegro Hand v4 CAN protocol ("CAN_Protocol_v4.0"), 1 Mbit/s, 11-bit ids.
//   id = command << 2 | device (device 0..3, default 0); all payload integers little-endian.
// Position frames 0x20..0x23 (id 0x080 + 4f): 4 x int16, degrees = raw * 333.3 / 65536.
// Torque frames 0x60..0x63 (id 0x180 + 4f): 4 x int16 "PWM" = torque * 1200 (v4; 800 for v3), clamped.
// The API is in radians and in the driver's nominal torque unit (PWM / scale, about N*m).
// The fingertip tactile extension (commands 0x70..0x73) lives in tactile.hpp.
// Pure, allocation-free, no clocks.

#include <array>
#include <cstdint>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"

namespace gk::proto::allegro {

inline constexpr std::uint8_t kNumFingers = 4;
inline constexpr std::uint8_t kJointsPerFinger = 4;
inline constexpr std::uint8_t kMaxDevice = 3;

// Command codes (candef.h of allegro_hand_ros_v4). Fingers f = 0..3 add f to the *_1 codes.
namespace cmd {
inline constexpr std::uint8_t kFingerPose1 = 0x20;   // RTR or periodic, 8 B
inline constexpr std::uint8_t kImuData = 0x30;       // RTR / reply
inline constexpr std::uint8_t kTemperature1 = 0x38;  // RTR / reply 4 B (deg C per joint)
inline constexpr std::uint8_t kSystemOn = 0x40;      // DLC 0: servo on
inline constexpr std::uint8_t kSystemOff = 0x41;     // DLC 0: servo off
inline constexpr std::uint8_t kSetTorque1 = 0x60;    // 8 B
inline constexpr std::uint8_t kConfig = 0x68;        // 6 B (device id / RS485 baud), not used
inline constexpr std::uint8_t kTactile1 = 0x70;      // gripkit extension, see tactile.hpp
inline constexpr std::uint8_t kHandInfo = 0x80;      // RTR / reply 7 B
inline constexpr std::uint8_t kSetPeriod = 0x81;     // 6 or 8 B
inline constexpr std::uint8_t kSerial = 0x88;        // RTR / reply 8 ASCII
inline constexpr std::uint8_t kSetPose1 = 0xE0;      // 8 B (firmware position control), not used
}  // namespace cmd

constexpr std::uint32_t can_id(std::uint8_t command, std::uint8_t device) {
  return (static_cast<std::uint32_t>(command) << 2) | (device & 0x3u);
}
struct IdParts {
  std::uint8_t command = 0;
  std::uint8_t device = 0;
};
constexpr IdParts split_id(std::uint32_t id) {
  return IdParts{static_cast<std::uint8_t>((id >> 2) & 0xFF), static_cast<std::uint8_t>(id & 0x3)};
}

// What a frame on the hand bus is.
enum class Kind : std::uint8_t {
  kSystemOn,
  kSystemOff,
  kSetPeriod,
  kSetTorque,
  kSetPose,
  kConfig,
  kHandInfoRequest,
  kHandInfo,
  kSerialRequest,
  kSerial,
  kPositionRequest,
  kPosition,
  kTemperatureRequest,
  kTemperature,
  kImuRequest,
  kImu,
  kTactile,
  kUnknown,
};
// By command code and RTR bit only (lengths are checked by the decoders).
Kind classify(const hal::CanFrame& frame);

// ---- Scaling ----
inline constexpr double kDegreesPerCount = 333.3 / 65536.0;
inline constexpr double kRadiansPerCount = kDegreesPerCount * 3.14159265358979323846 / 180.0;
inline constexpr double kTorqueScaleV4 = 1200.0;  // PWM per unit torque, hand v4 (12 V)
inline constexpr double kTorqueScaleV3 = 800.0;   // hand v3 (8 V)
inline constexpr std::int16_t kPwmLimitV4 = 1200;
// Hardware generation from the INFO hw_version (high byte), e.g. 0x0402 -> 4.
constexpr std::uint8_t hardware_generation(std::uint16_t hw_version) {
  return static_cast<std::uint8_t>(hw_version >> 8);
}
constexpr double torque_scale_for(std::uint16_t hw_version) {
  return hardware_generation(hw_version) == 4 ? kTorqueScaleV4 : kTorqueScaleV3;
}

double counts_to_rad(std::int16_t counts);
// Nearest count, saturated at the int16 range (about +-166.6 degrees); NaN gives 0.
std::int16_t rad_to_counts(double rad);

struct TorqueScaling {
  double scale = kTorqueScaleV4;         // PWM per unit torque
  std::int16_t pwm_limit = kPwmLimitV4;  // |PWM| clamp (>= 0)
};
// PWM for a torque: round(torque * scale) clamped to +-pwm_limit; NaN gives 0.
std::int16_t torque_to_pwm(double torque, const TorqueScaling& s = {});
double pwm_to_torque(std::int16_t pwm, const TorqueScaling& s = {});

// ---- Simple commands (DLC 0) ----
hal::CanFrame encode_system_on(std::uint8_t device = 0);
hal::CanFrame encode_system_off(std::uint8_t device = 0);

// ---- SET_PERIOD 0x81: u16 LE periods in ms, 0 = off ----
struct Period {
  std::uint16_t position_ms = 0;
  std::uint16_t imu_ms = 0;
  std::uint16_t temperature_ms = 0;
  std::uint16_t status_ms = 0;
  bool has_status = false;  // 8-byte form (fairo/Meta) vs 6-byte form (ROS v4)
};
hal::CanFrame encode_set_period(const Period& period, std::uint8_t device = 0);
Expected<Period> decode_set_period(const hal::CanFrame& frame);

// ---- INFO 0x80: RTR request, 7-byte reply ----
enum class Chirality : std::uint8_t { kRight = 0, kLeft = 1 };
namespace status_bit {
inline constexpr std::uint8_t kServoOn = 0x01;
inline constexpr std::uint8_t kTemperatureFault = 0x02;
inline constexpr std::uint8_t kTemperatureThrottle = 0x04;
inline constexpr std::uint8_t kCommunicationTimeout = 0x08;
inline constexpr std::uint8_t kPalmTemperatureFault = 0x10;
}  // namespace status_bit
struct HandInfo {
  std::uint16_t hw_version = 0;  // e.g. 0x0402
  std::uint16_t fw_version = 0;
  Chirality chirality = Chirality::kRight;
  std::uint8_t temperature_c = 0;  // palm
  std::uint8_t status = 0;         // status_bit mask
  constexpr bool servo_on() const { return (status & status_bit::kServoOn) != 0; }
  constexpr bool temperature_fault() const { return (status & status_bit::kTemperatureFault) != 0; }
  constexpr bool temperature_throttle() const { return (status & status_bit::kTemperatureThrottle) != 0; }
  constexpr bool communication_timeout() const { return (status & status_bit::kCommunicationTimeout) != 0; }
  constexpr bool palm_temperature_fault() const { return (status & status_bit::kPalmTemperatureFault) != 0; }
};
hal::CanFrame encode_info_request(std::uint8_t device = 0);
hal::CanFrame encode_info(const HandInfo& info, std::uint8_t device = 0);
// kMalformed unless a 7-byte data frame on command 0x80; chirality byte must be 0 or 1.
Expected<HandInfo> decode_info(const hal::CanFrame& frame);

// ---- SERIAL 0x88: RTR request, 8 ASCII bytes ----
using Serial = std::array<char, 8>;
hal::CanFrame encode_serial_request(std::uint8_t device = 0);
hal::CanFrame encode_serial(const Serial& serial, std::uint8_t device = 0);
Expected<Serial> decode_serial(const hal::CanFrame& frame);

// ---- Finger positions 0x20..0x23: 4 x int16 LE ----
struct FingerPositions {
  std::uint8_t device = 0;
  std::uint8_t finger = 0;      // 0..3
  std::array<double, 4> rad{};  // joints 0..3 of the finger
};
// kInvalid for finger > 3 or device > 3.
Expected<hal::CanFrame> encode_position_request(std::uint8_t finger, std::uint8_t device = 0);
Expected<hal::CanFrame> encode_positions(const FingerPositions& p);
Expected<FingerPositions> decode_positions(const hal::CanFrame& frame);
// Raw counts of a position frame.
Expected<std::array<std::int16_t, 4>> decode_position_counts(const hal::CanFrame& frame);

// ---- Torque commands 0x60..0x63: 4 x int16 LE PWM ----
struct FingerTorques {
  std::uint8_t device = 0;
  std::uint8_t finger = 0;
  std::array<double, 4> torque{};  // nominal torque, PWM / scale
};
Expected<hal::CanFrame> encode_torques(const FingerTorques& t, const TorqueScaling& s = {});
Expected<hal::CanFrame> encode_torque_pwm(std::uint8_t finger, const std::array<std::int16_t, 4>& pwm,
                                          std::uint8_t device = 0);
Expected<FingerTorques> decode_torques(const hal::CanFrame& frame, const TorqueScaling& s = {});
Expected<std::array<std::int16_t, 4>> decode_torque_pwm(const hal::CanFrame& frame);

// ---- Temperatures 0x38..0x3B: RTR request, 4-byte reply (deg C per joint) ----
struct FingerTemperatures {
  std::uint8_t device = 0;
  std::uint8_t finger = 0;
  std::array<std::uint8_t, 4> celsius{};
};
Expected<hal::CanFrame> encode_temperature_request(std::uint8_t finger, std::uint8_t device = 0);
Expected<hal::CanFrame> encode_temperatures(const FingerTemperatures& t);
Expected<FingerTemperatures> decode_temperatures(const hal::CanFrame& frame);

}  // namespace gk::proto::allegro
