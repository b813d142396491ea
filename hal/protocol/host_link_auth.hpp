#pragma once
// Authentication of host-link messages, in the manner of AUTOSAR SecOC: every message carries a
// freshness value (the firmware's boot session and a per-sender counter) and a MAC over the whole
// message, so a receiver refuses forgeries (no key), corrupted or altered messages, and replays (an old
// session or a counter it has already seen). docs/can-protocol.md has the threat model and its limits.
//
//   MAC = SipHash-2-4(key, type .. counter): the full 64 bits, over every byte before the MAC field
//   (header, payload, session, counter). 64 rather than 32 bits: the trailer cost is 4 bytes more per
//   ISO-TP message (the messages are already multi-frame), and one forgery attempt succeeds with
//   probability 2^-64 instead of 2^-32 (2^32 attempts are a few days of a flooded 1 Mbit/s bus).
//   Session: a 32-bit value the firmware picks per boot and announces in its StatusReport. The host uses
//   the session of the newest authenticated StatusReport; commands of another session are refused.
//   Counter: u32, per sender and session; a receiver accepts only counter > the last one it accepted.
//
// Pure functions and a small value type; no allocation, no I/O, no clock. Real-time safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hal/protocol/siphash.hpp"

namespace gk::proto::host_link {

using LinkKey = SipKey;  // 128-bit key shared by the firmware and its hosts (params host.key)

// The key of a cell that configures none ("gripkit-dev-key!" in ASCII). It is public: it authenticates
// nothing against an attacker and is only for the simulator and development benches.
inline constexpr LinkKey kDefaultKey = {0x67, 0x72, 0x69, 0x70, 0x6b, 0x69, 0x74, 0x2d,
                                        0x64, 0x65, 0x76, 0x2d, 0x6b, 0x65, 0x79, 0x21};

// Parses exactly 32 hex digits (either case; no prefix, no separators), byte 0 first. False (and `out`
// unchanged) otherwise.
bool parse_key(std::string_view hex, LinkKey& out);
// Writes the 32 lower-case hex digits and a terminating NUL.
void format_key(const LinkKey& key, std::span<char, 33> out);

// The 64-bit MAC of `bytes` under `key` (SipHash-2-4).
std::uint64_t mac(const LinkKey& key, std::span<const std::uint8_t> bytes);

struct Freshness {
  std::uint32_t session = 0;  // the firmware's boot session
  std::uint32_t counter = 0;  // the sender's message counter in that session (first message: 1)
};

enum class Verdict : std::uint8_t {
  kFresh = 0,
  kWrongSession,  // authenticated under another session (a replay from an earlier boot)
  kStaleCounter,  // counter <= the last accepted one (a replay within this boot, or a duplicate)
};
const char* to_string(Verdict v);

// The receiver's freshness state of one sender: its session and the last counter it accepted.
class ReplayGuard {
 public:
  explicit ReplayGuard(std::uint32_t session = 0) : session_(session) {}
  Verdict check(const Freshness& f) const;
  // check(), and on kFresh records f.counter as the last accepted one.
  Verdict accept(const Freshness& f);
  std::uint32_t session() const { return session_; }
  std::uint32_t last_counter() const { return last_counter_; }

 private:
  std::uint32_t session_ = 0;
  std::uint32_t last_counter_ = 0;
};

}  // namespace gk::proto::host_link
