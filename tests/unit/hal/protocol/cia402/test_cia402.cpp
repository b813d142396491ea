// CiA 402: controlword commands, statusword states, PDO1 codecs and position scaling.
#include "hal/protocol/cia402.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::cia402 {
namespace {

using test::cansend;
using test::text;

constexpr double kPi = 3.14159265358979323846;

TEST(Cia402Controlword, CanonicalCommandsDecodeToThemselves) {
  EXPECT_EQ(decode_command(cw::kCmdShutdown), Command::kShutdown);
  EXPECT_EQ(decode_command(cw::kCmdSwitchOn), Command::kSwitchOn);
  EXPECT_EQ(decode_command(cw::kCmdEnableOperation), Command::kEnableOperation);
  EXPECT_EQ(decode_command(cw::kCmdDisableVoltage), Command::kDisableVoltage);
  EXPECT_EQ(decode_command(cw::kCmdQuickStop), Command::kQuickStop);
  EXPECT_EQ(decode_command(cw::kCmdFaultReset), Command::kFaultReset);
  EXPECT_EQ(cw::kCmdShutdown, 0x06);
  EXPECT_EQ(cw::kCmdSwitchOn, 0x07);
  EXPECT_EQ(cw::kCmdEnableOperation, 0x0F);
  for (const Command c : {Command::kDisableVoltage, Command::kQuickStop, Command::kShutdown,
                          Command::kSwitchOn, Command::kEnableOperation, Command::kFaultReset}) {
    EXPECT_EQ(decode_command(controlword(c)), c) << to_string(c);
    // Op-mode bits and halt do not change the command.
    EXPECT_EQ(decode_command(controlword(c, cw::kHalt | cw::kNewSetPoint)), c);
  }
  EXPECT_EQ(controlword(Command::kEnableOperation, cw::kNewSetPoint), 0x1F);
  EXPECT_EQ(controlword(Command::kEnableOperation, cw::kHalt), 0x10F);
  EXPECT_EQ(controlword(Command::kShutdown, 0x0001), 0x06);  // extra may only carry bits 4..6 and 8
}

TEST(Cia402Controlword, DecodeMatchesTheMaskTable) {
  // The CiA 402 device-control table, checked on all 512 combinations of bits 0..8.
  for (std::uint16_t w = 0; w < 512; ++w) {
    Command expected;
    if (w & 0x80)
      expected = Command::kFaultReset;
    else if ((w & 0x82) == 0x00)
      expected = Command::kDisableVoltage;
    else if ((w & 0x86) == 0x02)
      expected = Command::kQuickStop;
    else if ((w & 0x87) == 0x06)
      expected = Command::kShutdown;
    else if ((w & 0x8F) == 0x07)
      expected = Command::kSwitchOn;
    else if ((w & 0x8F) == 0x0F)
      expected = Command::kEnableOperation;
    else
      FAIL() << "table not exhaustive at " << w;
    EXPECT_EQ(decode_command(w), expected) << std::hex << w;
  }
}

TEST(Cia402Statusword, EightStatesWithTheReferenceMasks) {
  EXPECT_EQ(decode_state(0x0000), State::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_state(0x0040), State::kSwitchOnDisabled);
  EXPECT_EQ(decode_state(0x0021), State::kReadyToSwitchOn);
  EXPECT_EQ(decode_state(0x0023), State::kSwitchedOn);
  EXPECT_EQ(decode_state(0x0027), State::kOperationEnabled);
  EXPECT_EQ(decode_state(0x0007), State::kQuickStopActive);
  EXPECT_EQ(decode_state(0x000F), State::kFaultReactionActive);
  EXPECT_EQ(decode_state(0x0008), State::kFault);
  // Typical drive words: bits outside the masks do not matter.
  EXPECT_EQ(decode_state(0x0637), State::kOperationEnabled);  // + voltage, remote, target reached
  EXPECT_EQ(decode_state(0x0250), State::kSwitchOnDisabled);
  EXPECT_EQ(decode_state(0x0218), State::kFault);
  EXPECT_EQ(decode_state(0x0001), State::kUnknown);
  for (const State s :
       {State::kNotReadyToSwitchOn, State::kSwitchOnDisabled, State::kReadyToSwitchOn, State::kSwitchedOn,
        State::kOperationEnabled, State::kQuickStopActive, State::kFaultReactionActive, State::kFault}) {
    const std::uint16_t bits = statusword_bits(s);
    EXPECT_EQ(decode_state(bits), s) << to_string(s);
    // Every bit outside 0x6F (and bit 4, 7, 9..15) may be added freely.
    EXPECT_EQ(decode_state(static_cast<std::uint16_t>(bits | 0xFF90)), s) << to_string(s);
  }
}

TEST(Cia402Statusword, AtMostOneStateMatchesAnyWord) {
  // The masks partition the words: decode is total and, where a state matches, it is the only one.
  for (std::uint32_t w = 0; w < 0x80; ++w) {
    int matches = 0;
    matches += (w & 0x4F) == 0x00;
    matches += (w & 0x4F) == 0x40;
    matches += (w & 0x6F) == 0x21;
    matches += (w & 0x6F) == 0x23;
    matches += (w & 0x6F) == 0x27;
    matches += (w & 0x6F) == 0x07;
    matches += (w & 0x4F) == 0x0F;
    matches += (w & 0x4F) == 0x08;
    EXPECT_LE(matches, 1) << std::hex << w;
    EXPECT_EQ(decode_state(static_cast<std::uint16_t>(w)) != State::kUnknown, matches == 1) << std::hex << w;
  }
}

TEST(Cia402Statusword, Flags) {
  const StatusFlags f = decode_status(0x3637);
  EXPECT_EQ(f.state, State::kOperationEnabled);
  EXPECT_TRUE(f.voltage_enabled);
  EXPECT_TRUE(f.remote);
  EXPECT_TRUE(f.target_reached);
  EXPECT_TRUE(f.op_mode_12);
  EXPECT_TRUE(f.op_mode_13);
  EXPECT_FALSE(f.warning);
  EXPECT_FALSE(f.internal_limit);
}

TEST(Cia402Modes, Values) {
  EXPECT_EQ(static_cast<int>(Mode::kProfilePosition), 1);
  EXPECT_EQ(static_cast<int>(Mode::kCyclicSyncPosition), 8);
  EXPECT_EQ(static_cast<int>(Mode::kCyclicSyncTorque), 10);
  EXPECT_TRUE(is_standard_mode(8));
  EXPECT_FALSE(is_standard_mode(5));
  EXPECT_FALSE(is_standard_mode(-1));
  EXPECT_STREQ(to_string(Mode::kCyclicSyncPosition), "cyclic-sync-position");
  // Setting CSP over SDO: 0x6060 is an i8, one byte.
  EXPECT_EQ(text(*canopen::sdo_download(3, object::kModesOfOperation, 0, 8, 1)), "603#2F60600008000000");
}

TEST(Cia402Scaling, MilliDegreesPerCount) {
  EXPECT_EQ(*rad_to_counts(kPi / 2), 90000);
  EXPECT_EQ(*rad_to_counts(-kPi), -180000);
  EXPECT_NEAR(counts_to_rad(1000), kPi / 180, 1e-15);
  EXPECT_EQ(rad_to_counts(std::nan("")).status(), Status::kInvalid);
  EXPECT_EQ(rad_to_counts(std::numeric_limits<double>::infinity()).status(), Status::kInvalid);
  EXPECT_EQ(rad_to_counts(1e6).status(), Status::kOutOfRange);  // 5.7e10 counts
  // Round trip within half a count, exact on counts.
  std::mt19937 rng(402);
  std::uniform_real_distribution<double> angle(-20 * kPi, 20 * kPi);
  for (int i = 0; i < 10000; ++i) {
    const double a = angle(rng);
    const std::int32_t c = *rad_to_counts(a);
    EXPECT_LE(std::fabs(counts_to_rad(c) - a), 0.5 / kCountsPerRadian + 1e-12);
    EXPECT_EQ(*rad_to_counts(counts_to_rad(c)), c);
  }
}

TEST(Cia402Pdo, Rpdo1LayoutAndRoundTrip) {
  const auto f = encode_rpdo1_counts(3, cw::kCmdEnableOperation, 90000);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "203#0F00905F0100");
  const auto d = decode_rpdo1(*f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->node, 3);
  EXPECT_EQ(d->controlword, 0x0F);
  EXPECT_NEAR(d->target_position_rad, kPi / 2, 1e-12);
  EXPECT_EQ(*pdo1_position_counts(*f), 90000);
  const auto neg = encode_rpdo1(8, 0x1F, -0.5);
  ASSERT_TRUE(neg);
  EXPECT_EQ(neg->id, 0x208u);
  EXPECT_EQ(*pdo1_position_counts(*neg), -28648);  // -0.5 rad = -28.6479 deg
  EXPECT_EQ(encode_rpdo1(3, 0x0F, std::nan("")).status(), Status::kInvalid);
  EXPECT_EQ(encode_rpdo1(0, 0x0F, 0.0).status(), Status::kInvalid);
  EXPECT_EQ(encode_rpdo1(128, 0x0F, 0.0).status(), Status::kInvalid);
}

TEST(Cia402Pdo, Tpdo1LayoutAndRoundTrip) {
  const auto f = encode_tpdo1_counts(4, 0x1637, -1);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "184#3716FFFFFFFF");
  const auto d = decode_tpdo1(*f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->node, 4);
  EXPECT_EQ(d->statusword, 0x1637);
  EXPECT_EQ(decode_state(d->statusword), State::kOperationEnabled);
  EXPECT_NEAR(d->position_rad, -1.0 / kCountsPerRadian, 1e-15);
  // Wrong kind, length or id.
  EXPECT_FALSE(decode_tpdo1(cansend("204#3716FFFFFFFF")));
  EXPECT_FALSE(decode_tpdo1(cansend("184#3716FFFFFF")));
  EXPECT_FALSE(decode_tpdo1(cansend("184#3716FFFFFFFF00")));
  EXPECT_FALSE(decode_rpdo1(cansend("184#3716FFFFFFFF")));
  EXPECT_FALSE(decode_tpdo1(cansend("180#3716FFFFFFFF")));  // node 0
}

TEST(Cia402Pdo, RandomRoundTripIsExactOnCounts) {
  std::mt19937 rng(4021);
  for (int i = 0; i < 10000; ++i) {
    const auto node = static_cast<std::uint8_t>(1 + rng() % 127);
    const auto word = static_cast<std::uint16_t>(rng());
    const auto counts = static_cast<std::int32_t>(rng());
    const auto r = decode_rpdo1(*encode_rpdo1_counts(node, word, counts));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->node, node);
    EXPECT_EQ(r->controlword, word);
    EXPECT_EQ(*rad_to_counts(r->target_position_rad), counts);
    const auto t = decode_tpdo1(*encode_tpdo1(node, word, r->target_position_rad));
    ASSERT_TRUE(t);
    EXPECT_EQ(t->statusword, word);
    EXPECT_EQ(*rad_to_counts(t->position_rad), counts);
  }
}

TEST(Cia402Pdo, DefaultMappingEntries) {
  EXPECT_EQ(kMapControlword, 0x60400010u);
  EXPECT_EQ(kMapTargetPosition, 0x607A0020u);
  EXPECT_EQ(kMapStatusword, 0x60410010u);
  EXPECT_EQ(kMapPositionActual, 0x60640020u);
}

}  // namespace
}  // namespace gk::proto::cia402
