#pragma once
// can-utils text formats: candump -L log lines and cansend frame strings.
//   log line:  (1436509052.249713) can0 123#0011        (trailing " R" / " T" of python-can accepted)
//   frame:     123#0011  12345678#11.22  123#R  123#R7  123##1112233 (FD: flags hex digit, then data)
// Allocation-free: parsers read a string_view, formatters write into a caller buffer.
//
// Frame strings (can-utils lib.h parse_canframe, but strict: nothing is padded or truncated):
//  - id: exactly 3 hex digits (standard, <= 0x7FF) or 8 (extended, <= 0x1FFFFFFF). 8 digits with
//    CAN_ERR_FLAG 0x20000000 set are an error frame: frame.error = true, frame.extended = false,
//    frame.id = the CAN_ERR class bits (value & 0x1FFFFFFF). The EFF/RTR flag bits 0x80000000 and
//    0x40000000 are never accepted in the text.
//  - classic data: 0..8 bytes as hex pairs, upper or lower case, an optional '.' before each byte and at
//    the end ("11.22.33"). RTR: "R" or "r", optionally one digit 0..8 with the requested length.
//  - FD: "##", one flags hex digit (bit 0 BRS, bit 1 ESI, bit 2 FDF is redundant and ignored, bit 3 is
//    rejected), then 0..64 data bytes whose count is a valid FD length (0..8, 12, 16, 20, 24, 32, 48, 64).
//  - can-utils' raw-DLC suffix "_D" (len8_dlc) cannot be carried by CanFrame: kUnsupported.
// Log lines: "(" seconds "." 1..9 fraction digits ")" spaces iface spaces frame [spaces R|T] [\r][\n].
// The fraction is read as a decimal fraction (6 digits = microseconds, as candump writes).
// Formatting writes candump's own form: "(%010llu.%06llu) iface frame", upper-case hex; the timestamp is
// written in microseconds, i.e. rounded down to a whole microsecond.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hal/api/can_frame.hpp"
#include "hal/base/status.hpp"

namespace gk::proto {

// Longest frame string: 8 id digits + "##" + flag + 128 data hex = 139; a log line adds time and iface.
inline constexpr std::size_t kMaxFrameText = 160;
inline constexpr std::size_t kMaxIfaceName = 32;
inline constexpr std::size_t kMaxLogLine = kMaxFrameText + kMaxIfaceName + 32;

inline constexpr std::uint32_t kCanErrFlag = 0x20000000;  // CAN_ERR_FLAG in a SocketCAN can_id

struct ParseError {
  Status status = Status::kOk;
  const char* reason = "";  // static string naming the problem, e.g. "data has an odd number of hex digits"
};

// Parses a cansend frame string (the whole view, no surrounding blanks). On failure returns kMalformed
// (kUnsupported for a "_D" raw-DLC suffix), leaves `out` unchanged and sets `error`.
// A parsed frame always satisfies hal::is_well_formed().
Status parse_frame(std::string_view text, hal::CanFrame& out, ParseError* error = nullptr);

// Formats `frame` in cansend syntax (upper-case hex, 3 or 8 id digits). Returns characters written
// (a NUL is added only when room remains), or 0 when `cap` is too small or the frame has no exact text
// form (not is_well_formed(), an error frame that is also extended or RTR, error class bits > 29 bits).
// Whatever it writes, parse_frame() reads back as an equal frame.
std::size_t format_frame(const hal::CanFrame& frame, char* out, std::size_t cap);

struct LogLine {
  hal::CanFrame frame;                 // frame.timestamp_ns holds the log time
  char iface[kMaxIfaceName + 1] = {};  // NUL-terminated interface name
  char direction = '\0';               // 'R' or 'T' when the line carried python-can's suffix
};

// Parses one candump -L line (a trailing newline and a trailing " R" or " T" are accepted).
// On failure returns kMalformed (or kUnsupported, see parse_frame), leaves `out` unchanged, sets `error`.
Status parse_log_line(std::string_view line, LogLine& out, ParseError* error = nullptr);

// Formats "(sec.usec) iface frame" without newline. Returns characters written, or 0 if it does not fit,
// the frame has no text form (see format_frame), the timestamp is negative, or `iface` is empty, longer
// than kMaxIfaceName or holds anything but printable non-blank ASCII (parse_log_line's rule too).
std::size_t format_log_line(const hal::CanFrame& frame, std::string_view iface, char* out, std::size_t cap);

}  // namespace gk::proto
