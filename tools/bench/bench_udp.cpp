// bench_udp: round-trip latency of the python-can compatible UDP multicast bus between two processes.
//
//   bench_udp [--count N] [--warmup N] [--len BYTES] [--fd] [--spin] [--port P] [--json]
//
// The parent sends a ping frame (id 0x100, sequence number in the payload) through UdpBus; a forked
// child process, on its own UdpBus, answers each ping with a pong (id 0x101, same payload); the parent
// measures send -> pong received on CLOCK_MONOTONIC. Waiting is poll() on the socket (the way
// `gripkit can dump` and a real-time loop would wait), or busy polling of receive() with --spin.
// Also reports the cost of encode_datagram / decode_datagram alone.
//
// Multicast must stay inside a private network namespace: when GK_IN_NETNS is not set, the program
// re-executes itself through tests/support/netns.sh (so run it as a user who may create one).
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "hal/backends/udp/datagram.hpp"
#include "hal/backends/udp/udp_bus.hpp"

#ifndef GK_NETNS_SCRIPT
#define GK_NETNS_SCRIPT "tests/support/netns.sh"
#endif

namespace {

using gk::Status;
using gk::hal::CanFrame;
using gk::hal::udp::UdpBus;
using gk::hal::udp::UdpBusConfig;

constexpr std::uint32_t kPingId = 0x100;
constexpr std::uint32_t kPongId = 0x101;
constexpr std::uint32_t kStopId = 0x102;

struct Options {
  int count = 20000;
  int warmup = 1000;
  int len = 8;
  bool fd = false;
  bool spin = false;
  int port = 43113;
  bool json = false;
};

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "bench_udp: %s\nusage: bench_udp [--count N] [--warmup N] [--len BYTES] [--fd] [--spin] "
               "[--port P] [--json]\n",
               why);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> int {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || v < 0 || v > 100'000'000) usage(("bad value for " + a).c_str());
      return static_cast<int>(v);
    };
    if (a == "--count")
      o.count = value();
    else if (a == "--warmup")
      o.warmup = value();
    else if (a == "--len")
      o.len = value();
    else if (a == "--port")
      o.port = value();
    else if (a == "--fd")
      o.fd = true;
    else if (a == "--spin")
      o.spin = true;
    else if (a == "--json")
      o.json = true;
    else if (a == "--help" || a == "-h")
      usage("round-trip latency of the UDP multicast bus between two processes");
    else
      usage(("unknown option " + a).c_str());
  }
  if (o.count < 1) usage("--count must be >= 1");
  if (o.port < 1 || o.port > 65535) usage("--port must be 1..65535");
  const int max_len = o.fd ? 64 : 8;
  if (o.len < 4 || o.len > max_len || (o.fd && !gk::hal::is_valid_fd_len(static_cast<std::uint8_t>(o.len))))
    usage("--len must be 4..8 (classic) or an FD length 8..64 with --fd (4 bytes hold the sequence number)");
  return o;
}

void open_bus(UdpBus& bus, const char* name, const Options& o) {
  UdpBusConfig cfg;
  cfg.name = name;
  cfg.port = static_cast<std::uint16_t>(o.port);
  if (bus.open(cfg) != Status::kOk) {
    std::fprintf(stderr, "bench_udp: cannot open the bus: %s\n", bus.error_text());
    std::exit(1);
  }
}

// Waits for one frame with `id` (other frames are skipped). Returns false after `timeout_ns`.
bool wait_frame(UdpBus& bus, std::uint32_t id, CanFrame& out, bool spin, std::int64_t timeout_ns) {
  const std::int64_t deadline = mono_ns() + timeout_ns;
  for (;;) {
    while (bus.receive(out) == Status::kOk) {
      if (out.id == id) return true;
    }
    const std::int64_t left = deadline - mono_ns();
    if (left <= 0) return false;
    if (!spin) {
      pollfd p{bus.fd(), POLLIN, 0};
      (void)poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left / 1'000'000 + 1, 1000)));
    }
  }
}

int run_pong(const Options& o, int ready_fd) {
  UdpBus bus;
  open_bus(bus, "pong", o);
  const char ok = 'r';
  if (write(ready_fd, &ok, 1) != 1) return 1;
  close(ready_fd);
  CanFrame f;
  for (;;) {
    if (!wait_frame(bus, kPingId, f, o.spin, 10'000'000'000LL)) return 1;  // parent gone
    if (f.len == 0) return 0;                                              // stop
    f.id = kPongId;
    if (bus.send(f, 0) != Status::kOk) return 1;
  }
}

double percentile(const std::vector<double>& sorted, double p) {
  const double idx = p / 100.0 * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (idx - static_cast<double>(lo));
}

void codec_cost(const Options& o, double& encode_ns, double& decode_ns) {
  CanFrame f;
  f.id = 0x123;
  f.len = static_cast<std::uint8_t>(o.len);
  f.fd = o.fd;
  std::uint8_t buf[gk::hal::udp::kMaxEncodedDatagram];
  std::size_t n = 0;
  constexpr int kIters = 1'000'000;
  std::int64_t t0 = mono_ns();
  for (int i = 0; i < kIters; ++i) {
    f.data[0] = static_cast<std::uint8_t>(i);
    n += gk::hal::udp::encode_datagram(f, buf).value_or(0);
  }
  encode_ns = static_cast<double>(mono_ns() - t0) / kIters;
  const std::size_t len = gk::hal::udp::encode_datagram(f, buf).value_or(0);
  CanFrame out;
  std::uint32_t sum = 0;
  t0 = mono_ns();
  for (int i = 0; i < kIters; ++i) {
    buf[len - 1] = static_cast<std::uint8_t>(0xC2 | (i & 1));  // esi false/true: same work, no hoisting
    if (gk::hal::udp::decode_datagram(std::span<const std::uint8_t>(buf, len), out) == Status::kOk)
      sum += out.id;
  }
  decode_ns = static_cast<double>(mono_ns() - t0) / kIters;
  if (sum == 42 && n == 42) std::printf("\n");  // keep the loops
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (std::getenv("GK_IN_NETNS") == nullptr) {
    std::vector<char*> args;
    args.push_back(const_cast<char*>(GK_NETNS_SCRIPT));
    for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execv(GK_NETNS_SCRIPT, args.data());
    std::fprintf(stderr, "bench_udp: cannot run %s: %s (multicast only inside a private network namespace)\n",
                 GK_NETNS_SCRIPT, std::strerror(errno));
    return 1;
  }

  int ready[2];
  if (pipe(ready) != 0) return 1;
  const pid_t child = fork();
  if (child < 0) return 1;
  if (child == 0) {
    close(ready[0]);
    _exit(run_pong(o, ready[1]));
  }
  close(ready[1]);
  char c = 0;
  if (read(ready[0], &c, 1) != 1) {
    std::fprintf(stderr, "bench_udp: the pong process did not start\n");
    return 1;
  }
  UdpBus bus;
  open_bus(bus, "ping", o);

  CanFrame ping;
  ping.id = kPingId;
  ping.len = static_cast<std::uint8_t>(o.len);
  ping.fd = o.fd;
  ping.brs = o.fd;
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(o.count));
  int lost = 0;
  for (int i = 0; i < o.warmup + o.count; ++i) {
    std::memcpy(ping.data.data(), &i, sizeof i);
    const std::int64_t t0 = mono_ns();
    if (bus.send(ping, 0) != Status::kOk) {
      ++lost;
      continue;
    }
    CanFrame pong;
    bool matched = false;
    while (wait_frame(bus, kPongId, pong, o.spin, 1'000'000'000LL)) {
      int seq = -1;
      std::memcpy(&seq, pong.data.data(), sizeof seq);
      if (seq == i) {
        matched = true;
        break;
      }
    }
    const std::int64_t t1 = mono_ns();
    if (!matched) {
      ++lost;
      continue;
    }
    if (i >= o.warmup) rtt_us.push_back(static_cast<double>(t1 - t0) / 1000.0);
  }
  CanFrame stop;
  stop.id = kPingId;  // len 0 ping: the pong process exits
  (void)bus.send(stop, 0);
  int status = 0;
  waitpid(child, &status, 0);
  (void)kStopId;

  if (rtt_us.empty()) {
    std::fprintf(stderr, "bench_udp: no round trip completed (%d lost)\n", lost);
    return 1;
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  double mean = 0;
  for (double v : rtt_us) mean += v;
  mean /= static_cast<double>(rtt_us.size());
  double enc = 0, dec = 0;
  codec_cost(o, enc, dec);
  const double p50 = percentile(rtt_us, 50), p90 = percentile(rtt_us, 90), p99 = percentile(rtt_us, 99),
               p999 = percentile(rtt_us, 99.9);
  if (o.json) {
    std::printf(
        "{\"count\": %zu, \"lost\": %d, \"len\": %d, \"fd\": %s, \"wait\": \"%s\", \"rtt_us\": {\"min\": "
        "%.2f, "
        "\"p50\": %.2f, \"p90\": %.2f, \"p99\": %.2f, \"p99_9\": %.2f, \"max\": %.2f, \"mean\": %.2f}, "
        "\"encode_ns\": %.1f, \"decode_ns\": %.1f, \"rcvbuf_bytes\": %d}\n",
        rtt_us.size(), lost, o.len, o.fd ? "true" : "false", o.spin ? "spin" : "poll", rtt_us.front(), p50,
        p90, p99, p999, rtt_us.back(), mean, enc, dec, bus.rcvbuf_bytes());
  } else {
    std::printf("UDP multicast bus round trip, 2 processes, %zu pings of %d bytes%s, wait by %s, %d lost\n",
                rtt_us.size(), o.len, o.fd ? " (FD)" : "", o.spin ? "busy polling" : "poll()", lost);
    std::printf("  rtt us: min %.1f  p50 %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  max %.1f  mean %.1f\n",
                rtt_us.front(), p50, p90, p99, p999, rtt_us.back(), mean);
    std::printf("  codec: encode %.0f ns, decode %.0f ns per frame; SO_RCVBUF granted %d bytes\n", enc, dec,
                bus.rcvbuf_bytes());
  }
  return lost > 0 ? 1 : 0;
}
