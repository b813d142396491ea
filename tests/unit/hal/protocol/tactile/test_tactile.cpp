// Fingertip tactile extension: ids clear of Allegro, layout, units, clamping, round trip.
#include "hal/protocol/tactile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::tactile {
namespace {

using test::cansend;
using test::text;

TEST(Tactile, IdsAreClearOfEveryAllegroCommand) {
  EXPECT_EQ(can_id(0), 0x1C0u);
  EXPECT_EQ(can_id(1), 0x1C4u);
  EXPECT_EQ(can_id(2), 0x1C8u);
  EXPECT_EQ(can_id(3), 0x1CCu);
  // No Allegro v4 command (any finger, any device) lands on a tactile id.
  const std::uint8_t firsts[] = {allegro::cmd::kFingerPose1, allegro::cmd::kTemperature1,
                                 allegro::cmd::kSetTorque1, allegro::cmd::kSetPose1};
  const std::uint8_t singles[] = {allegro::cmd::kImuData, allegro::cmd::kSystemOn, allegro::cmd::kSystemOff,
                                  allegro::cmd::kConfig,  allegro::cmd::kHandInfo, allegro::cmd::kSetPeriod,
                                  allegro::cmd::kSerial};
  for (std::uint8_t dev = 0; dev < 4; ++dev) {
    for (std::uint8_t f = 0; f < 4; ++f) {
      const std::uint32_t tid = can_id(f, dev);
      for (const std::uint8_t first : firsts) {
        for (std::uint8_t g = 0; g < 4; ++g) {
          for (std::uint8_t d2 = 0; d2 < 4; ++d2) {
            EXPECT_NE(allegro::can_id(static_cast<std::uint8_t>(first + g), d2), tid);
          }
        }
      }
      for (const std::uint8_t c : singles) {
        for (std::uint8_t d2 = 0; d2 < 4; ++d2) EXPECT_NE(allegro::can_id(c, d2), tid);
      }
    }
  }
}

TEST(Tactile, LayoutAndUnits) {
  Tip t;
  t.finger = 2;
  t.contact = true;
  t.sequence = 0x11;
  t.u_m = 0.0123;          // 123 x 0.1 mm
  t.v_m = -0.0045;         // -45
  t.normal_force_n = 1.5;  // 1500 mN
  const auto f = encode(t);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "1C8#01117B00D3FFDC05");
  const auto d = decode(*f);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->finger, 2);
  EXPECT_TRUE(d->contact);
  EXPECT_FALSE(d->saturated);
  EXPECT_EQ(d->sequence, 0x11);
  EXPECT_NEAR(d->u_m, 0.0123, 1e-12);
  EXPECT_NEAR(d->v_m, -0.0045, 1e-12);
  EXPECT_NEAR(d->normal_force_n, 1.5, 1e-12);
}

TEST(Tactile, NoContactZeroesTheLocation) {
  Tip t;
  t.finger = 0;
  t.u_m = 0.01;
  t.v_m = 0.01;
  t.normal_force_n = 0.02;
  const auto f = encode(t);
  ASSERT_TRUE(f);
  EXPECT_EQ(text(*f), "1C0#0000000000001400");
}

TEST(Tactile, ClampsAndFlagsSaturation) {
  Tip t;
  t.contact = true;
  t.normal_force_n = 100.0;
  t.u_m = 10.0;
  t.v_m = -10.0;
  const auto d = decode(*encode(t));
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->saturated);
  EXPECT_NEAR(d->normal_force_n, kMaxForceN, 1e-9);
  EXPECT_NEAR(d->u_m, 3.2767, 1e-9);
  EXPECT_NEAR(d->v_m, -3.2768, 1e-9);
  t.normal_force_n = -1.0;
  EXPECT_EQ(decode(*encode(t))->normal_force_n, 0.0);
  t.normal_force_n = std::nan("");
  EXPECT_EQ(encode(t).status(), Status::kInvalid);
  t.normal_force_n = 0;
  t.finger = 4;
  EXPECT_EQ(encode(t).status(), Status::kInvalid);
}

TEST(Tactile, RejectsReservedFlagsAndWrongFrames) {
  EXPECT_TRUE(decode(cansend("1C0#0700000000000000")));
  EXPECT_EQ(decode(cansend("1C0#0800000000000000")).status(), Status::kMalformed);
  EXPECT_EQ(decode(cansend("1C0#01000000000000")).status(), Status::kMalformed);
  EXPECT_EQ(decode(cansend("1D0#0100000000000000")).status(), Status::kMalformed);
  EXPECT_EQ(decode(cansend("1C0#R")).status(), Status::kMalformed);
}

TEST(Tactile, RandomRoundTrip) {
  std::mt19937 rng(70);
  std::uniform_real_distribution<double> loc(-0.03, 0.03);
  std::uniform_real_distribution<double> force(0.0, 60.0);
  for (int i = 0; i < 5000; ++i) {
    Tip t;
    t.device = static_cast<std::uint8_t>(rng() % 4);
    t.finger = static_cast<std::uint8_t>(rng() % 4);
    t.contact = (rng() & 1) != 0;
    t.fault = (rng() & 1) != 0;
    t.saturated = (rng() & 1) != 0;
    t.sequence = static_cast<std::uint8_t>(rng());
    t.u_m = loc(rng);
    t.v_m = loc(rng);
    t.normal_force_n = force(rng);
    const auto d = decode(*encode(t));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->device, t.device);
    EXPECT_EQ(d->finger, t.finger);
    EXPECT_EQ(d->contact, t.contact);
    EXPECT_EQ(d->fault, t.fault);
    EXPECT_EQ(d->saturated, t.saturated);
    EXPECT_EQ(d->sequence, t.sequence);
    EXPECT_LE(std::fabs(d->normal_force_n - t.normal_force_n), 0.5e-3 + 1e-12);
    if (t.contact) {
      EXPECT_LE(std::fabs(d->u_m - t.u_m), 0.5e-4 + 1e-12);
      EXPECT_LE(std::fabs(d->v_m - t.v_m), 0.5e-4 + 1e-12);
    } else {
      EXPECT_EQ(d->u_m, 0.0);
      EXPECT_EQ(d->v_m, 0.0);
    }
  }
}

}  // namespace
}  // namespace gk::proto::tactile
