#include <gtest/gtest.h>

#include <cctype>
#include <cstring>
#include <random>
#include <string>
#include <string_view>

#include "hal/protocol/candump.hpp"

namespace gk::proto {
namespace {

using hal::CanFrame;

CanFrame parse_ok(std::string_view text) {
  CanFrame f;
  ParseError e;
  const Status s = parse_frame(text, f, &e);
  EXPECT_EQ(s, Status::kOk) << text << ": " << e.reason;
  EXPECT_TRUE(hal::is_well_formed(f)) << text;
  return f;
}

// Returns the reason for a rejected frame string (and checks the status).
std::string reject(std::string_view text, Status expected = Status::kMalformed) {
  CanFrame f;
  f.id = 0x5A5;
  f.len = 3;
  ParseError e;
  const Status s = parse_frame(text, f, &e);
  EXPECT_EQ(s, expected) << text;
  EXPECT_EQ(e.status, expected) << text;
  EXPECT_NE(std::strlen(e.reason), 0u) << text;
  EXPECT_EQ(f.id, 0x5A5u) << "output changed on failure: " << text;
  EXPECT_EQ(f.len, 3) << "output changed on failure: " << text;
  return e.reason;
}

std::string format(const CanFrame& f) {
  char buf[kMaxFrameText];
  const std::size_t n = format_frame(f, buf, sizeof buf);
  return std::string(buf, n);
}

std::string format_line(const CanFrame& f, std::string_view iface) {
  char buf[kMaxLogLine];
  const std::size_t n = format_log_line(f, iface, buf, sizeof buf);
  return std::string(buf, n);
}

TEST(CandumpParse, StandardAndExtended) {
  CanFrame f = parse_ok("123#0011");
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_FALSE(f.extended);
  EXPECT_FALSE(f.fd);
  ASSERT_EQ(f.len, 2);
  EXPECT_EQ(f.data[0], 0x00);
  EXPECT_EQ(f.data[1], 0x11);

  f = parse_ok("12345678#11.22");
  EXPECT_EQ(f.id, 0x12345678u);
  EXPECT_TRUE(f.extended);
  ASSERT_EQ(f.len, 2);
  EXPECT_EQ(f.data[1], 0x22);

  f = parse_ok("00000123#");  // an EFF id in the SFF range stays extended
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_EQ(f.len, 0);

  f = parse_ok("7ff#deadBEEF");  // lower-case hex accepted
  EXPECT_EQ(f.id, 0x7FFu);
  ASSERT_EQ(f.len, 4);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[3], 0xEF);

  f = parse_ok("1FFFFFFF#0102030405060708");
  EXPECT_EQ(f.id, 0x1FFFFFFFu);
  EXPECT_EQ(f.len, 8);
}

TEST(CandumpParse, Remote) {
  CanFrame f = parse_ok("123#R");
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.len, 0);
  f = parse_ok("123#R7");
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.len, 7);
  f = parse_ok("12345678#r8");
  EXPECT_TRUE(f.rtr);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.len, 8);
}

TEST(CandumpParse, Fd) {
  CanFrame f = parse_ok("123##1112233");
  EXPECT_TRUE(f.fd);
  EXPECT_TRUE(f.brs);
  EXPECT_FALSE(f.esi);
  ASSERT_EQ(f.len, 3);
  EXPECT_EQ(f.data[0], 0x11);
  EXPECT_EQ(f.data[2], 0x33);

  f = parse_ok("123##2");
  EXPECT_TRUE(f.fd);
  EXPECT_FALSE(f.brs);
  EXPECT_TRUE(f.esi);
  EXPECT_EQ(f.len, 0);

  f = parse_ok("123##7");  // FDF (4) is implied by "##" and ignored
  EXPECT_TRUE(f.brs);
  EXPECT_TRUE(f.esi);

  // python-can's sample: 12 bytes (a DLC 9 length).
  f = parse_ok("123##1000102030405060708090A0B");
  EXPECT_EQ(f.len, 12);
  EXPECT_EQ(f.data[11], 0x0B);

  std::string s64 = "1ABCDEF0##0";
  for (int i = 0; i < 64; ++i) s64 += "A5";
  f = parse_ok(s64);
  EXPECT_EQ(f.len, 64);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.data[63], 0xA5);
}

TEST(CandumpParse, ErrorFrame) {
  CanFrame f = parse_ok("20000080#0000000000000000");
  EXPECT_TRUE(f.error);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.id, 0x80u);  // CAN_ERR_BUSERROR
  EXPECT_EQ(f.len, 8);
  f = parse_ok("20000044#0004000000000000");  // CRTL | BUSOFF
  EXPECT_EQ(f.id, 0x44u);
  EXPECT_EQ(f.data[1], 0x04);
}

TEST(CandumpParse, DotSeparators) {
  CanFrame f = parse_ok("123#11.22.33");
  ASSERT_EQ(f.len, 3);
  EXPECT_EQ(f.data[2], 0x33);
  EXPECT_EQ(parse_ok("123#.11").len, 1);
  EXPECT_EQ(parse_ok("123#11.").len, 1);
  EXPECT_EQ(parse_ok("123#.").len, 0);
  EXPECT_EQ(parse_ok("123##1.11.22").len, 2);
  EXPECT_EQ(reject("123#11..22"), "empty data byte between dots");
}

TEST(CandumpParse, RejectsWithReasons) {
  EXPECT_EQ(reject(""), "empty frame string");
  EXPECT_EQ(reject("123"), "missing '#' after the id");
  EXPECT_EQ(reject("#00"), "missing id before '#'");
  EXPECT_EQ(reject("123#001"), "data has an odd number of hex digits");
  EXPECT_EQ(reject("123#0.01"), "data has an odd number of hex digits");
  EXPECT_EQ(reject("123456789#00"), "id too long (more than 8 hex digits)");
  EXPECT_EQ(reject("1234#00"), "id must have 3 (standard) or 8 (extended) hex digits");
  EXPECT_EQ(reject("12#00"), "id must have 3 (standard) or 8 (extended) hex digits");
  EXPECT_EQ(reject("12G#00"), "invalid hex digit in id");
  EXPECT_EQ(reject("800#"), "standard id exceeds 0x7FF");
  EXPECT_EQ(reject("80000123#"), "id has EFF/RTR flag bits (0x80000000/0x40000000) set");
  EXPECT_EQ(reject("60000001#"), "id has EFF/RTR flag bits (0x80000000/0x40000000) set");
  EXPECT_EQ(reject("123#0G"), "invalid hex digit in data");
  EXPECT_EQ(reject("123#00 "), "invalid hex digit in data");
  EXPECT_EQ(reject("123#112233445566778899"), "data too long for a classic frame (max 8 bytes)");
  EXPECT_EQ(reject("123##1112233445566778899"),
            "invalid FD length (must be 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes)");
  std::string s65 = "123##0";
  for (int i = 0; i < 65; ++i) s65 += "00";
  EXPECT_EQ(reject(s65), "data too long for an FD frame (max 64 bytes)");
  EXPECT_EQ(reject("123##"), "FD frame needs a flags digit after '##'");
  EXPECT_EQ(reject("123##G"), "invalid FD flags digit");
  EXPECT_EQ(reject("123##8"), "unknown FD flag bits (only BRS 1, ESI 2, FDF 4)");
  EXPECT_EQ(reject("123#R9"), "RTR length must be one digit 0..8");
  EXPECT_EQ(reject("123#R11"), "unexpected text after the RTR length");
  EXPECT_EQ(reject("20000080#R"), "error frame cannot be a remote request");
  EXPECT_EQ(reject("123##1R"), "invalid hex digit in data");
  EXPECT_EQ(reject("123#1122334455667788_9", Status::kUnsupported),
            "raw DLC suffix '_' (len8_dlc) is not supported");
  EXPECT_EQ(reject("123#R8_9", Status::kUnsupported), "raw DLC suffix '_' (len8_dlc) is not supported");
}

TEST(CandumpParse, NullErrorPointerIsAllowed) {
  CanFrame f;
  EXPECT_EQ(parse_frame("123#0", f), Status::kMalformed);
  EXPECT_EQ(parse_frame("123#00", f), Status::kOk);
}

TEST(CandumpFormat, Examples) {
  CanFrame f;
  f.id = 0x123;
  f.len = 2;
  f.data[0] = 0x00;
  f.data[1] = 0x11;
  EXPECT_EQ(format(f), "123#0011");
  f.id = 0x5;
  f.len = 0;
  EXPECT_EQ(format(f), "005#");
  f.extended = true;
  f.id = 0x12345678;
  f.len = 1;
  f.data[0] = 0xAB;
  EXPECT_EQ(format(f), "12345678#AB");
  f.rtr = true;
  f.len = 0;
  EXPECT_EQ(format(f), "12345678#R");
  f.len = 7;
  EXPECT_EQ(format(f), "12345678#R7");

  CanFrame fd;
  fd.id = 0x123;
  fd.fd = true;
  fd.brs = true;
  fd.len = 3;
  fd.data[0] = 0x11;
  fd.data[1] = 0x22;
  fd.data[2] = 0x33;
  EXPECT_EQ(format(fd), "123##1112233");
  fd.brs = false;
  fd.esi = true;
  fd.len = 0;
  EXPECT_EQ(format(fd), "123##2");

  CanFrame err;
  err.error = true;
  err.id = 0x80;
  err.len = 8;
  EXPECT_EQ(format(err), "20000080#0000000000000000");
}

TEST(CandumpFormat, RefusesFramesWithoutExactText) {
  char buf[kMaxFrameText];
  CanFrame f;
  f.id = 0x800;  // too wide for 11 bits
  EXPECT_EQ(format_frame(f, buf, sizeof buf), 0u);
  f = CanFrame{};
  f.len = 9;  // classic > 8
  EXPECT_EQ(format_frame(f, buf, sizeof buf), 0u);
  f = CanFrame{};
  f.fd = true;
  f.len = 13;  // not an FD length
  EXPECT_EQ(format_frame(f, buf, sizeof buf), 0u);
  f = CanFrame{};
  f.error = true;
  f.rtr = true;
  EXPECT_EQ(format_frame(f, buf, sizeof buf), 0u);
  f.rtr = false;
  f.extended = true;
  EXPECT_EQ(format_frame(f, buf, sizeof buf), 0u);
  f.extended = false;
  f.id = 0x20000000;  // class bits beyond 29 bits
  EXPECT_EQ(format_frame(f, buf, sizeof buf), 0u);
}

TEST(CandumpFormat, BufferBounds) {
  CanFrame f;
  f.id = 0x123;
  f.len = 2;
  char buf[16];
  std::memset(buf, 'x', sizeof buf);
  EXPECT_EQ(format_frame(f, buf, 7), 0u);  // "123#0000" needs 8
  EXPECT_EQ(buf[0], 'x');                  // nothing written
  EXPECT_EQ(format_frame(f, buf, 8), 8u);  // exact fit: no terminator
  EXPECT_EQ(buf[8], 'x');
  EXPECT_EQ(format_frame(f, buf, 9), 8u);  // room: terminated
  EXPECT_EQ(buf[8], '\0');
  EXPECT_EQ(format_frame(f, nullptr, 100), 0u);
}

TEST(CandumpLog, ParsesCandumpLine) {
  LogLine l;
  ParseError e;
  ASSERT_EQ(parse_log_line("(1436509052.249713) can0 123#0011", l, &e), Status::kOk) << e.reason;
  EXPECT_EQ(l.frame.timestamp_ns, 1436509052249713000);
  EXPECT_STREQ(l.iface, "can0");
  EXPECT_EQ(l.frame.id, 0x123u);
  EXPECT_EQ(l.frame.len, 2);
  EXPECT_EQ(l.direction, '\0');

  ASSERT_EQ(parse_log_line("(0000000001.000002)   vcan0 12345678#R\r\n", l, &e), Status::kOk) << e.reason;
  EXPECT_EQ(l.frame.timestamp_ns, 1'000'002'000);
  EXPECT_STREQ(l.iface, "vcan0");
  EXPECT_TRUE(l.frame.rtr);
}

TEST(CandumpLog, ParsesPythonCanLines) {
  // Lines python-can 4.1's CanutilsLogWriter produced (candump -L format with a direction suffix).
  const char* lines[] = {
      "(1797140204.039316) vcan0 080#CAFDBDFE90FFCEFF R",
      "(1797140204.089585) vcan0 080#R R",
      "(1797140204.139771) vcan0 18FF1234#0102 R",
      "(1797140204.189944) vcan0 123##1000102030405060708090A0B R\n",
      "(1797140204.189944) vcan0 20000080#0000000000000000 T",
  };
  for (const char* text : lines) {
    LogLine l;
    ParseError e;
    ASSERT_EQ(parse_log_line(text, l, &e), Status::kOk) << text << ": " << e.reason;
    EXPECT_STREQ(l.iface, "vcan0");
    EXPECT_TRUE(l.direction == 'R' || l.direction == 'T');
  }
  LogLine l;
  ASSERT_EQ(parse_log_line("(1797140204.139771) vcan0 18FF1234#0102 R", l), Status::kOk);
  EXPECT_EQ(l.frame.id, 0x18FF1234u);
  EXPECT_TRUE(l.frame.extended);
  EXPECT_EQ(l.frame.timestamp_ns, 1797140204139771000);
}

TEST(CandumpLog, FractionIsDecimal) {
  LogLine l;
  ASSERT_EQ(parse_log_line("(12.5) can0 123#", l), Status::kOk);
  EXPECT_EQ(l.frame.timestamp_ns, 12'500'000'000);
  ASSERT_EQ(parse_log_line("(12.000000007) can0 123#", l), Status::kOk);
  EXPECT_EQ(l.frame.timestamp_ns, 12'000'000'007);
}

TEST(CandumpLog, RejectsWithReasons) {
  auto reason = [](std::string_view line) {
    LogLine l;
    std::strcpy(l.iface, "keep");
    ParseError e;
    EXPECT_EQ(parse_log_line(line, l, &e), Status::kMalformed) << line;
    EXPECT_STREQ(l.iface, "keep") << line;
    return std::string(e.reason);
  };
  EXPECT_EQ(reason(""), "empty line");
  EXPECT_EQ(reason("\n"), "empty line");
  EXPECT_EQ(reason("1.0) can0 123#"), "bad timestamp: line must start with '('");
  EXPECT_EQ(reason("(abc) can0 123#"), "bad timestamp: missing seconds");
  EXPECT_EQ(reason("(12) can0 123#"), "bad timestamp: expected '.' after the seconds");
  EXPECT_EQ(reason("(12.) can0 123#"), "bad timestamp: missing digits after '.'");
  EXPECT_EQ(reason("(12.1234567891) can0 123#"), "bad timestamp: more than 9 fraction digits");
  EXPECT_EQ(reason("(12.5 can0 123#"), "bad timestamp: expected ')'");
  EXPECT_EQ(reason("(99999999999.0) can0 123#"), "bad timestamp: seconds out of range");
  EXPECT_EQ(reason("(-1.0) can0 123#"), "bad timestamp: missing seconds");
  EXPECT_EQ(reason("(1.0)can0 123#"), "expected a blank after the timestamp");
  EXPECT_EQ(reason("(1.0)  \n"), "expected a blank after the timestamp");  // trailing blanks are stripped
  EXPECT_EQ(reason("(1.0) can0"), "missing frame after the interface name");
  EXPECT_EQ(reason("(1.0) can0 123#00 X"), "unexpected text after the frame (only ' R' or ' T' may follow)");
  EXPECT_EQ(reason("(1.0) can0 123#00 R T"),
            "unexpected text after the frame (only ' R' or ' T' may follow)");
  EXPECT_EQ(reason("(1.0) abcdefghijklmnopqrstuvwxyz0123456 123#"),
            "interface name too long (max 32 characters)");
  EXPECT_EQ(reason(std::string_view("(1.0) ca\x01n 123#", 16)), "invalid character in interface name");
  EXPECT_EQ(reason("(1.0) can0 123#001"), "data has an odd number of hex digits");
}

TEST(CandumpLog, FormatsCandumpStyle) {
  CanFrame f;
  f.id = 0x123;
  f.len = 2;
  f.data[1] = 0x11;
  f.timestamp_ns = 1436509052249713000;
  EXPECT_EQ(format_line(f, "can0"), "(1436509052.249713) can0 123#0011");
  f.timestamp_ns = 1'000'002'999;  // rounded down to the microsecond
  EXPECT_EQ(format_line(f, "can0"), "(0000000001.000002) can0 123#0011");
  f.timestamp_ns = 0;
  EXPECT_EQ(format_line(f, "arm"), "(0000000000.000000) arm 123#0011");

  char buf[kMaxLogLine];
  f.timestamp_ns = -1;
  EXPECT_EQ(format_log_line(f, "can0", buf, sizeof buf), 0u);
  f.timestamp_ns = 0;
  EXPECT_EQ(format_log_line(f, "", buf, sizeof buf), 0u);
  EXPECT_EQ(format_log_line(f, "can 0", buf, sizeof buf), 0u);
  EXPECT_EQ(format_log_line(f, "can0", buf, 32), 0u);  // needs 33
  EXPECT_EQ(format_log_line(f, "can0", buf, 33), 33u);
}

// Random well-formed frames of every kind.
CanFrame random_frame(std::mt19937_64& rng) {
  auto pick = [&](std::uint64_t n) { return static_cast<std::uint32_t>(rng() % n); };
  CanFrame f;
  const std::uint32_t kind = pick(10);
  if (kind == 0) {  // error frame
    f.error = true;
    f.id = static_cast<std::uint32_t>(rng()) & hal::kEffMask;
    f.len = static_cast<std::uint8_t>(pick(9));
  } else {
    f.extended = pick(2) == 1;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? hal::kEffMask : hal::kSffMask);
    if (kind <= 3) {  // FD
      f.fd = true;
      f.brs = pick(2) == 1;
      f.esi = pick(2) == 1;
      f.len = hal::fd_dlc_to_len(static_cast<std::uint8_t>(pick(16)));
    } else if (kind == 4) {
      f.rtr = true;
      f.len = static_cast<std::uint8_t>(pick(9));
    } else {
      f.len = static_cast<std::uint8_t>(pick(9));
    }
  }
  if (!f.rtr) {
    for (std::size_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
  }
  return f;
}

TEST(CandumpProperty, FrameRoundTrip) {
  std::mt19937_64 rng(0x6b17);
  for (int i = 0; i < 20000; ++i) {
    const CanFrame f = random_frame(rng);
    ASSERT_TRUE(hal::is_well_formed(f));
    const std::string text = format(f);
    ASSERT_FALSE(text.empty());
    CanFrame g;
    ParseError e;
    ASSERT_EQ(parse_frame(text, g, &e), Status::kOk) << text << ": " << e.reason;
    ASSERT_EQ(g, f) << text;
    ASSERT_EQ(format(g), text);
  }
}

TEST(CandumpProperty, LowerCaseAndDotsParseToTheSameFrame) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 5000; ++i) {
    const CanFrame f = random_frame(rng);
    const std::string text = format(f);
    // Lower-case everything after the id and put a dot before every data byte.
    const std::size_t hash = text.find('#');
    std::string alt = text.substr(0, hash);
    for (char& c : alt) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::size_t data_begin = hash + 1;
    alt += '#';
    if (f.fd) {
      alt += text.substr(hash + 1, 2);
      data_begin = hash + 3;
    }
    if (f.rtr) {
      alt += text.substr(hash + 1);
    } else {
      for (std::size_t k = data_begin; k < text.size(); k += 2) {
        alt += '.';
        alt += static_cast<char>(std::tolower(static_cast<unsigned char>(text[k])));
        alt += static_cast<char>(std::tolower(static_cast<unsigned char>(text[k + 1])));
      }
    }
    CanFrame g;
    ParseError e;
    ASSERT_EQ(parse_frame(alt, g, &e), Status::kOk) << alt << ": " << e.reason;
    ASSERT_EQ(g, f) << alt;
  }
}

TEST(CandumpProperty, LogLineRoundTrip) {
  std::mt19937_64 rng(42);
  const char* ifaces[] = {"can0", "vcan0", "arm", "a-very-long-interface-name-32chr"};
  for (int i = 0; i < 10000; ++i) {
    CanFrame f = random_frame(rng);
    f.timestamp_ns = static_cast<TimeNs>(rng() % 9'000'000'000ull) * kNsPerS +
                     static_cast<TimeNs>(rng() % 1'000'000) * kNsPerUs;
    const char* iface = ifaces[i % 4];
    const std::string line = format_line(f, iface);
    ASSERT_FALSE(line.empty());
    ASSERT_LE(line.size(), kMaxLogLine);
    LogLine l;
    ParseError e;
    ASSERT_EQ(parse_log_line(line + (i % 2 ? " R\n" : "\n"), l, &e), Status::kOk) << line << ": " << e.reason;
    ASSERT_EQ(l.frame, f) << line;
    ASSERT_EQ(l.frame.timestamp_ns, f.timestamp_ns) << line;
    ASSERT_STREQ(l.iface, iface);
    ASSERT_EQ(format_line(l.frame, l.iface), line);
  }
}

}  // namespace
}  // namespace gk::proto
