// Allegro v4: ids, the Meta candump trace, scaling, clamping and round trips.
#include "hal/protocol/allegro.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::allegro {
namespace {

using test::cansend;
using test::text;

constexpr double kPi = 3.14159265358979323846;

TEST(AllegroId, CommandShiftedByTwoOrDevice) {
  EXPECT_EQ(can_id(cmd::kSystemOn, 0), 0x100u);
  EXPECT_EQ(can_id(cmd::kSystemOff, 0), 0x104u);
  EXPECT_EQ(can_id(cmd::kSetTorque1 + 3, 0), 0x18Cu);
  EXPECT_EQ(can_id(cmd::kFingerPose1 + 1, 0), 0x084u);
  EXPECT_EQ(can_id(cmd::kHandInfo, 0), 0x200u);
  EXPECT_EQ(can_id(cmd::kSetPeriod, 0), 0x204u);
  EXPECT_EQ(can_id(cmd::kSerial, 0), 0x220u);
  EXPECT_EQ(can_id(cmd::kTemperature1, 0), 0x0E0u);
  EXPECT_EQ(can_id(cmd::kSetTorque1, 2), 0x182u);
  for (std::uint32_t id = 0; id <= 0x3FF; ++id) {
    const IdParts p = split_id(id);
    EXPECT_EQ(can_id(p.command, p.device), id);
  }
}

TEST(AllegroTrace, PositionFramesFromTheMetaCapture) {
  EXPECT_EQ(classify(cansend("080#R")), Kind::kPositionRequest);
  EXPECT_EQ(text(*encode_position_request(0)), "080#R");
  const auto counts = decode_position_counts(cansend("080#CAFDBDFE90FFCEFF"));
  ASSERT_TRUE(counts);
  EXPECT_EQ((*counts)[0], -566);
  EXPECT_EQ((*counts)[1], -323);
  EXPECT_EQ((*counts)[2], -112);
  EXPECT_EQ((*counts)[3], -50);
  const auto p = decode_positions(cansend("08C#340AEFFFAF00FCFF"));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->finger, 3);
  EXPECT_NEAR(p->rad[0] * 180 / kPi, 2612 * 333.3 / 65536, 1e-9);  // 0x0A34 = 2612
  // Re-encoding the decoded radians gives the same bytes.
  EXPECT_EQ(text(*encode_positions(*p)), "08C#340AEFFFAF00FCFF");
}

TEST(AllegroTrace, InfoReply) {
  EXPECT_EQ(text(encode_info_request()), "200#R");
  const auto info = decode_info(cansend("200#02040604003C05"));
  ASSERT_TRUE(info);
  EXPECT_EQ(info->hw_version, 0x0402);
  EXPECT_EQ(info->fw_version, 0x0406);
  EXPECT_EQ(info->chirality, Chirality::kRight);
  EXPECT_EQ(info->temperature_c, 60);
  EXPECT_EQ(info->status, 0x05);
  EXPECT_TRUE(info->servo_on());
  EXPECT_FALSE(info->temperature_fault());
  EXPECT_TRUE(info->temperature_throttle());
  EXPECT_FALSE(info->communication_timeout());
  EXPECT_FALSE(info->palm_temperature_fault());
  EXPECT_EQ(hardware_generation(info->hw_version), 4);
  EXPECT_DOUBLE_EQ(torque_scale_for(info->hw_version), 1200.0);
  EXPECT_DOUBLE_EQ(torque_scale_for(0x0300), 800.0);
  EXPECT_EQ(text(encode_info(*info)), "200#02040604003C05");
  EXPECT_FALSE(decode_info(cansend("200#02040604023C05")));  // chirality 2
  EXPECT_FALSE(decode_info(cansend("200#02040604003C")));
  EXPECT_FALSE(decode_info(cansend("200#R")));
}

TEST(AllegroTrace, TorqueAndTemperatureFrames) {
  const auto pwm = decode_torque_pwm(cansend("180#0200CB0042002500"));
  ASSERT_TRUE(pwm);
  EXPECT_EQ((*pwm)[0], 2);
  EXPECT_EQ((*pwm)[1], 203);
  EXPECT_EQ((*pwm)[2], 66);
  EXPECT_EQ((*pwm)[3], 37);
  const auto t = decode_torques(cansend("18C#580205008DFFFAFF"));
  ASSERT_TRUE(t);
  EXPECT_EQ(t->finger, 3);
  EXPECT_NEAR(t->torque[0], 600.0 / 1200.0, 1e-12);
  EXPECT_NEAR(t->torque[2], -115.0 / 1200.0, 1e-12);
  EXPECT_EQ(text(*encode_torques(*t)), "18C#580205008DFFFAFF");
  const auto temp = decode_temperatures(cansend("0EC#302624F6"));
  ASSERT_TRUE(temp);
  EXPECT_EQ(temp->finger, 3);
  EXPECT_EQ(temp->celsius[0], 0x30);
  EXPECT_EQ(temp->celsius[3], 0xF6);
  EXPECT_EQ(classify(cansend("0E0#R")), Kind::kTemperatureRequest);
}

TEST(AllegroTorque, ScalesAndClamps) {
  EXPECT_EQ(torque_to_pwm(0.5), 600);
  EXPECT_EQ(torque_to_pwm(-0.25), -300);
  EXPECT_EQ(torque_to_pwm(2.0), 1200);
  EXPECT_EQ(torque_to_pwm(-1e9), -1200);
  EXPECT_EQ(torque_to_pwm(std::nan("")), 0);
  EXPECT_EQ(torque_to_pwm(1.0, {800.0, 500}), 500);
  EXPECT_EQ(torque_to_pwm(0.1, {800.0, 500}), 80);
  // Monotone and bounded over a sweep.
  std::int16_t prev = -1200;
  for (double tau = -2.0; tau <= 2.0; tau += 0.001) {
    const std::int16_t p = torque_to_pwm(tau);
    EXPECT_GE(p, prev);
    EXPECT_LE(std::abs(p), 1200);
    prev = p;
  }
  FingerTorques ft;
  ft.finger = 4;
  EXPECT_EQ(encode_torques(ft).status(), Status::kInvalid);
}

TEST(AllegroPosition, RoundTripWithinHalfACount) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-2.9, 2.9);  // int16 range is about +-2.908 rad
  for (int i = 0; i < 5000; ++i) {
    FingerPositions p;
    p.finger = static_cast<std::uint8_t>(rng() % 4);
    p.device = static_cast<std::uint8_t>(rng() % 4);
    for (double& a : p.rad) a = angle(rng);
    const auto d = decode_positions(*encode_positions(p));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->finger, p.finger);
    EXPECT_EQ(d->device, p.device);
    for (std::size_t j = 0; j < 4; ++j)
      EXPECT_LE(std::fabs(d->rad[j] - p.rad[j]), 0.5 * kRadiansPerCount + 1e-12);
  }
  EXPECT_EQ(rad_to_counts(10.0), 32767);
  EXPECT_EQ(rad_to_counts(-10.0), -32768);
  EXPECT_EQ(rad_to_counts(std::nan("")), 0);
}

TEST(AllegroPeriodAndSystem, Frames) {
  EXPECT_EQ(text(encode_system_on()), "100#");
  EXPECT_EQ(text(encode_system_off()), "104#");
  EXPECT_EQ(classify(encode_system_on()), Kind::kSystemOn);
  Period p;
  p.position_ms = 3;
  EXPECT_EQ(text(encode_set_period(p)), "204#030000000000");  // ROS v4 init: {3, 0, 0}
  p.has_status = true;
  p.status_ms = 10;
  EXPECT_EQ(text(encode_set_period(p)),
            "204#030000000000"
            "0A00");
  const auto d = decode_set_period(cansend("204#0300010002000A00"));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->position_ms, 3);
  EXPECT_EQ(d->imu_ms, 1);
  EXPECT_EQ(d->temperature_ms, 2);
  EXPECT_TRUE(d->has_status);
  EXPECT_EQ(d->status_ms, 10);
  EXPECT_FALSE(decode_set_period(cansend("204#03000000")));
}

TEST(AllegroSerial, Frames) {
  const Serial s{'S', 'A', 'H', '0', '4', '0', 'R', '1'};
  EXPECT_EQ(text(encode_serial_request()), "220#R");
  const auto d = decode_serial(encode_serial(s));
  ASSERT_TRUE(d);
  EXPECT_EQ(*d, s);
}

TEST(AllegroClassify, EveryKnownCommand) {
  EXPECT_EQ(classify(cansend("180#0000000000000000")), Kind::kSetTorque);
  EXPECT_EQ(classify(cansend("380#0000000000000000")), Kind::kSetPose);
  EXPECT_EQ(classify(cansend("1A0#800000000000")), Kind::kConfig);
  EXPECT_EQ(classify(cansend("1C0#0000000000000000")), Kind::kTactile);
  EXPECT_EQ(classify(cansend("0C0#R")), Kind::kImuRequest);
  EXPECT_EQ(classify(cansend("300#00")), Kind::kUnknown);
  // Ids above 0x3FF are not command << 2 | device (found by fuzz_allegro: 0x48A aliased finger 2).
  EXPECT_EQ(classify(cansend("48A#EFFFAFCFFEFF00E2")), Kind::kUnknown);
  EXPECT_FALSE(decode_positions(cansend("48A#EFFFAFCFFEFF00E2")));
  EXPECT_FALSE(decode_torques(cansend("580#0000000000000000")));
  EXPECT_EQ(classify(cansend("12345678#00")), Kind::kUnknown);  // extended id
}

}  // namespace
}  // namespace gk::proto::allegro
