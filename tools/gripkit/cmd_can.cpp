// gripkit can: can-utils style tools over any gripkit bus URI.
//   can dump     --bus URI [--count N] [--timeout S] [--name NAME] [--ready]   (candump -L lines)
//   can send     --bus URI FRAME...                                            (cansend syntax)
//   can play     --bus URI FILE [--loop N] [--only IFACE]                      (canplayer)
//   can busload  [--bitrate B] [--fd-bitrate B] [--budget PCT] [--json] SCHEDULE
// Bad input: one line on stderr, exit 2. Failures of the bus: exit 1. See docs/can-tools.md.
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hal/api/can_timing.hpp"
#include "hal/backends/bus_factory.hpp"
#include "hal/protocol/candump.hpp"
#include "tools/gripkit/command.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;
void on_stop_signal(int) {
  g_stop = 1;
}

// SIGINT/SIGTERM end dump and play cleanly (exit 0), interrupting poll() and sleeps.
void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

gk::hal::OpenedBus open_or_throw(const std::string& uri, const std::string& name) {
  gk::hal::BusUri parsed;
  std::string error;
  if (!gk::hal::parse_bus_uri(uri, parsed, error)) throw UsageError(error);
  if (parsed.kind == gk::hal::BusUri::Kind::kInproc) {
    throw UsageError(uri + ": inproc buses exist only inside one process (use a udp:// or socketcan:// bus)");
  }
  gk::hal::BusOptions options;
  options.name = name;
  gk::hal::OpenedBus opened = gk::hal::open_bus(uri, options);
  if (!opened) {
    if (opened.status == gk::Status::kInvalid) throw UsageError(opened.error);
    throw Failure(opened.error);
  }
  return opened;
}

// Waits until `fd` is readable or `timeout` passes (sleeps briefly when the bus has no fd).
void wait_readable(int fd, Clock::duration timeout) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count();
  const int wait_ms = static_cast<int>(std::clamp<long long>(ms, 0, 1000));
  if (fd < 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(wait_ms, 1)));
    return;
  }
  pollfd p{fd, POLLIN, 0};
  (void)::poll(&p, 1, wait_ms);
}

// Sleeps until `t` unless a stop signal arrives. Returns false when stopped.
bool sleep_until(Clock::time_point t) {
  while (!g_stop) {
    const auto now = Clock::now();
    if (now >= t) return true;
    std::this_thread::sleep_for(std::min<Clock::duration>(t - now, std::chrono::milliseconds(100)));
  }
  return false;
}

// An 8-digit id with CAN_ERR_FLAG (0x20000000) is an error frame whose other bits are the CAN_ERR_*
// classes (all <= 0x7FF); larger class bits cannot be sent, e.g. id 3FFFFFFF.
bool unsendable_error_frame(const gk::hal::CanFrame& f) {
  return f.error && f.id > gk::hal::kSffMask;
}
constexpr const char* kErrorFrameText =
    "id exceeds 1FFFFFFF, the largest 29-bit id (with the error-frame flag 20000000 the class bits must be "
    "<= 7FF)";

std::string trim_line_end(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

bool blank_or_comment(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  return first == std::string::npos || s[first] == '#';
}

// ---- dump ----------------------------------------------------------------------------------------

struct DumpOptions {
  std::string bus;
  long long count = 0;   // 0: no limit
  double timeout_s = 0;  // 0: none
  std::string name;
  bool ready = false;
};

void run_dump(const DumpOptions& o) {
  if (o.count < 0) throw UsageError("--count must be >= 0 (0: no limit)");
  if (!(o.timeout_s >= 0) || !std::isfinite(o.timeout_s))
    throw UsageError("--timeout must be >= 0 seconds (0: none)");
  gk::hal::OpenedBus opened = open_or_throw(o.bus, o.name);
  gk::hal::CanBus& bus = *opened.bus;
  install_stop_handlers();
  if (o.ready) {
    std::fprintf(stderr, "ready: %s as %s\n", o.bus.c_str(), bus.name());
    std::fflush(stderr);
  }
  const bool has_deadline = o.timeout_s > 0;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));
  char line[gk::proto::kMaxLogLine + 2];
  long long printed = 0;
  unsigned long long unprintable = 0;
  while (!g_stop) {
    gk::hal::CanFrame f;
    gk::Status s;
    while ((s = bus.receive(f)) == gk::Status::kOk) {
      const std::size_t n = gk::proto::format_log_line(f, bus.name(), line, sizeof line - 1);
      if (n == 0) {
        ++unprintable;
        continue;
      }
      line[n] = '\n';
      std::fwrite(line, 1, n + 1, stdout);
      std::fflush(stdout);
      if (o.count > 0 && ++printed >= o.count) return;
    }
    if (s != gk::Status::kWouldBlock)
      throw Failure(std::string("receive failed on ") + o.bus + ": " + gk::to_string(s));
    Clock::duration wait = std::chrono::seconds(1);
    if (has_deadline) {
      const auto now = Clock::now();
      if (now >= deadline) break;
      wait = deadline - now;
    }
    wait_readable(opened.poll_fd, wait);
  }
  if (unprintable > 0)
    std::fprintf(stderr, "gripkit: %llu frame(s) without a candump text form skipped\n", unprintable);
}

// ---- send ----------------------------------------------------------------------------------------

struct SendOptions {
  std::string bus;
  std::vector<std::string> frames;
};

void run_send(const SendOptions& o) {
  std::vector<gk::hal::CanFrame> frames;
  for (const std::string& text : o.frames) {
    gk::hal::CanFrame f;
    gk::proto::ParseError err;
    if (gk::proto::parse_frame(text, f, &err) != gk::Status::kOk)
      throw UsageError("bad frame '" + text + "': " + err.reason);
    if (unsendable_error_frame(f)) throw UsageError("bad frame '" + text + "': " + kErrorFrameText);
    frames.push_back(f);
  }
  gk::hal::OpenedBus opened = open_or_throw(o.bus, "");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const gk::Status s = opened.bus->send(frames[i], 0);
    if (s != gk::Status::kOk)
      throw Failure("cannot send '" + o.frames[i] + "' on " + o.bus + ": " + gk::to_string(s));
  }
}

// ---- play ----------------------------------------------------------------------------------------

struct PlayOptions {
  std::string bus;
  std::string file;
  long long loops = 1;  // 0: forever
  std::string only;     // interface filter; empty: all lines
};

struct LogEntry {
  gk::TimeNs t;
  gk::hal::CanFrame frame;
  std::string text;
};

std::vector<LogEntry> read_log(const std::string& path, const std::string& only) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot read " + path + ": " + std::strerror(errno));
  std::vector<LogEntry> entries;
  std::string raw;
  int lineno = 0;
  while (std::getline(in, raw)) {
    ++lineno;
    const std::string line = trim_line_end(raw);
    if (blank_or_comment(line)) continue;
    gk::proto::LogLine parsed;
    gk::proto::ParseError err;
    if (gk::proto::parse_log_line(line, parsed, &err) != gk::Status::kOk)
      throw UsageError(path + ":" + std::to_string(lineno) + ": " + err.reason);
    if (unsendable_error_frame(parsed.frame)) {
      throw UsageError(path + ":" + std::to_string(lineno) + ": " + kErrorFrameText);
    }
    if (!only.empty() && only != parsed.iface) continue;
    entries.push_back({parsed.frame.timestamp_ns, parsed.frame, line});
  }
  return entries;
}

void run_play(const PlayOptions& o) {
  if (o.loops < 0) throw UsageError("--loop must be >= 0 (0: forever)");
  const std::vector<LogEntry> entries = read_log(o.file, o.only);
  if (entries.empty()) {
    std::fprintf(stderr, "gripkit: %s: no frames to play\n", o.file.c_str());
    return;
  }
  gk::hal::OpenedBus opened = open_or_throw(o.bus, "");
  install_stop_handlers();
  const gk::TimeNs t0 = entries.front().t;
  unsigned long long failed = 0;
  gk::Status last_error = gk::Status::kOk;
  for (long long loop = 0; (o.loops == 0 || loop < o.loops) && !g_stop; ++loop) {
    const auto start = Clock::now();
    for (const LogEntry& e : entries) {
      // Relative to the first frame; a timestamp earlier than that is sent at once.
      const gk::DurationNs offset = std::max<gk::DurationNs>(0, e.t - t0);
      if (!sleep_until(start + std::chrono::nanoseconds(offset))) break;
      gk::hal::CanFrame f = e.frame;
      f.timestamp_ns = 0;
      const gk::Status s = opened.bus->send(f, 0);
      if (s != gk::Status::kOk) {
        ++failed;
        last_error = s;
      }
    }
  }
  if (failed > 0)
    throw Failure(std::to_string(failed) + " frame(s) not sent on " + o.bus +
                  " (last: " + gk::to_string(last_error) + ")");
}

// ---- busload -------------------------------------------------------------------------------------

struct BusloadOptions {
  std::string bitrate = "1M";
  std::string fd_bitrate;  // empty: same as bitrate
  double budget_percent = 60.0;
  bool json = false;
  std::string schedule;
};

struct ScheduleEntry {
  std::string bus;
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  double rate_hz = 0;
  bool fd = false, brs = false, ext = false;
  std::uint32_t count = 1;  // frames per period (xN)
};

// "500000", "500k", "1M", "2.5M" -> bit/s. Returns 0 when it does not parse.
std::uint32_t parse_bitrate(const std::string& s) {
  if (s.empty()) return 0;
  double scale = 1;
  std::string num = s;
  const char last = s.back();
  if (last == 'k' || last == 'K') scale = 1e3;
  if (last == 'M' || last == 'm') scale = 1e6;
  if (scale != 1) num.pop_back();
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(num, &used);
  } catch (const std::exception&) {
    return 0;
  }
  if (used != num.size() || !(v > 0)) return 0;
  const double bps = v * scale;
  if (bps > 100e6 || bps != std::floor(bps)) return 0;
  return static_cast<std::uint32_t>(bps);
}

bool parse_hex_id(const std::string& s, std::uint32_t& out) {
  std::string digits = s;
  if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X'))
    digits = digits.substr(2);
  if (digits.empty() || digits.size() > 8) return false;
  for (char c : digits)
    if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
  out = static_cast<std::uint32_t>(std::stoul(digits, nullptr, 16));
  return true;
}

bool parse_uint(const std::string& s, unsigned long& out) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  out = std::stoul(s);
  return true;
}

ScheduleEntry parse_schedule_line(const std::string& line, const std::string& where) {
  std::string body = line.substr(0, line.find('#'));
  std::istringstream words(body);
  std::vector<std::string> w;
  for (std::string t; words >> t;) w.push_back(t);
  auto bad = [&](const std::string& why) { return UsageError(where + ": " + why); };
  if (w.size() < 4) throw bad("expected 'bus id len rate_hz [fd] [brs] [ext] [xN]'");
  ScheduleEntry e;
  e.bus = w[0];
  if (!parse_hex_id(w[1], e.id)) throw bad("id '" + w[1] + "' is not hex (e.g. 080 or 0x18FF1234)");
  unsigned long len = 0;
  if (!parse_uint(w[2], len) || len > 64) throw bad("length '" + w[2] + "' is not 0..64 bytes");
  e.len = static_cast<std::uint8_t>(len);
  try {
    std::size_t used = 0;
    e.rate_hz = std::stod(w[3], &used);
    if (used != w[3].size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw bad("rate '" + w[3] + "' is not a number (Hz)");
  }
  if (!(e.rate_hz > 0) || !std::isfinite(e.rate_hz)) throw bad("rate '" + w[3] + "' must be > 0 Hz");
  bool have_count = false;
  for (std::size_t i = 4; i < w.size(); ++i) {
    const std::string& flag = w[i];
    bool* target = flag == "fd" ? &e.fd : flag == "brs" ? &e.brs : flag == "ext" ? &e.ext : nullptr;
    if (target != nullptr) {
      if (*target) throw bad("flag '" + flag + "' given twice");
      *target = true;
      continue;
    }
    unsigned long n = 0;
    if (flag.size() > 1 && flag[0] == 'x' && parse_uint(flag.substr(1), n) && n >= 1 && n <= 100000) {
      if (have_count) throw bad("count given twice");
      have_count = true;
      e.count = static_cast<std::uint32_t>(n);
      continue;
    }
    throw bad("unknown flag '" + flag + "' (expected fd, brs, ext or xN)");
  }
  if (e.brs && !e.fd) throw bad("'brs' needs 'fd'");
  if (e.id > gk::hal::kEffMask) throw bad("id '" + w[1] + "' does not fit 29 bits");
  if (e.id > gk::hal::kSffMask && !e.ext) throw bad("id '" + w[1] + "' does not fit 11 bits; add 'ext'");
  if (!e.fd && e.len > gk::hal::kClassicMaxLen)
    throw bad("length " + w[2] + " needs 'fd' (classic CAN carries 0..8)");
  if (e.fd && !gk::hal::is_valid_fd_len(e.len))
    throw bad("length " + w[2] + " is not a CAN FD length (0..8, 12, 16, 20, 24, 32, 48, 64)");
  return e;
}

std::vector<ScheduleEntry> read_schedule(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot read " + path + ": " + std::strerror(errno));
  std::vector<ScheduleEntry> entries;
  std::string raw;
  int lineno = 0;
  while (std::getline(in, raw)) {
    ++lineno;
    const std::string line = trim_line_end(raw);
    if (blank_or_comment(line)) continue;
    entries.push_back(parse_schedule_line(line, path + ":" + std::to_string(lineno)));
  }
  if (entries.empty()) throw UsageError(path + ": no frames in the schedule");
  return entries;
}

struct BusLoad {
  std::string bus;
  double frames_per_s = 0;
  double busy_s_per_s = 0;  // fraction of time the bus is occupied (worst-case stuffing)
};

void run_busload(const BusloadOptions& o) {
  const std::uint32_t nominal = parse_bitrate(o.bitrate);
  if (nominal == 0 || nominal > 1'000'000)
    throw UsageError("--bitrate '" + o.bitrate + "' must be 1..1000000 bit/s (k/M suffixes allowed)");
  const std::uint32_t data = o.fd_bitrate.empty() ? nominal : parse_bitrate(o.fd_bitrate);
  if (data == 0 || data < nominal || data > 20'000'000)
    throw UsageError("--fd-bitrate '" + o.fd_bitrate + "' must be --bitrate..20M bit/s");
  if (!(o.budget_percent > 0) || o.budget_percent > 100)
    throw UsageError("--budget must be in (0, 100] percent");
  const std::vector<ScheduleEntry> entries = read_schedule(o.schedule);

  std::vector<BusLoad> loads;
  bool any_brs = false;
  for (const ScheduleEntry& e : entries) {
    auto it = std::find_if(loads.begin(), loads.end(), [&](const BusLoad& l) { return l.bus == e.bus; });
    if (it == loads.end()) {
      loads.push_back({e.bus, 0, 0});
      it = loads.end() - 1;
    }
    double seconds = 0;
    if (e.fd) {
      const gk::hal::FdBits b = gk::hal::fd_worst_case_bits(e.len, e.ext);
      seconds = b.arbitration_bits / static_cast<double>(nominal) +
                b.data_bits / static_cast<double>(e.brs ? data : nominal);
      any_brs = any_brs || e.brs;
    } else {
      seconds = gk::hal::classic_worst_case_bits(e.len, e.ext) / static_cast<double>(nominal);
    }
    const double fps = e.rate_hz * e.count;
    it->frames_per_s += fps;
    it->busy_s_per_s += fps * seconds;
  }
  if (any_brs && o.fd_bitrate.empty())
    std::fprintf(
        stderr,
        "gripkit: note: BRS frames computed at the nominal rate; give --fd-bitrate for the data phase\n");
  for (const BusLoad& l : loads) {
    const double pct = 100.0 * l.busy_s_per_s;
    if (pct > 100.0) {
      std::fprintf(stderr, "gripkit: warning: bus '%s' needs %.1f%% of the bus: the schedule does not fit\n",
                   l.bus.c_str(), pct);
    } else if (pct > o.budget_percent) {
      std::fprintf(stderr, "gripkit: warning: bus '%s' load %.1f%% exceeds the %.0f%% budget\n",
                   l.bus.c_str(), pct, o.budget_percent);
    }
  }
  if (o.json) {
    nlohmann::json j;
    j["bitrate"] = nominal;
    j["fd_bitrate"] = data;
    j["budget_percent"] = o.budget_percent;
    j["buses"] = nlohmann::json::array();
    for (const BusLoad& l : loads) {
      const double pct = 100.0 * l.busy_s_per_s;
      j["buses"].push_back({{"bus", l.bus},
                            {"frames_per_s", l.frames_per_s},
                            {"load_percent", std::round(pct * 100.0) / 100.0},
                            {"over_budget", pct > o.budget_percent}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("bitrate %u bit/s, FD data phase %u bit/s, worst-case bit stuffing, budget %.0f%%\n", nominal,
              data, o.budget_percent);
  std::printf("%-12s %12s %8s\n", "bus", "frames/s", "load");
  for (const BusLoad& l : loads) {
    const double pct = 100.0 * l.busy_s_per_s;
    std::printf("%-12s %12.1f %7.1f%%%s\n", l.bus.c_str(), l.frames_per_s, pct,
                pct > o.budget_percent ? "  OVER BUDGET" : "");
  }
}

// ---- registration --------------------------------------------------------------------------------

void add_can(CLI::App& app) {
  auto* can = app.add_subcommand("can", "CAN bus tools in can-utils style (dump, send, play, busload)");
  can->require_subcommand(1);
  const char* uri_help = "bus URI: udp://GROUP[:PORT], socketcan://IFACE (see docs/can-tools.md)";

  auto dump = std::make_shared<DumpOptions>();
  auto* d = can->add_subcommand("dump", "Print received frames as candump -L lines, one per line, flushed");
  d->add_option("--bus", dump->bus, uri_help)->required();
  d->add_option("--count", dump->count, "exit after N frames (0: no limit)");
  d->add_option("--timeout", dump->timeout_s, "exit after S seconds (0: none)");
  d->add_option("--name", dump->name, "interface column (default from the URI: udp0, can0, ...)");
  d->add_flag("--ready", dump->ready, "print 'ready: ...' on stderr once the bus is open");
  d->callback([dump] { run_dump(*dump); });

  auto send = std::make_shared<SendOptions>();
  auto* s = can->add_subcommand("send",
                                "Send frames given in cansend syntax (123#DEADBEEF, 1F334455#R, 123##1AABB)");
  s->add_option("--bus", send->bus, uri_help)->required();
  s->add_option("FRAME", send->frames, "frames, sent in order")->required();
  s->callback([send] { run_send(*send); });

  auto play = std::make_shared<PlayOptions>();
  auto* p = can->add_subcommand("play", "Replay a candump -L log with its relative timing");
  p->add_option("--bus", play->bus, uri_help)->required();
  p->add_option("FILE", play->file, "candump -L log")->required();
  p->add_option("--loop", play->loops, "play the log N times (0: forever)");
  p->add_option("--only", play->only, "play only lines of this interface");
  p->callback([play] { run_play(*play); });

  auto load = std::make_shared<BusloadOptions>();
  auto* b = can->add_subcommand("busload", "Worst-case load of each bus from a schedule file");
  b->add_option("--bitrate", load->bitrate, "nominal (arbitration) bit rate, e.g. 1M, 500k (default 1M)");
  b->add_option("--fd-bitrate", load->fd_bitrate,
                "CAN FD data-phase bit rate for BRS frames (default: --bitrate)");
  b->add_option("--budget", load->budget_percent, "warn above this load in percent (default 60)");
  b->add_flag("--json", load->json, "print JSON");
  b->add_option("SCHEDULE", load->schedule, "schedule: 'bus id len rate_hz [fd] [brs] [ext] [xN]' per line")
      ->required();
  b->callback([load] { run_busload(*load); });
}

}  // namespace

GK_REGISTER_COMMAND(can, add_can);
