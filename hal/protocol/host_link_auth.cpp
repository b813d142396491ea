#include "hal/protocol/host_link_auth.hpp"

namespace gk::proto::host_link {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

bool parse_key(std::string_view hex, LinkKey& out) {
  if (hex.size() != 2 * out.size()) return false;
  LinkKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) {
    const int hi = hex_value(hex[2 * i]);
    const int lo = hex_value(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return false;
    k[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  out = k;
  return true;
}

void format_key(const LinkKey& key, std::span<char, 33> out) {
  constexpr char kDigits[] = "0123456789abcdef";
  for (std::size_t i = 0; i < key.size(); ++i) {
    out[2 * i] = kDigits[key[i] >> 4];
    out[2 * i + 1] = kDigits[key[i] & 0x0F];
  }
  out[32] = '\0';
}

std::uint64_t mac(const LinkKey& key, std::span<const std::uint8_t> bytes) {
  return siphash24(key, bytes);
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kFresh:
      return "fresh";
    case Verdict::kWrongSession:
      return "wrong session";
    case Verdict::kStaleCounter:
      return "stale counter";
  }
  return "unknown";
}

Verdict ReplayGuard::check(const Freshness& f) const {
  if (f.session != session_) return Verdict::kWrongSession;
  if (f.counter <= last_counter_) return Verdict::kStaleCounter;
  return Verdict::kFresh;
}

Verdict ReplayGuard::accept(const Freshness& f) {
  const Verdict v = check(f);
  if (v == Verdict::kFresh) last_counter_ = f.counter;
  return v;
}

}  // namespace gk::proto::host_link
