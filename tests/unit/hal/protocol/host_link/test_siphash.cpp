// SipHash-2-4 (hal/protocol/siphash.hpp) against the reference vectors of the SipHash paper's
// implementation (key 00 01 .. 0f, message 00 01 .. n-1 for n = 0..63, output little-endian) and, when
// the build found libsodium (a test-only dependency), against crypto_shorthash_siphash24 on every
// reference length and on random keys and messages.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "hal/protocol/siphash.hpp"

#if GK_HAVE_LIBSODIUM
#include <sodium.h>
#endif

namespace gk::proto {
namespace {

SipKey reference_key() {
  SipKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
  return k;
}

std::uint64_t le64(const std::array<std::uint8_t, 8>& b) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[static_cast<std::size_t>(i)];
  return v;
}

struct Vector {
  std::size_t length;
  std::array<std::uint8_t, 8> out;
};

// A subset of the 64 official vectors: lengths 0..17 (every tail length, one and two whole words) and 63.
constexpr Vector kVectors[] = {
    {0, {0x31, 0x0e, 0x0e, 0xdd, 0x47, 0xdb, 0x6f, 0x72}},
    {1, {0xfd, 0x67, 0xdc, 0x93, 0xc5, 0x39, 0xf8, 0x74}},
    {2, {0x5a, 0x4f, 0xa9, 0xd9, 0x09, 0x80, 0x6c, 0x0d}},
    {3, {0x2d, 0x7e, 0xfb, 0xd7, 0x96, 0x66, 0x67, 0x85}},
    {4, {0xb7, 0x87, 0x71, 0x27, 0xe0, 0x94, 0x27, 0xcf}},
    {5, {0x8d, 0xa6, 0x99, 0xcd, 0x64, 0x55, 0x76, 0x18}},
    {6, {0xce, 0xe3, 0xfe, 0x58, 0x6e, 0x46, 0xc9, 0xcb}},
    {7, {0x37, 0xd1, 0x01, 0x8b, 0xf5, 0x00, 0x02, 0xab}},
    {8, {0x62, 0x24, 0x93, 0x9a, 0x79, 0xf5, 0xf5, 0x93}},
    {9, {0xb0, 0xe4, 0xa9, 0x0b, 0xdf, 0x82, 0x00, 0x9e}},
    {10, {0xf3, 0xb9, 0xdd, 0x94, 0xc5, 0xbb, 0x5d, 0x7a}},
    {11, {0xa7, 0xad, 0x6b, 0x22, 0x46, 0x2f, 0xb3, 0xf4}},
    {12, {0xfb, 0xe5, 0x0e, 0x86, 0xbc, 0x8f, 0x1e, 0x75}},
    {13, {0x90, 0x3d, 0x84, 0xc0, 0x27, 0x56, 0xea, 0x14}},
    {14, {0xee, 0xf2, 0x7a, 0x8e, 0x90, 0xca, 0x23, 0xf7}},
    {15, {0xe5, 0x45, 0xbe, 0x49, 0x61, 0xca, 0x29, 0xa1}},
    {16, {0xdb, 0x9b, 0xc2, 0x57, 0x7f, 0xcc, 0x2a, 0x3f}},
    {17, {0x94, 0x47, 0xbe, 0x2c, 0xf5, 0xe9, 0x9a, 0x69}},
    {63, {0x72, 0x45, 0x06, 0xeb, 0x4c, 0x32, 0x8a, 0x95}},
};

TEST(SipHash24, ReferenceVectors) {
  std::vector<std::uint8_t> msg(64);
  for (std::size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<std::uint8_t>(i);
  for (const Vector& v : kVectors) {
    EXPECT_EQ(siphash24(reference_key(), std::span<const std::uint8_t>(msg.data(), v.length)), le64(v.out))
        << "length " << v.length;
  }
}

// The paper's worked example: 15 bytes 00..0e -> a129ca6149be45e5.
TEST(SipHash24, PaperExample) {
  std::array<std::uint8_t, 15> msg{};
  for (std::size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(siphash24(reference_key(), msg), 0xa129ca6149be45e5ULL);
}

TEST(SipHash24, EveryKeyAndMessageBitMatters) {
  std::array<std::uint8_t, 24> msg{};
  const std::uint64_t base = siphash24(reference_key(), msg);
  for (std::size_t bit = 0; bit < msg.size() * 8; ++bit) {
    auto m = msg;
    m[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_NE(siphash24(reference_key(), m), base) << "message bit " << bit;
  }
  for (std::size_t bit = 0; bit < 128; ++bit) {
    SipKey k = reference_key();
    k[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_NE(siphash24(k, msg), base) << "key bit " << bit;
  }
}

#if GK_HAVE_LIBSODIUM
std::uint64_t sodium_siphash(const SipKey& key, std::span<const std::uint8_t> msg) {
  std::array<std::uint8_t, crypto_shorthash_siphash24_BYTES> out{};
  crypto_shorthash_siphash24(out.data(), msg.data(), msg.size(), key.data());
  return le64(out);
}

TEST(SipHash24, MatchesLibsodiumOnAllReferenceLengths) {
  ASSERT_GE(sodium_init(), 0);
  std::vector<std::uint8_t> msg(64);
  for (std::size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<std::uint8_t>(i);
  for (std::size_t n = 0; n < msg.size(); ++n) {
    const std::span<const std::uint8_t> m(msg.data(), n);
    EXPECT_EQ(siphash24(reference_key(), m), sodium_siphash(reference_key(), m)) << "length " << n;
  }
}

TEST(SipHash24, MatchesLibsodiumOnRandomInputs) {
  ASSERT_GE(sodium_init(), 0);
  std::mt19937_64 rng(0x5eed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(0, 700);  // up to a whole host-link message and more
  for (int trial = 0; trial < 2000; ++trial) {
    SipKey key{};
    for (auto& b : key) b = static_cast<std::uint8_t>(byte(rng));
    std::vector<std::uint8_t> msg(length(rng));
    for (auto& b : msg) b = static_cast<std::uint8_t>(byte(rng));
    ASSERT_EQ(siphash24(key, msg), sodium_siphash(key, msg))
        << "trial " << trial << ", " << msg.size() << " bytes";
  }
}
#else
TEST(SipHash24, MatchesLibsodium) {
  GTEST_SKIP() << "libsodium-dev not installed (test-only reference)";
}
#endif

}  // namespace
}  // namespace gk::proto
