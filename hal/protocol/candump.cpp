#include "hal/protocol/candump.hpp"

#include <cstdint>
#include <limits>

#include "hal/base/check.hpp"

namespace gk::proto {
namespace {

using hal::CanFrame;

constexpr char kHexDigits[] = "0123456789ABCDEF";
constexpr std::uint32_t kEffFlag = 0x80000000;
constexpr std::uint32_t kRtrFlag = 0x40000000;

constexpr int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

constexpr bool is_blank(char c) {
  return c == ' ' || c == '\t';
}
// Printable, non-blank ASCII: what an interface name may contain.
constexpr bool is_name_char(char c) {
  return c > ' ' && c < 0x7F;
}

Status fail(ParseError* error, const char* reason, Status status = Status::kMalformed) {
  if (error != nullptr) {
    error->status = status;
    error->reason = reason;
  }
  return status;
}

constexpr const char* kRawDlcUnsupported = "raw DLC suffix '_' (len8_dlc) is not supported";

// Parses hex byte pairs with optional '.' separators into f.data; sets f.len.
Status parse_data(std::string_view s, std::size_t max_len, const char* too_long, CanFrame& f,
                  ParseError* error) {
  std::size_t i = 0;
  std::size_t n = 0;
  while (true) {
    if (i < s.size() && s[i] == '.') ++i;  // optional separator before each byte (and at the end)
    if (i >= s.size()) break;
    const char c = s[i];
    if (c == '_') return fail(error, kRawDlcUnsupported, Status::kUnsupported);
    const int hi = hex_value(c);
    if (hi < 0) return fail(error, c == '.' ? "empty data byte between dots" : "invalid hex digit in data");
    if (i + 1 >= s.size()) return fail(error, "data has an odd number of hex digits");
    const char c2 = s[i + 1];
    const int lo = hex_value(c2);
    if (lo < 0) {
      if (c2 == '.' || c2 == '_') return fail(error, "data has an odd number of hex digits");
      return fail(error, "invalid hex digit in data");
    }
    if (n == max_len) return fail(error, too_long);
    f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  f.len = static_cast<std::uint8_t>(n);
  return Status::kOk;
}

char* put_hex(char* p, std::uint32_t v, int digits) {
  for (int k = digits - 1; k >= 0; --k) {
    *p++ = kHexDigits[(v >> (4 * k)) & 0xF];
  }
  return p;
}

// Writes v in decimal, zero-padded to at least `width` digits. Returns the end.
char* put_decimal(char* p, std::uint64_t v, int width) {
  char tmp[20];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + static_cast<int>(v % 10));
    v /= 10;
  } while (v != 0);
  while (n < width) tmp[n++] = '0';
  while (n > 0) *p++ = tmp[--n];
  return p;
}

std::size_t decimal_digits(std::uint64_t v, std::size_t width) {
  std::size_t n = 1;
  while (v >= 10) {
    v /= 10;
    ++n;
  }
  return n < width ? width : n;
}

// Characters format_frame needs for `f`, or 0 when the frame has no exact text form.
std::size_t frame_text_length(const CanFrame& f) {
  if (!hal::is_well_formed(f)) return 0;
  if (f.error && (f.extended || f.rtr || f.id > hal::kEffMask)) return 0;
  std::size_t n = (f.extended || f.error) ? 9 : 4;  // id + '#'
  if (f.rtr) return n + 1 + (f.len != 0 ? 1 : 0);
  if (f.fd) n += 2;  // '#' + flags digit
  return n + 2u * f.len;
}

}  // namespace

Status parse_frame(std::string_view s, hal::CanFrame& out, ParseError* error) {
  if (error != nullptr) *error = ParseError{};
  if (s.empty()) return fail(error, "empty frame string");
  const std::size_t hash = s.find('#');
  if (hash == std::string_view::npos) {
    return fail(error, s.size() > 8 ? "id too long (more than 8 hex digits)" : "missing '#' after the id");
  }
  if (hash == 0) return fail(error, "missing id before '#'");
  if (hash > 8) return fail(error, "id too long (more than 8 hex digits)");
  if (hash != 3 && hash != 8) return fail(error, "id must have 3 (standard) or 8 (extended) hex digits");

  CanFrame f{};
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(s[i]);
    if (v < 0) return fail(error, "invalid hex digit in id");
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (hash == 3) {
    if (id > hal::kSffMask) return fail(error, "standard id exceeds 0x7FF");
    f.id = id;
  } else if ((id & (kEffFlag | kRtrFlag)) != 0) {
    return fail(error, "id has EFF/RTR flag bits (0x80000000/0x40000000) set");
  } else if ((id & kCanErrFlag) != 0) {
    f.error = true;
    f.id = id & hal::kEffMask;
  } else {
    f.extended = true;
    f.id = id;
  }

  std::string_view rest = s.substr(hash + 1);
  if (!rest.empty() && rest[0] == '#') {
    f.fd = true;
    rest.remove_prefix(1);
    if (rest.empty()) return fail(error, "FD frame needs a flags digit after '##'");
    const int flags = hex_value(rest[0]);
    if (flags < 0) return fail(error, "invalid FD flags digit");
    if ((flags & ~0x7) != 0) return fail(error, "unknown FD flag bits (only BRS 1, ESI 2, FDF 4)");
    f.brs = (flags & 0x1) != 0;
    f.esi = (flags & 0x2) != 0;
    rest.remove_prefix(1);
    GK_TRY(parse_data(rest, hal::kFdMaxLen, "data too long for an FD frame (max 64 bytes)", f, error));
    if (!hal::is_valid_fd_len(f.len)) {
      return fail(error, "invalid FD length (must be 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes)");
    }
  } else if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if (f.error) return fail(error, "error frame cannot be a remote request");
    f.rtr = true;
    rest.remove_prefix(1);
    if (!rest.empty() && rest[0] != '_') {
      const int len = hex_value(rest[0]);
      if (len < 0 || len > hal::kClassicMaxLen) return fail(error, "RTR length must be one digit 0..8");
      f.len = static_cast<std::uint8_t>(len);
      rest.remove_prefix(1);
    }
    if (!rest.empty()) {
      if (rest[0] == '_') return fail(error, kRawDlcUnsupported, Status::kUnsupported);
      return fail(error, "unexpected text after the RTR length");
    }
  } else {
    GK_TRY(
        parse_data(rest, hal::kClassicMaxLen, "data too long for a classic frame (max 8 bytes)", f, error));
  }
  out = f;
  return Status::kOk;
}

std::size_t format_frame(const hal::CanFrame& f, char* out, std::size_t cap) {
  const std::size_t n = frame_text_length(f);
  if (n == 0 || out == nullptr || n > cap) return 0;
  char* p = out;
  if (f.error) {
    p = put_hex(p, kCanErrFlag | f.id, 8);
  } else if (f.extended) {
    p = put_hex(p, f.id, 8);
  } else {
    p = put_hex(p, f.id, 3);
  }
  *p++ = '#';
  if (f.rtr) {
    *p++ = 'R';
    if (f.len != 0) *p++ = kHexDigits[f.len];
  } else {
    if (f.fd) {
      *p++ = '#';
      *p++ = kHexDigits[(f.brs ? 1 : 0) | (f.esi ? 2 : 0)];
    }
    for (std::size_t i = 0; i < f.len; ++i) {
      *p++ = kHexDigits[f.data[i] >> 4];
      *p++ = kHexDigits[f.data[i] & 0xF];
    }
  }
  if (n < cap) *p = '\0';
  return n;
}

Status parse_log_line(std::string_view line, LogLine& out, ParseError* error) {
  if (error != nullptr) *error = ParseError{};
  // Trailing newline (LF or CRLF) and trailing blanks.
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || is_blank(line.back()))) {
    line.remove_suffix(1);
  }
  if (line.empty()) return fail(error, "empty line");
  if (line[0] != '(') return fail(error, "bad timestamp: line must start with '('");

  // Timestamp: seconds '.' fraction ')'.
  std::size_t i = 1;
  constexpr std::uint64_t kMaxSeconds =
      static_cast<std::uint64_t>(std::numeric_limits<TimeNs>::max() / kNsPerS) - 1;
  std::uint64_t sec = 0;
  std::size_t sec_digits = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
    sec = sec * 10 + static_cast<std::uint64_t>(line[i] - '0');
    if (sec > kMaxSeconds) return fail(error, "bad timestamp: seconds out of range");
    ++sec_digits;
    ++i;
  }
  if (sec_digits == 0) return fail(error, "bad timestamp: missing seconds");
  if (i >= line.size() || line[i] != '.') return fail(error, "bad timestamp: expected '.' after the seconds");
  ++i;
  std::int64_t frac_ns = 0;
  std::size_t frac_digits = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
    if (frac_digits == 9) return fail(error, "bad timestamp: more than 9 fraction digits");
    frac_ns = frac_ns * 10 + (line[i] - '0');
    ++frac_digits;
    ++i;
  }
  if (frac_digits == 0) return fail(error, "bad timestamp: missing digits after '.'");
  for (std::size_t k = frac_digits; k < 9; ++k) frac_ns *= 10;
  if (i >= line.size() || line[i] != ')') return fail(error, "bad timestamp: expected ')'");
  ++i;

  // Interface.
  if (i >= line.size() || !is_blank(line[i])) return fail(error, "expected a blank after the timestamp");
  while (i < line.size() && is_blank(line[i])) ++i;
  const std::size_t iface_begin = i;
  while (i < line.size() && !is_blank(line[i])) ++i;
  const std::string_view iface = line.substr(iface_begin, i - iface_begin);
  if (iface.empty()) return fail(error, "missing interface name");
  if (iface.size() > kMaxIfaceName) return fail(error, "interface name too long (max 32 characters)");
  for (const char c : iface) {
    if (!is_name_char(c)) return fail(error, "invalid character in interface name");
  }

  // Frame.
  while (i < line.size() && is_blank(line[i])) ++i;
  const std::size_t frame_begin = i;
  while (i < line.size() && !is_blank(line[i])) ++i;
  const std::string_view frame_text = line.substr(frame_begin, i - frame_begin);
  if (frame_text.empty()) return fail(error, "missing frame after the interface name");

  // Optional python-can direction suffix.
  char direction = '\0';
  while (i < line.size() && is_blank(line[i])) ++i;
  if (i < line.size()) {
    if (i + 1 == line.size() && (line[i] == 'R' || line[i] == 'T')) {
      direction = line[i];
    } else {
      return fail(error, "unexpected text after the frame (only ' R' or ' T' may follow)");
    }
  }

  hal::CanFrame frame;
  GK_TRY(parse_frame(frame_text, frame, error));
  frame.timestamp_ns = static_cast<TimeNs>(sec) * kNsPerS + frac_ns;
  out.frame = frame;
  for (std::size_t k = 0; k < iface.size(); ++k) out.iface[k] = iface[k];
  out.iface[iface.size()] = '\0';
  out.direction = direction;
  return Status::kOk;
}

std::size_t format_log_line(const hal::CanFrame& frame, std::string_view iface, char* out, std::size_t cap) {
  if (out == nullptr || frame.timestamp_ns < 0) return 0;
  if (iface.empty() || iface.size() > kMaxIfaceName) return 0;
  for (const char c : iface) {
    if (!is_name_char(c)) return 0;
  }
  const std::size_t frame_len = frame_text_length(frame);
  if (frame_len == 0) return 0;
  const auto sec = static_cast<std::uint64_t>(frame.timestamp_ns / kNsPerS);
  const auto usec = static_cast<std::uint64_t>((frame.timestamp_ns % kNsPerS) / kNsPerUs);
  const std::size_t n = 1 + decimal_digits(sec, 10) + 1 + 6 + 2 + iface.size() + 1 + frame_len;
  if (n > cap) return 0;
  char* p = out;
  *p++ = '(';
  p = put_decimal(p, sec, 10);
  *p++ = '.';
  p = put_decimal(p, usec, 6);
  *p++ = ')';
  *p++ = ' ';
  for (const char c : iface) *p++ = c;
  *p++ = ' ';
  const std::size_t remaining = cap - static_cast<std::size_t>(p - out);
  format_frame(frame, p, remaining);
  if (n < cap) out[n] = '\0';
  return n;
}

}  // namespace gk::proto
