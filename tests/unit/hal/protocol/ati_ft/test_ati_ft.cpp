// ATI/Schunk F/T: ids, gauge frames (big-endian), pairing, calibration data and the F/T conversion.
#include "hal/protocol/ati_ft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hal/protocol/smp.hpp"
#include "tests/unit/hal/protocol/proto_test_util.hpp"

namespace gk::proto::ati_ft {
namespace {

using test::cansend;
using test::text;

TEST(AtiFtIds, BaseShiftedByFourOrOpcode) {
  EXPECT_EQ(can_id(kDefaultBase, opcode::kReadGauges), 0x010u);
  EXPECT_EQ(can_id(kDefaultBase, opcode::kGauges2), 0x011u);
  EXPECT_EQ(can_id(kDefaultBase, opcode::kReset), 0x01Cu);
  EXPECT_EQ(can_id(0x7F, 0xF), 0x7FFu);
  EXPECT_TRUE(is_base_clear_of_smp(0x01));
  EXPECT_FALSE(is_base_clear_of_smp(0x50));  // 0x500..0x50F: SMP to-module
  EXPECT_FALSE(is_base_clear_of_smp(0x70));
  EXPECT_FALSE(is_base_clear_of_smp(0x30));  // SMP error impulses
  // The default base's 16 ids never equal the SMP ids of any module.
  for (std::uint8_t op = 0; op < 16; ++op) {
    const std::uint32_t id = can_id(kDefaultBase, op);
    for (int m = 0; m < 256; ++m) {
      const auto mod = static_cast<std::uint8_t>(m);
      EXPECT_NE(id, smp::to_module_id(mod));
      EXPECT_NE(id, smp::from_module_id(mod));
      EXPECT_NE(id, smp::error_id(mod));
    }
  }
}

TEST(AtiFtGauges, RequestAndTwoBigEndianReplies) {
  EXPECT_EQ(text(encode_read_gauges()), "010#");
  EXPECT_EQ(classify(cansend("010#"), kDefaultBase), Kind::kReadGaugesRequest);
  GaugeSample s;
  s.status = 0x0000;
  s.gauges = {100, -200, 300, -400, 0x1234, -32768};
  const GaugeFrames f = encode_gauges(s);
  EXPECT_EQ(text(f.first), "010#00000064012C1234");
  EXPECT_EQ(text(f.second), "011#FF38FE708000");
  EXPECT_EQ(classify(f.first, kDefaultBase), Kind::kGauges1);
  EXPECT_EQ(classify(f.second, kDefaultBase), Kind::kGauges2);
  const auto g1 = decode_gauges1(f.first);
  ASSERT_TRUE(g1);
  EXPECT_EQ(g1->even[0], 100);
  EXPECT_EQ(g1->even[1], 300);
  EXPECT_EQ(g1->even[2], 0x1234);
  const auto g2 = decode_gauges2(f.second);
  ASSERT_TRUE(g2);
  EXPECT_EQ(g2->odd[0], -200);
  EXPECT_EQ(g2->odd[2], -32768);
  EXPECT_FALSE(decode_gauges1(cansend("010#00000064012C12")));  // DLC 7
  EXPECT_FALSE(decode_gauges2(cansend("011#FF38FE7080")));
  EXPECT_FALSE(decode_gauges1(cansend("020#00000064012C1234")));  // another base
}

TEST(AtiFtGauges, AssemblerPairsFramesAndCountsOrphans) {
  GaugeAssembler a;
  GaugeSample s;
  s.status = status_bit::kAnyError | status_bit::kSupplyLow;
  s.gauges = {1, 2, 3, 4, 5, 6};
  const GaugeFrames f = encode_gauges(s);
  EXPECT_FALSE(a.feed(f.second));  // second part first: dropped
  EXPECT_EQ(a.orphan_second_parts(), 1u);
  EXPECT_FALSE(a.feed(f.first));
  EXPECT_FALSE(a.feed(encode_read_gauges()));  // requests are ignored
  EXPECT_TRUE(a.feed(f.second));
  EXPECT_EQ(a.sample().gauges, s.gauges);
  EXPECT_EQ(a.sample().status, s.status);
  EXPECT_TRUE(a.sample().status_error());
  EXPECT_FALSE(a.sample().saturated());
  EXPECT_FALSE(a.feed(f.second));  // no first part pending any more
  EXPECT_EQ(a.orphan_second_parts(), 2u);
  EXPECT_FALSE(a.feed(f.first));
  EXPECT_FALSE(a.feed(f.first));
  EXPECT_EQ(a.replaced_first_parts(), 1u);
}

TEST(AtiFtGauges, SaturationMarkers) {
  GaugeSample s;
  EXPECT_FALSE(s.saturated());
  s.gauges[3] = 32767;
  EXPECT_TRUE(s.saturated());
  s.gauges[3] = -32768;
  EXPECT_TRUE(s.saturated());
  s.gauges[3] = 32766;
  EXPECT_FALSE(s.saturated());
  Calibration cal;
  s.gauges[0] = 32767;
  EXPECT_EQ(compute_ft(cal, s, {}).status(), Status::kOutOfRange);
}

TEST(AtiFtCalibration, MatrixRowFrames) {
  const auto req = encode_read_matrix(3);
  ASSERT_TRUE(req);
  EXPECT_EQ(text(*req), "012#03");
  EXPECT_EQ(*decode_read_matrix(*req), 3);
  EXPECT_EQ(encode_read_matrix(6).status(), Status::kInvalid);
  const std::array<float, 6> row = {1.0f, -2.5f, 0.125f, 3.0e-3f, -1.0e4f, 42.0f};
  const MatrixRowFrames frames = encode_matrix_row(row);
  EXPECT_EQ(text(frames.frames[0]), "012#3F800000C0200000");  // big-endian floats
  EXPECT_EQ(frames.frames[1].id, 0x013u);
  EXPECT_EQ(frames.frames[2].id, 0x014u);
  std::array<float, 6> back{};
  for (const auto& f : frames.frames) {
    const auto p = decode_matrix_part(f);
    ASSERT_TRUE(p);
    back[2 * p->part] = p->values[0];
    back[2 * p->part + 1] = p->values[1];
  }
  EXPECT_EQ(back, row);
  EXPECT_FALSE(decode_matrix_part(*req));  // the DLC-1 request is not a part
}

TEST(AtiFtCalibration, CountsUnitsSerialFirmwareCalibrationReset) {
  const auto cpu = decode_counts_per_unit(encode_counts_per_unit({1000000, 1000}));
  ASSERT_TRUE(cpu);
  EXPECT_EQ(cpu->force, 1000000u);
  EXPECT_EQ(cpu->torque, 1000u);
  EXPECT_EQ(text(encode_counts_per_unit({1000000, 1000})), "017#000F4240000003E8");
  EXPECT_EQ(text(encode_read_counts_per_unit()), "017#");
  EXPECT_EQ(text(encode_unit_codes({2, 3})), "018#0203");
  EXPECT_EQ(decode_unit_codes(cansend("018#0203"))->torque, 3);
  EXPECT_EQ(text(encode_read_unit_codes()), "018#");
  const SerialNumber sn{'F', 'T', '1', '2', '3', '4', '5', '6'};
  EXPECT_EQ(*decode_serial(encode_serial(sn)), sn);
  EXPECT_EQ(text(encode_read_serial()), "015#");
  const auto fw = decode_firmware_version(encode_firmware_version({3, 7, 0x0102}));
  ASSERT_TRUE(fw);
  EXPECT_EQ(fw->major, 3);
  EXPECT_EQ(fw->minor, 7);
  EXPECT_EQ(fw->build, 0x0102);
  EXPECT_EQ(text(encode_set_active_calibration(1)), "016#01");
  EXPECT_EQ(*decode_active_calibration(cansend("016#01")), 1);
  EXPECT_EQ(text(encode_reset()), "01C#");
  EXPECT_EQ(classify(encode_reset(), kDefaultBase), Kind::kReset);
  EXPECT_EQ(classify(cansend("01C#00"), kDefaultBase), Kind::kUnknown);
  EXPECT_EQ(classify(cansend("01D#"), kDefaultBase), Kind::kUnknown);
}

TEST(AtiFtConversion, MatrixTimesBiasedGaugesOverCountsPerUnit) {
  Calibration cal;
  for (std::size_t i = 0; i < 6; ++i) cal.matrix[i][i] = 2.0f;
  cal.matrix[0][1] = 1.0f;
  cal.counts_per_unit = {100, 1000};
  GaugeSample s;
  s.gauges = {110, 20, 30, 1040, 50, 60};
  const std::array<std::int16_t, 6> bias = {10, 0, 0, 40, 0, 0};
  const auto w = compute_ft(cal, s, bias);
  ASSERT_TRUE(w);
  EXPECT_DOUBLE_EQ(w->force[0], (2.0 * 100 + 1.0 * 20) / 100);
  EXPECT_DOUBLE_EQ(w->force[1], 2.0 * 20 / 100);
  EXPECT_DOUBLE_EQ(w->force[2], 2.0 * 30 / 100);
  EXPECT_DOUBLE_EQ(w->torque[0], 2.0 * 1000 / 1000);
  EXPECT_DOUBLE_EQ(w->torque[2], 2.0 * 60 / 1000);
  // Unit codes convert to SI: lbf and lbf-in.
  cal.units = {static_cast<std::uint8_t>(ForceUnit::kLbf), static_cast<std::uint8_t>(TorqueUnit::kLbfIn)};
  const auto imperial = compute_ft(cal, s, bias);
  ASSERT_TRUE(imperial);
  EXPECT_NEAR(imperial->force[0], 2.2 * 4.4482216152605, 1e-12);
  EXPECT_NEAR(imperial->torque[0], 2.0 * 0.112984829027617, 1e-12);
  cal.units.force = 9;
  EXPECT_EQ(compute_ft(cal, s, bias).status(), Status::kUnsupported);
  cal.counts_per_unit.force = 0;
  EXPECT_EQ(compute_ft_raw(cal, s.gauges, bias).status(), Status::kInvalid);
}

TEST(AtiFtConversion, LinearInGaugesProperty) {
  std::mt19937 rng(0xF7);
  std::uniform_real_distribution<float> m(-5.0f, 5.0f);
  std::uniform_int_distribution<int> g(-20000, 20000);
  for (int trial = 0; trial < 200; ++trial) {
    Calibration cal;
    for (auto& row : cal.matrix)
      for (float& v : row) v = m(rng);
    cal.counts_per_unit = {static_cast<std::uint32_t>(1 + rng() % 100000),
                           static_cast<std::uint32_t>(1 + rng() % 100000)};
    std::array<std::int16_t, 6> a{}, b{}, sum{}, zero{};
    for (std::size_t j = 0; j < 6; ++j) {
      a[j] = static_cast<std::int16_t>(g(rng) / 2);
      b[j] = static_cast<std::int16_t>(g(rng) / 2);
      sum[j] = static_cast<std::int16_t>(a[j] + b[j]);
    }
    const auto wa = compute_ft_raw(cal, a, zero), wb = compute_ft_raw(cal, b, zero),
               ws = compute_ft_raw(cal, sum, zero);
    // Biasing by b is the same as subtracting b's wrench.
    const auto wsb = compute_ft_raw(cal, sum, b);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(ws->force[i], wa->force[i] + wb->force[i], 1e-6 * (1 + std::fabs(ws->force[i])));
      EXPECT_NEAR(wsb->force[i], wa->force[i], 1e-6 * (1 + std::fabs(wa->force[i])));
      EXPECT_NEAR(ws->torque[i], wa->torque[i] + wb->torque[i], 1e-6 * (1 + std::fabs(ws->torque[i])));
    }
  }
}

TEST(AtiFtGauges, RandomRoundTrip) {
  std::mt19937 rng(0xA7);
  for (int i = 0; i < 5000; ++i) {
    const auto base = static_cast<std::uint8_t>(rng() % 0x80);
    GaugeSample s;
    s.status = static_cast<std::uint16_t>(rng());
    for (auto& v : s.gauges) v = static_cast<std::int16_t>(rng());
    GaugeAssembler a(base);
    const GaugeFrames f = encode_gauges(s, base);
    EXPECT_FALSE(a.feed(f.first));
    ASSERT_TRUE(a.feed(f.second));
    EXPECT_EQ(a.sample().gauges, s.gauges);
    EXPECT_EQ(a.sample().status, s.status);
  }
}

}  // namespace
}  // namespace gk::proto::ati_ft
