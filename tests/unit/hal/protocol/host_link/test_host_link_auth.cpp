// Host-link authentication (hal/protocol/host_link_auth.hpp and the codec's trailer): a message decodes
// only under its key, any altered bit is refused even with a valid CRC, the freshness value travels
// authenticated, and the replay guard refuses another session and a counter that is not above the last.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <span>

#include "hal/protocol/byte_order.hpp"
#include "hal/protocol/host_link.hpp"

namespace gk::proto::host_link {
namespace {

using Buffer = std::array<std::uint8_t, kMaxMessageBytes>;

constexpr LinkKey kKeyA = {0x3c, 0x9a, 0x5e, 0x0f, 0x7b, 0x1d, 0x48, 0xc6,
                           0xa2, 0xe4, 0xf0, 0x8d, 0x59, 0xb7, 0x13, 0x6e};
constexpr LinkKey kKeyB = {0x3c, 0x9a, 0x5e, 0x0f, 0x7b, 0x1d, 0x48, 0xc6,
                           0xa2, 0xe4, 0xf0, 0x8d, 0x59, 0xb7, 0x13, 0x6f};  // one bit off

hal::GraspCommand grasp() {
  hal::GraspCommand g;
  g.id = 7;
  g.grasp.position_m = {0.4, 0.1, 0.2};
  g.pre_grasp.position_m = {0.4, 0.1, 0.3};
  g.opening_m = 0.06;
  g.force_limit_n = 40.0;
  return g;
}

std::size_t encode_grasp(Buffer& buf, const Freshness& f, const LinkKey& key) {
  const EncodeResult e = encode(Message{grasp()}, 3, f, key, buf);
  EXPECT_TRUE(e.ok());
  return e.bytes;
}

void fix_crc(Buffer& b, std::size_t n) {
  put_u16_le(&b[n - kCrcBytes], crc16_ccitt(std::span<const std::uint8_t>(b.data(), n - kCrcBytes)));
}

TEST(HostLinkAuth, FreshnessTravelsAuthenticated) {
  Buffer buf{};
  const std::size_t n = encode_grasp(buf, {0x12345678, 42}, kKeyA);
  EXPECT_EQ(n, kOverheadBytes + 85);
  Message out;
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf.data(), n), kKeyA, out);
  ASSERT_TRUE(d.ok()) << to_string(d.reject);
  EXPECT_EQ(d.header.freshness.session, 0x12345678u);
  EXPECT_EQ(d.header.freshness.counter, 42u);
  EXPECT_EQ(std::get<hal::GraspCommand>(out).id, 7u);
}

TEST(HostLinkAuth, WrongKeyIsRefused) {
  Buffer buf{};
  const std::size_t n = encode_grasp(buf, {1, 1}, kKeyA);
  Message out = hal::ResetCommand{0xABCD};
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), kKeyB, out).reject, Reject::kBadMac);
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), kDefaultKey, out).reject, Reject::kBadMac);
  EXPECT_EQ(std::get<hal::ResetCommand>(out).token, 0xABCDu);  // untouched
  EXPECT_TRUE(decode(std::span<const std::uint8_t>(buf.data(), n), kKeyA, out).ok());
}

// Every single-bit change of the authenticated bytes or the MAC, with the CRC made valid again (an attacker
// can always do that), is refused; payload, freshness and MAC changes as kBadMac.
TEST(HostLinkAuth, EveryBitFlipIsRefused) {
  Buffer good{};
  const std::size_t n = encode_grasp(good, {99, 5}, kKeyA);
  int bad_mac = 0;
  for (std::size_t bit = 0; bit < (n - kCrcBytes) * 8; ++bit) {
    Buffer b = good;
    b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    fix_crc(b, n);
    Message out = hal::ResetCommand{1};
    const DecodeResult d = decode(std::span<const std::uint8_t>(b.data(), n), kKeyA, out);
    ASSERT_FALSE(d.ok()) << "bit " << bit;
    ASSERT_TRUE(std::holds_alternative<hal::ResetCommand>(out));
    const std::size_t byte = bit / 8;
    if (byte == 0 || byte == 2 || byte == 3 || byte >= kHeaderBytes) {  // type, sequence, payload, trailer
      EXPECT_EQ(d.reject, Reject::kBadMac) << "bit " << bit;
      ++bad_mac;
    }
  }
  EXPECT_GT(bad_mac, 800);
}

// A message without a valid CRC is transmission damage, told apart from a forgery.
TEST(HostLinkAuth, DamageIsBadCrcNotBadMac) {
  Buffer b{};
  const std::size_t n = encode_grasp(b, {99, 5}, kKeyA);
  b[kHeaderBytes + 10] ^= 0x40;
  Message out;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(b.data(), n), kKeyA, out).reject, Reject::kBadCrc);
}

TEST(HostLinkAuth, HeartbeatRoundTrip) {
  Buffer buf{};
  const EncodeResult e = encode(Message{hal::Heartbeat{}}, 9, {5, 6}, kKeyA, buf);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e.bytes, kOverheadBytes);
  EXPECT_EQ(buf[0], static_cast<std::uint8_t>(MessageType::kHeartbeat));
  Message out;
  const DecodeResult d = decode(std::span<const std::uint8_t>(buf.data(), e.bytes), kKeyA, out);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(std::holds_alternative<hal::Heartbeat>(out));
  hal::HostCommand cmd;
  EXPECT_TRUE(to_command(out, cmd));
}

TEST(HostLinkAuth, StatusCarriesTheAuthenticationState) {
  hal::StatusReport s;
  s.session = 0xCAFE;
  s.host_counter = 17;
  s.rejected_bad_mac = 3;
  s.rejected_stale_counter = 4;
  s.rejected_wrong_session = 5;
  Buffer buf{};
  const EncodeResult e = encode(Message{s}, 0, {0xCAFE, 1}, kKeyA, buf);
  ASSERT_TRUE(e.ok());
  Message out;
  ASSERT_TRUE(decode(std::span<const std::uint8_t>(buf.data(), e.bytes), kKeyA, out).ok());
  const auto& r = std::get<hal::StatusReport>(out);
  EXPECT_EQ(r.session, 0xCAFEu);
  EXPECT_EQ(r.host_counter, 17u);
  EXPECT_EQ(r.rejected_bad_mac, 3u);
  EXPECT_EQ(r.rejected_stale_counter, 4u);
  EXPECT_EQ(r.rejected_wrong_session, 5u);
}

TEST(HostLinkAuth, ReplayGuardAcceptsOnlyIncreasingCountersOfItsSession) {
  ReplayGuard g(1000);
  EXPECT_EQ(g.accept({1000, 1}), Verdict::kFresh);
  EXPECT_EQ(g.accept({1000, 1}), Verdict::kStaleCounter);  // duplicate
  EXPECT_EQ(g.accept({1000, 5}), Verdict::kFresh);         // gaps are fine
  EXPECT_EQ(g.accept({1000, 4}), Verdict::kStaleCounter);  // older
  EXPECT_EQ(g.accept({1000, 0}), Verdict::kStaleCounter);
  EXPECT_EQ(g.accept({999, 6}), Verdict::kWrongSession);  // an earlier boot
  EXPECT_EQ(g.last_counter(), 5u);
  EXPECT_EQ(g.accept({1000, 0xFFFFFFFFu}), Verdict::kFresh);
  EXPECT_EQ(g.accept({1000, 0xFFFFFFFFu}), Verdict::kStaleCounter);  // exhausted: nothing more until a reboot
  EXPECT_EQ(g.session(), 1000u);
}

TEST(HostLinkAuth, KeyText) {
  LinkKey k{};
  ASSERT_TRUE(parse_key("3c9a5e0f7b1d48c6a2e4f08d59b7136e", k));
  EXPECT_EQ(k, kKeyA);
  ASSERT_TRUE(parse_key("3C9A5E0F7B1D48C6A2E4F08D59B7136F", k));
  EXPECT_EQ(k, kKeyB);
  const LinkKey before = k;
  EXPECT_FALSE(parse_key("3c9a5e0f7b1d48c6a2e4f08d59b7136", k));    // 31 digits
  EXPECT_FALSE(parse_key("3c9a5e0f7b1d48c6a2e4f08d59b7136e0", k));  // 33
  EXPECT_FALSE(parse_key("3c9a5e0f7b1d48c6a2e4f08d59b7136g", k));
  EXPECT_FALSE(parse_key("0x9a5e0f7b1d48c6a2e4f08d59b7136e", k));
  EXPECT_EQ(k, before);
  std::array<char, 33> text{};
  format_key(kKeyA, text);
  EXPECT_STREQ(text.data(), "3c9a5e0f7b1d48c6a2e4f08d59b7136e");
}

}  // namespace
}  // namespace gk::proto::host_link
