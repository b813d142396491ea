// Host-link codec: every message type round-trips, and each kind of malformed input is rejected
// with its own reason while leaving the output untouched.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "hal/protocol/host_link.hpp"

namespace gk::proto::host_link {
namespace {

using Buffer = std::array<std::uint8_t, kMaxMessageBytes>;

hal::Pose pose(double x, double y, double z) {
  hal::Pose p;
  p.position_m = {x, y, z};
  const double s = std::sqrt(0.5);
  p.orientation_wxyz = {s, 0.0, s, 0.0};
  return p;
}

hal::GraspCommand grasp() {
  hal::GraspCommand g;
  g.id = 77;
  g.pre_grasp = pose(0.5, 0.1, 0.4);
  g.grasp = pose(0.5, 0.1, 0.25);
  g.approach = {0.0, 0.0, -1.0};
  g.opening_m = 0.06;
  g.force_limit_n = 40.0;
  g.lift_height_m = 0.1;
  g.type = hal::GraspType::kPinch;
  return g;
}

hal::ContactStream contacts(std::uint8_t n) {
  hal::ContactStream c;
  c.count = n;
  for (std::uint8_t i = 0; i < n; ++i) {
    c.contacts[i].position_m = {0.1 * i, -0.25, 0.5};
    c.contacts[i].normal = {0.0, 1.0, 0.0};
    c.contacts[i].normal_force_n = 1.5 + i;
    c.contacts[i].fingertip = static_cast<std::uint8_t>(i % 4);
    c.contacts[i].time_ns = 1'000'000'000'123LL + i;
  }
  return c;
}

// Float32 on the wire: compare within float precision.
void expect_near(const hal::Vec3& a, const hal::Vec3& b) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-6 * (1.0 + std::fabs(a[i])));
}

Message round_trip(const Message& in, std::uint16_t seq = 9) {
  Buffer buf{};
  const EncodeResult e = encode(in, seq, {}, kDefaultKey, buf);
  EXPECT_TRUE(e.ok()) << to_string(e.reject);
  EXPECT_EQ(e.bytes, encoded_size(in));
  Message out = hal::ResetCommand{0xDEAD};
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf.data(), e.bytes), kDefaultKey, out);
  EXPECT_TRUE(d.ok()) << to_string(d.reject);
  EXPECT_EQ(d.header.sequence, seq);
  EXPECT_EQ(d.header.type, type_of(in));
  EXPECT_EQ(out.index(), in.index());
  return out;
}

TEST(HostLinkCodec, CrcCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc16_ccitt(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s), 9)), 0x29B1);
}

TEST(HostLinkCodec, GraspRoundTrip) {
  const hal::GraspCommand in = grasp();
  const Message m = round_trip(in);
  const auto& out = std::get<hal::GraspCommand>(m);
  EXPECT_EQ(out.id, 77u);
  expect_near(out.grasp.position_m, in.grasp.position_m);
  expect_near(out.approach, in.approach);
  EXPECT_NEAR(out.pre_grasp.orientation_wxyz[2], in.pre_grasp.orientation_wxyz[2], 1e-7);
  EXPECT_NEAR(out.opening_m, 0.06, 1e-7);
  EXPECT_NEAR(out.force_limit_n, 40.0, 1e-6);
  EXPECT_NEAR(out.lift_height_m, 0.1, 1e-7);
  EXPECT_EQ(out.type, hal::GraspType::kPinch);
  EXPECT_EQ(encoded_size(in), kOverheadBytes + 85);
}

TEST(HostLinkCodec, ExploreRoundTripAndCapacity) {
  hal::ExploreCommand in;
  in.id = 3;
  in.count = static_cast<std::uint8_t>(hal::kMaxAttractors);
  for (std::size_t i = 0; i < hal::kMaxAttractors; ++i) in.attractors_m[i] = {0.01 * double(i), 0.2, -0.3};
  const auto out = std::get<hal::ExploreCommand>(round_trip(in));
  ASSERT_EQ(out.count, hal::kMaxAttractors);
  expect_near(out.attractors_m[31], in.attractors_m[31]);
  in.count = static_cast<std::uint8_t>(hal::kMaxAttractors + 1);
  Buffer buf{};
  EXPECT_EQ(encode(in, 0, {}, kDefaultKey, buf).reject, Reject::kCountTooLarge);
}

TEST(HostLinkCodec, VisionResetStatusTelemetryFaultRoundTrip) {
  hal::VisionMeasurement v;
  v.capture_time_ns = -5;  // times are signed; a host clock mapping may be early
  v.hand = pose(0.1, 0.2, 0.3);
  v.target = pose(0.4, 0.5, 0.6);
  v.quality = 0.8;
  const auto vo = std::get<hal::VisionMeasurement>(round_trip(v));
  EXPECT_EQ(vo.capture_time_ns, -5);
  expect_near(vo.target.position_m, v.target.position_m);
  EXPECT_NEAR(vo.quality, 0.8, 1e-7);

  EXPECT_EQ(std::get<hal::ResetCommand>(round_trip(hal::ResetCommand{0xCAFEF00D})).token, 0xCAFEF00Du);

  hal::StatusReport s;
  s.time_ns = 123'456'789'012LL;
  s.command_id = 5;
  s.phase = hal::SequencerPhase::kLift;
  s.outcome = hal::GraspOutcome::kBlocked;
  s.active_faults = 2;
  s.first_fault_code = 0x0103;
  s.reason = hal::GraspReason::kObjectLost;
  s.lift_height_m = 0.05;
  const auto so = std::get<hal::StatusReport>(round_trip(s));
  EXPECT_EQ(so.time_ns, s.time_ns);
  EXPECT_EQ(so.phase, hal::SequencerPhase::kLift);
  EXPECT_EQ(so.outcome, hal::GraspOutcome::kBlocked);
  EXPECT_EQ(so.active_faults, 2);
  EXPECT_EQ(so.first_fault_code, 0x0103);
  EXPECT_EQ(so.reason, hal::GraspReason::kObjectLost);
  EXPECT_NEAR(so.lift_height_m, 0.05, 1e-7);

  hal::Telemetry t;
  t.time_ns = 42;
  t.arm_position_rad = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  t.gripper_opening_m = 0.03;
  t.gripper_force_n = 12.0;
  t.wrench.force_n = {1.0, 2.0, -3.0};
  t.wrench.torque_n_m = {0.1, 0.2, 0.3};
  const auto to = std::get<hal::Telemetry>(round_trip(t));
  EXPECT_NEAR(to.arm_position_rad[5], -0.6, 1e-7);
  expect_near(to.wrench.force_n, t.wrench.force_n);
  expect_near(to.wrench.torque_n_m, t.wrench.torque_n_m);

  hal::FaultReport f;
  f.code = 0x0201;
  f.device = hal::DeviceId::kArm;
  f.detail = 4;
  f.device_error = 0x8611;
  f.time_ns = 99;
  const auto fo = std::get<hal::FaultReport>(round_trip(f));
  EXPECT_EQ(fo.code, 0x0201);
  EXPECT_EQ(fo.device, hal::DeviceId::kArm);
  EXPECT_EQ(fo.detail, 4);
  EXPECT_EQ(fo.device_error, 0x8611);
  EXPECT_EQ(fo.time_ns, 99);
}

TEST(HostLinkCodec, ContactStreamFullBatchFitsMaximum) {
  const hal::ContactStream in = contacts(static_cast<std::uint8_t>(hal::kMaxContactsPerBatch));
  EXPECT_EQ(encoded_size(in), kMaxMessageBytes);
  const auto out = std::get<hal::ContactStream>(round_trip(in));
  ASSERT_EQ(out.count, hal::kMaxContactsPerBatch);
  EXPECT_EQ(out.contacts[15].fingertip, 3);
  EXPECT_EQ(out.contacts[15].time_ns, in.contacts[15].time_ns);
  EXPECT_NEAR(out.contacts[15].normal_force_n, 16.5, 1e-6);
  const auto empty = std::get<hal::ContactStream>(round_trip(contacts(0)));
  EXPECT_EQ(empty.count, 0);
}

TEST(HostLinkCodec, DirectionConversions) {
  hal::HostCommand cmd;
  EXPECT_TRUE(to_command(Message{grasp()}, cmd));
  EXPECT_FALSE(to_command(Message{hal::StatusReport{}}, cmd));
  hal::FirmwareReport rep;
  EXPECT_TRUE(to_report(Message{hal::FaultReport{}}, rep));
  EXPECT_FALSE(to_report(Message{hal::ResetCommand{}}, rep));
  EXPECT_TRUE(is_firmware_to_host(type_of(to_message(rep))));
  EXPECT_FALSE(is_firmware_to_host(type_of(to_message(cmd))));
}

// Encodes a valid grasp, lets `mutate` damage it (MAC and CRC resealed unless fix_crc is false), and expects
// `want` with the output untouched.
template <typename F>
void expect_reject(Reject want, F mutate, bool fix_crc = true) {
  Buffer buf{};
  const EncodeResult e = encode(Message{grasp()}, 1, {}, kDefaultKey, buf);
  ASSERT_TRUE(e.ok());
  std::size_t n = e.bytes;
  mutate(buf, n);
  if (fix_crc) seal(std::span<std::uint8_t>(buf.data(), n), kDefaultKey);
  Message out = hal::ResetCommand{0xABCD};
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf.data(), n), kDefaultKey, out);
  EXPECT_EQ(d.reject, want) << to_string(d.reject);
  ASSERT_TRUE(std::holds_alternative<hal::ResetCommand>(out));
  EXPECT_EQ(std::get<hal::ResetCommand>(out).token, 0xABCDu);
}

void put_f32(Buffer& b, std::size_t at, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(u >> (8 * i));
}

constexpr std::size_t kGraspPayload = kHeaderBytes;        // payload offset
constexpr std::size_t kPreQuatW = kGraspPayload + 4 + 12;  // pre_grasp orientation w
constexpr std::size_t kOpening = kGraspPayload + 4 + 2 * kPoseBytes + 12;
constexpr std::size_t kTypeByte = kGraspPayload + 84;

TEST(HostLinkCodec, RejectsEachMalformation) {
  expect_reject(
      Reject::kTooShort, [](Buffer&, std::size_t& n) { n = 7; }, false);
  expect_reject(Reject::kBadVersion, [](Buffer& b, std::size_t&) { b[1] = 1; });
  expect_reject(Reject::kUnknownType, [](Buffer& b, std::size_t&) { b[0] = 0x7F; });
  expect_reject(Reject::kLengthMismatch, [](Buffer&, std::size_t& n) { n -= 1; });
  expect_reject(
      Reject::kBadCrc, [](Buffer& b, std::size_t&) { b[kOpening] ^= 0x01; }, false);
  // A Reset header over a grasp payload: CRC fine, size wrong for the type.
  expect_reject(Reject::kBadPayloadSize, [](Buffer& b, std::size_t&) { b[0] = 0x04; });
  expect_reject(Reject::kNotFinite, [](Buffer& b, std::size_t&) {
    put_f32(b, kOpening, std::numeric_limits<float>::quiet_NaN());
  });
  expect_reject(Reject::kBadValue, [](Buffer& b, std::size_t&) { put_f32(b, kOpening, -0.01f); });
  expect_reject(Reject::kBadValue, [](Buffer& b, std::size_t&) { put_f32(b, kPreQuatW, 0.0f); });
  expect_reject(Reject::kBadEnum, [](Buffer& b, std::size_t&) { b[kTypeByte] = 3; });
}

TEST(HostLinkCodec, RejectsCountOverCapacity) {
  Buffer buf{};
  const EncodeResult e = encode(Message{contacts(1)}, 0, {}, kDefaultKey, buf);
  ASSERT_TRUE(e.ok());
  buf[kHeaderBytes] = 17;  // count byte
  seal(std::span<std::uint8_t>(buf.data(), e.bytes), kDefaultKey);
  Message out;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), e.bytes), kDefaultKey, out).reject,
            Reject::kCountTooLarge);
}

TEST(HostLinkCodec, EncodeRefusesBadValuesAndSmallBuffers) {
  Buffer buf{};
  hal::GraspCommand g = grasp();
  g.approach = {0.0, 0.0, -2.0};
  EXPECT_EQ(encode(Message{g}, 0, {}, kDefaultKey, buf).reject, Reject::kBadValue);
  g = grasp();
  g.force_limit_n = std::numeric_limits<double>::infinity();
  EXPECT_EQ(encode(Message{g}, 0, {}, kDefaultKey, buf).reject, Reject::kNotFinite);
  g.force_limit_n = 1e40;  // beyond float range
  EXPECT_EQ(encode(Message{g}, 0, {}, kDefaultKey, buf).reject, Reject::kNotFinite);
  hal::StatusReport s;
  s.phase = static_cast<hal::SequencerPhase>(200);
  EXPECT_EQ(encode(Message{s}, 0, {}, kDefaultKey, buf).reject, Reject::kBadEnum);
  s.phase = hal::SequencerPhase::kIdle;
  s.reason = static_cast<hal::GraspReason>(hal::kGraspReasonCount);
  EXPECT_EQ(encode(Message{s}, 0, {}, kDefaultKey, buf).reject, Reject::kBadEnum);
  std::array<std::uint8_t, kOverheadBytes + 4> small{};
  EXPECT_EQ(encode(Message{grasp()}, 0, {}, kDefaultKey, small).reject, Reject::kBufferTooSmall);
  EXPECT_TRUE(encode(Message{hal::ResetCommand{}}, 0, {}, kDefaultKey, small).ok());
}

}  // namespace
}  // namespace gk::proto::host_link
