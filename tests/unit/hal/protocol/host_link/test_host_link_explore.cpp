// Host-link codec, exploration messages: every ExploreCommand mode and ExploreStatus round-trip with
// the documented sizes, fields of other modes stay off the wire, and malformed or out-of-range input is
// rejected with its reason (output untouched).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "hal/protocol/host_link.hpp"

namespace gk::proto::host_link {
namespace {

using Buffer = std::array<std::uint8_t, kMaxMessageBytes>;

void expect_near(const hal::Vec3& a, const hal::Vec3& b) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-6 * (1.0 + std::fabs(a[i])));
}

Message round_trip(const Message& in, std::size_t want_payload) {
  Buffer buf{};
  const EncodeResult e = encode(in, 4, {}, kDefaultKey, buf);
  EXPECT_TRUE(e.ok()) << to_string(e.reject);
  EXPECT_EQ(e.bytes, kOverheadBytes + want_payload);
  EXPECT_EQ(encoded_size(in), kOverheadBytes + want_payload);
  Message out = hal::ResetCommand{0xDEAD};
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf.data(), e.bytes), kDefaultKey, out);
  EXPECT_TRUE(d.ok()) << to_string(d.reject);
  EXPECT_EQ(d.header.type, type_of(in));
  return out;
}

hal::ExploreCommand start_command() {
  hal::ExploreCommand c;
  c.id = 11;
  c.mode = hal::ExploreMode::kStart;
  c.box.pose.position_m = {0.48, 0.09, 0.04};
  const double s = std::sqrt(0.5);
  c.box.pose.orientation_wxyz = {s, 0.0, 0.0, s};
  c.box.size_m = {0.1, 0.12, -0.08};  // negative passes the codec: the firmware names it (inverted)
  return c;
}

hal::ExploreCommand execute_command() {
  hal::ExploreCommand c;
  c.id = 12;
  c.mode = hal::ExploreMode::kExecute;
  for (std::size_t f = 0; f < hal::kHandFingers; ++f) {
    c.affordance.fingers[f].position_m = {0.45 + 0.01 * double(f), 0.13, 0.04};
    c.affordance.fingers[f].used = f != 2;
  }
  c.affordance.approach = {0.0, 0.0, -1.0};
  c.affordance.lift_height_m = 0.1;
  return c;
}

hal::ExploreStatus status() {
  hal::ExploreStatus s;
  s.time_ns = 5'000'000'123LL;
  s.command_id = 12;
  s.phase = hal::ExplorePhase::kLargeReconfiguration;
  s.outcome = hal::ExploreOutcome::kRejected;
  s.reason = hal::ExploreReason::kBoxInverted;
  s.contacts = 70000;
  s.contacts_sent = 123456;
  s.contacts_dropped = 17;
  s.small_reconfigurations = 9;
  s.large_reconfigurations = 2;
  s.attractors = 4096;
  s.fingers_in_contact = 0b1011;
  s.lift_height_m = 0.07;
  return s;
}

TEST(HostLinkExplore, AttractorModeRoundTripAndSize) {
  hal::ExploreCommand in;
  in.id = 3;
  in.count = 2;
  in.attractors_m[0] = {0.1, 0.2, 0.3};
  in.attractors_m[1] = {-0.1, 0.0, 0.5};
  in.affordance.lift_height_m = 99.0;  // another mode's field: not on the wire, not checked
  const auto out = std::get<hal::ExploreCommand>(round_trip(in, 6 + 24));
  EXPECT_EQ(out.mode, hal::ExploreMode::kAttractors);
  ASSERT_EQ(out.count, 2);
  expect_near(out.attractors_m[1], in.attractors_m[1]);
  EXPECT_EQ(out.affordance.lift_height_m, 0.0);
}

TEST(HostLinkExplore, StartModeRoundTrip) {
  const hal::ExploreCommand in = start_command();
  const auto out = std::get<hal::ExploreCommand>(round_trip(in, 45));
  EXPECT_EQ(out.id, 11u);
  EXPECT_EQ(out.mode, hal::ExploreMode::kStart);
  expect_near(out.box.pose.position_m, in.box.pose.position_m);
  expect_near(out.box.size_m, in.box.size_m);
  EXPECT_NEAR(out.box.pose.orientation_wxyz[3], in.box.pose.orientation_wxyz[3], 1e-7);
  EXPECT_EQ(out.count, 0);
}

TEST(HostLinkExplore, ExecuteAndStopRoundTrip) {
  const hal::ExploreCommand in = execute_command();
  const auto out = std::get<hal::ExploreCommand>(round_trip(in, 73));
  EXPECT_EQ(out.mode, hal::ExploreMode::kExecute);
  for (std::size_t f = 0; f < hal::kHandFingers; ++f) {
    expect_near(out.affordance.fingers[f].position_m, in.affordance.fingers[f].position_m);
    EXPECT_EQ(out.affordance.fingers[f].used, f != 2);
  }
  expect_near(out.affordance.approach, in.affordance.approach);
  EXPECT_NEAR(out.affordance.lift_height_m, 0.1, 1e-7);

  hal::ExploreCommand stop;
  stop.id = 13;
  stop.mode = hal::ExploreMode::kStop;
  stop.count = 200;  // ignored in stop mode
  const auto so = std::get<hal::ExploreCommand>(round_trip(stop, 5));
  EXPECT_EQ(so.mode, hal::ExploreMode::kStop);
  EXPECT_EQ(so.id, 13u);
}

TEST(HostLinkExplore, StatusRoundTrip) {
  const hal::ExploreStatus in = status();
  const Message m = round_trip(in, 38);
  EXPECT_EQ(type_of(m), MessageType::kExploreStatus);
  EXPECT_TRUE(is_firmware_to_host(MessageType::kExploreStatus));
  const auto out = std::get<hal::ExploreStatus>(m);
  EXPECT_EQ(out.time_ns, in.time_ns);
  EXPECT_EQ(out.command_id, 12u);
  EXPECT_EQ(out.phase, hal::ExplorePhase::kLargeReconfiguration);
  EXPECT_EQ(out.outcome, hal::ExploreOutcome::kRejected);
  EXPECT_EQ(out.reason, hal::ExploreReason::kBoxInverted);
  EXPECT_EQ(out.contacts, 70000u);
  EXPECT_EQ(out.contacts_sent, 123456u);
  EXPECT_EQ(out.contacts_dropped, 17u);
  EXPECT_EQ(out.small_reconfigurations, 9);
  EXPECT_EQ(out.large_reconfigurations, 2);
  EXPECT_EQ(out.attractors, 4096);
  EXPECT_EQ(out.fingers_in_contact, 0b1011);
  EXPECT_NEAR(out.lift_height_m, 0.07, 1e-7);
  hal::FirmwareReport rep;
  EXPECT_TRUE(to_report(m, rep));
  EXPECT_TRUE(std::holds_alternative<hal::ExploreStatus>(rep));
  EXPECT_EQ(type_of(to_message(rep)), MessageType::kExploreStatus);
}

TEST(HostLinkExplore, EncodeRefusesOutOfRange) {
  Buffer buf{};
  hal::ExploreCommand c = execute_command();
  c.affordance.approach = {0.0, 0.0, -0.5};
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kBadValue);
  c = execute_command();
  c.affordance.lift_height_m = -0.01;
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kBadValue);
  c.affordance.lift_height_m = 1.5;
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kBadValue);
  c = execute_command();
  c.affordance.fingers[3].position_m[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kNotFinite);
  c = start_command();
  c.box.pose.orientation_wxyz = {0.5, 0.0, 0.0, 0.0};
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kBadValue);
  c = start_command();
  c.box.size_m[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kNotFinite);
  c = start_command();
  c.mode = static_cast<hal::ExploreMode>(4);
  EXPECT_EQ(encode(Message{c}, 0, {}, kDefaultKey, buf).reject, Reject::kBadEnum);
  hal::ExploreStatus s = status();
  s.reason = static_cast<hal::ExploreReason>(hal::kExploreReasonCount);
  EXPECT_EQ(encode(Message{s}, 0, {}, kDefaultKey, buf).reject, Reject::kBadEnum);
  s = status();
  s.fingers_in_contact = 0x10;
  EXPECT_EQ(encode(Message{s}, 0, {}, kDefaultKey, buf).reject, Reject::kBadValue);
}

// Encodes `in`, lets `mutate` change payload bytes (MAC and CRC resealed afterwards), expects `want`, output
// untouched.
template <typename F>
void expect_reject(const Message& in, Reject want, F mutate) {
  Buffer buf{};
  const EncodeResult e = encode(in, 1, {}, kDefaultKey, buf);
  ASSERT_TRUE(e.ok());
  std::size_t n = e.bytes;
  mutate(buf, n);
  seal(std::span<std::uint8_t>(buf.data(), n), kDefaultKey);
  Message out = hal::ResetCommand{0xABCD};
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf.data(), n), kDefaultKey, out);
  EXPECT_EQ(d.reject, want) << to_string(d.reject);
  ASSERT_TRUE(std::holds_alternative<hal::ResetCommand>(out));
}

void set_u16(Buffer& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v & 0xFF);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_f32(Buffer& b, std::size_t at, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(u >> (8 * i));
}

constexpr std::size_t kMode = kHeaderBytes + 4;

TEST(HostLinkExplore, DecodeRejectsEachMalformation) {
  const Message start{start_command()};
  const Message exec{execute_command()};
  // Unknown mode.
  expect_reject(start, Reject::kBadEnum, [](Buffer& b, std::size_t&) { b[kMode] = 7; });
  // A start payload relabelled as execute / stop: wrong size for the mode.
  expect_reject(start, Reject::kBadPayloadSize, [](Buffer& b, std::size_t&) { b[kMode] = 2; });
  expect_reject(start, Reject::kBadPayloadSize, [](Buffer& b, std::size_t&) { b[kMode] = 3; });
  // Truncated start (header length and byte count agree, payload too short for the mode).
  expect_reject(start, Reject::kBadPayloadSize, [](Buffer& b, std::size_t& n) {
    n -= 4;
    set_u16(b, 4, static_cast<std::uint16_t>(n - kOverheadBytes));
  });
  // A used flag other than 0/1.
  expect_reject(exec, Reject::kBadEnum, [](Buffer& b, std::size_t&) { b[kMode + 1 + 12] = 2; });
  // Lift above 1 m, non-unit approach.
  expect_reject(exec, Reject::kBadValue,
                [](Buffer& b, std::size_t&) { put_f32(b, kMode + 1 + 52 + 12, 2.0f); });
  expect_reject(exec, Reject::kBadValue,
                [](Buffer& b, std::size_t&) { put_f32(b, kMode + 1 + 52 + 8, -0.2f); });
  // Attractor count over capacity, and a count that disagrees with the size.
  hal::ExploreCommand a;
  a.count = 1;
  expect_reject(Message{a}, Reject::kCountTooLarge, [](Buffer& b, std::size_t&) { b[kMode + 1] = 33; });
  expect_reject(Message{a}, Reject::kBadPayloadSize, [](Buffer& b, std::size_t&) { b[kMode + 1] = 2; });
  // Status: phase out of range.
  expect_reject(Message{status()}, Reject::kBadEnum,
                [](Buffer& b, std::size_t&) { b[kHeaderBytes + 12] = 9; });
}

}  // namespace
}  // namespace gk::proto::host_link
