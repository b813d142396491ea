// Simulated frames per second of wall time on the in-process bus, driven as the lockstep harness does:
// every iteration is one 1 ms tick (queue frames, advance the bus, drain every endpoint).
// Counters: frames/s = simulated frames per wall second; x_realtime = virtual seconds per wall second.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "hal/backends/inproc/inproc_bus.hpp"

namespace {

using gk::Status;
using gk::TimeNs;
using gk::hal::CanFrame;
namespace inproc = gk::hal::inproc;

CanFrame make_frame(std::uint32_t id, std::uint8_t len, bool fd) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.fd = fd;
  f.brs = fd;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

enum class Load { kSaturated, kSchedule };

struct Setup {
  int endpoints = 2;
  bool log = false;
  bool faults = false;
  bool fd = false;
  Load load = Load::kSaturated;
};

void run(benchmark::State& state, const Setup& s) {
  inproc::InprocBus bus(
      {.rates = {.nominal_bps = 1'000'000, .data_bps = s.fd ? 5'000'000u : 1'000'000u}, .seed = 1});
  std::vector<std::unique_ptr<inproc::InprocEndpoint>> eps;
  for (int i = 0; i < s.endpoints; ++i) eps.push_back(std::make_unique<inproc::InprocEndpoint>(bus));
  inproc::LogDigest digest;
  if (s.log) bus.set_log_sink(&digest);
  if (s.faults) {
    bus.add_fault({.kind = inproc::FaultKind::kErrorFrames, .probability = 0.01});
    bus.add_fault({.kind = inproc::FaultKind::kDrop, .probability = 0.01});
    bus.add_fault({.kind = inproc::FaultKind::kDelay, .probability = 0.05, .jitter_ns = gk::us(200)});
    bus.add_fault({.kind = inproc::FaultKind::kCorrupt, .probability = 0.01});
  }
  const std::uint8_t len = s.fd ? 64 : 8;
  CanFrame out;
  const std::uint64_t frames0 = bus.stats().frames.value();
  const TimeNs t0 = bus.now();
  std::uint64_t tick = 0;
  for (auto _ : state) {
    for (int i = 0; i < s.endpoints; ++i) {
      inproc::InprocEndpoint& ep = *eps[static_cast<std::size_t>(i)];
      const auto id = static_cast<std::uint32_t>(0x100 + 0x10 * i);
      if (s.load == Load::kSaturated) {
        while (ep.tx_pending() < 8) ep.send(make_frame(id, len, s.fd), inproc::kNoDeadline);
      } else if ((tick + static_cast<std::uint64_t>(i)) % 2 == 0) {  // a schedule: each node every 2nd tick
        for (int k = 0; k < 8 / s.endpoints + 1; ++k)
          ep.send(make_frame(id + static_cast<std::uint32_t>(k), len, s.fd), bus.now() + gk::ms(2));
      }
    }
    bus.advance_by(gk::ms(1));
    for (auto& ep : eps) {
      while (ep->receive(out) == Status::kOk) benchmark::DoNotOptimize(out.data[0]);
    }
    ++tick;
  }
  const auto frames = static_cast<double>(bus.stats().frames.value() - frames0);
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["x_realtime"] =
      benchmark::Counter(gk::to_seconds(bus.now() - t0), benchmark::Counter::kIsRate);
  state.counters["load"] = bus.load_total();
  benchmark::DoNotOptimize(digest.digest());
}

void BM_Classic2(benchmark::State& st) {
  run(st, {.endpoints = 2});
}
void BM_Classic2Log(benchmark::State& st) {
  run(st, {.endpoints = 2, .log = true});
}
void BM_Classic8LogFaults(benchmark::State& st) {
  run(st, {.endpoints = 8, .log = true, .faults = true});
}
void BM_Classic16(benchmark::State& st) {
  run(st, {.endpoints = 16});
}
void BM_Fd64Brs4Log(benchmark::State& st) {
  run(st, {.endpoints = 4, .log = true, .fd = true});
}
void BM_Schedule4Log(benchmark::State& st) {
  run(st, {.endpoints = 4, .log = true, .load = Load::kSchedule});
}

BENCHMARK(BM_Classic2)->UseRealTime();
BENCHMARK(BM_Classic2Log)->UseRealTime();
BENCHMARK(BM_Classic8LogFaults)->UseRealTime();
BENCHMARK(BM_Classic16)->UseRealTime();
BENCHMARK(BM_Fd64Brs4Log)->UseRealTime();
BENCHMARK(BM_Schedule4Log)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
