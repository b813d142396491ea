// gripkit-fw: the firmware (firmware/runtime's Firmware, the code the lockstep HIL runs) as a Linux process
// on real buses, ticked by a periodic thread (SCHED_FIFO + mlockall when permitted). See docs/hil.md.
//
//   gripkit-fw --bus arm=udp://239.74.163.2:43113 --bus tool=udp://239.74.163.2:43115
//              --bus host=udp://239.74.163.2:43116 --config FILE [--stats] [--period-us 1000]
//   gripkit-fw --udp --config config/firmware/sim-cell.json      (the gripkit-sim --realtime default buses)
// Runs until SIGINT/SIGTERM (or --duration), then stops the thread, prints the final figures and exits 0.
// Prints one line per change of the safety state, the latched faults or the sequencer phase/outcome.
// Exit status: 0 clean shutdown, 1 run-time failure (a bus cannot be opened, the JSON write failed), 2 bad
// arguments, no --config, or refused parameters (one line naming the problem).
#include <signal.h>
#include <sys/random.h>
#include <time.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "firmware/runtime/config/config_loader.hpp"
#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/fault_codes.hpp"
#include "firmware/runtime/firmware.hpp"
#include "firmware/runtime/time_source.hpp"
#include "hal/backends/bus_factory.hpp"
#include "hal/platform/clock.hpp"
#include "hal/platform/periodic_thread.hpp"
#include "hal/platform/realtime.hpp"
#include "host/link/vocabulary.hpp"

namespace {

using json = nlohmann::json;

std::atomic<bool> g_stop{false};
gk::hal::PeriodicThread* g_thread = nullptr;
void on_signal(int) {
  g_stop.store(true);
  if (g_thread) g_thread->request_stop();
}

constexpr const char* kBusNames[] = {"arm", "hand", "tool", "host"};
constexpr const char* kDefaultUdp[] = {"udp://239.74.163.2:43113", "udp://239.74.163.2:43114",
                                       "udp://239.74.163.2:43115", "udp://239.74.163.2:43116"};

int usage_error(const std::string& what) {
  std::fprintf(stderr, "gripkit-fw: %s\n", what.c_str());
  return 2;
}

class MonotonicSource final : public gk::fw::TimeSource {
 public:
  gk::TimeNs now_ns() override { return gk::hal::monotonic_ns(); }
};

// What the main thread prints: a copy the RT thread publishes every kSnapshotTicks under a try_lock.
struct FirmwareSnapshot {
  gk::TimeNs now_ns = 0;
  gk::fw::SafetyState safety = gk::fw::SafetyState::kNotReady;
  std::uint32_t fault_total = 0;
  std::uint8_t latched = 0;
  std::uint16_t first_fault = 0;
  gk::fw::SequencerPhase phase = gk::fw::SequencerPhase::kIdle;
  gk::fw::GraspOutcome outcome = gk::fw::GraspOutcome::kNone;
  gk::fw::GraspReason reason = gk::fw::GraspReason::kNone;
  std::uint32_t command_id = 0;
  gk::hal::DeviceState arm = gk::hal::DeviceState::kAbsent, gripper = gk::hal::DeviceState::kAbsent,
                       ft = gk::hal::DeviceState::kAbsent, hand = gk::hal::DeviceState::kAbsent;
  std::array<gk::fw::FaultRecord, 8> faults{};
};

struct Loop {
  gk::fw::Firmware* fw = nullptr;
  std::mutex mutex;
  FirmwareSnapshot snapshot;
  std::uint64_t ticks = 0;
  gk::TimeNs t0 = 0;
};
constexpr std::uint64_t kSnapshotTicks = 20;

void body(void* ctx, const gk::Tick& tick) {
  auto* loop = static_cast<Loop*>(ctx);
  gk::fw::Firmware& fw = *loop->fw;
  fw.tick(tick.now_ns);
  if (++loop->ticks % kSnapshotTicks != 0) return;
  if (!loop->mutex.try_lock()) return;
  FirmwareSnapshot& s = loop->snapshot;
  const auto& safety = fw.topics().safety.latest();
  const auto& seq = fw.topics().sequencer.latest();
  s.now_ns = tick.now_ns;
  s.safety = safety.state;
  s.fault_total = safety.fault_total;
  s.latched = static_cast<std::uint8_t>(safety.latched.size());
  s.first_fault =
      safety.latched.empty() ? 0 : gk::fw::fault_code(safety.latched[0].code, safety.latched[0].index);
  for (std::size_t i = 0; i < s.faults.size(); ++i)
    s.faults[i] = i < safety.latched.size() ? safety.latched[i] : gk::fw::FaultRecord{};
  s.phase = seq.phase;
  s.outcome = seq.outcome;
  s.reason = seq.reason;
  s.command_id = seq.command_id;
  s.arm = fw.arm() ? fw.arm_driver().health().state : gk::hal::DeviceState::kAbsent;
  s.gripper = fw.gripper() ? fw.gripper_driver().health().state : gk::hal::DeviceState::kAbsent;
  s.ft = fw.ft_sensor() ? fw.ft_driver().health().state : gk::hal::DeviceState::kAbsent;
  s.hand = fw.hand() ? fw.hand_driver().health().state : gk::hal::DeviceState::kAbsent;
  loop->mutex.unlock();
}

double us(gk::DurationNs ns) {
  return static_cast<double>(ns) * 1e-3;
}

void print_timing(const gk::hal::PeriodicStats& s, const char* prefix) {
  std::printf(
      "%s %llu ticks, wake-up latency p50 %.1f p99 %.1f max %.1f us, tick cost p50 %.1f p99 %.1f max %.1f "
      "us, "
      "%llu overruns, %llu skipped\n",
      prefix, static_cast<unsigned long long>(s.ticks), us(s.wake_latency.percentile_ns(0.5)),
      us(s.wake_latency.percentile_ns(0.99)), us(s.wake_latency.max_ns()), us(s.cost.percentile_ns(0.5)),
      us(s.cost.percentile_ns(0.99)), us(s.cost.max_ns()), static_cast<unsigned long long>(s.overruns),
      static_cast<unsigned long long>(s.skipped));
  std::fflush(stdout);
}

json histogram_json(const gk::hal::LatencyHistogram& h) {
  return {{"count", h.count()},
          {"p50_us", us(h.percentile_ns(0.5))},
          {"p99_us", us(h.percentile_ns(0.99))},
          {"p999_us", us(h.percentile_ns(0.999))},
          {"max_us", us(h.max_ns())},
          {"mean_us", us(h.mean_ns())}};
}

void print_changes(const FirmwareSnapshot& s, const FirmwareSnapshot& before, gk::TimeNs t0) {
  const double t = gk::to_seconds(s.now_ns - t0);
  if (s.safety != before.safety)
    std::printf("gripkit-fw: t=%.3f s safety %s\n", t, gk::fw::to_string(s.safety));
  if (s.fault_total != before.fault_total || s.latched != before.latched) {
    std::printf("gripkit-fw: t=%.3f s %u fault(s) latched (%u since start)", t,
                static_cast<unsigned>(s.latched), static_cast<unsigned>(s.fault_total));
    for (std::size_t i = 0; i < s.latched && i < s.faults.size(); ++i) {
      const auto& f = s.faults[i];
      const std::uint16_t code = gk::fw::fault_code(f.code, f.index);
      std::printf("  0x%04X %s (%s)", code, gk::host::link::fault_name(code),
                  gk::host::link::to_string(gk::fw::device_of(f)));
    }
    std::printf("\n");
  }
  if (s.phase != before.phase || s.outcome != before.outcome) {
    std::printf("gripkit-fw: t=%.3f s sequencer %s, outcome %s (%s), command %u\n", t,
                gk::fw::to_string(s.phase), gk::fw::to_string(s.outcome),
                gk::host::link::to_string(gk::fw::to_wire(s.reason)), static_cast<unsigned>(s.command_id));
  }
  if (s.arm != before.arm || s.gripper != before.gripper || s.ft != before.ft || s.hand != before.hand) {
    std::printf("gripkit-fw: t=%.3f s devices arm %s, gripper %s, ft %s, hand %s\n", t,
                gk::hal::to_string(s.arm), gk::hal::to_string(s.gripper), gk::hal::to_string(s.ft),
                gk::hal::to_string(s.hand));
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> bus_specs;
  std::string config_file, json_out;
  bool stats = false, udp_defaults = false, no_rt = false;
  std::optional<std::int64_t> period_us;
  std::optional<double> duration;
  double stats_interval = 5.0;
  int priority = 80, cpu = -1;
  CLI::App app{"gripkit-fw: the gripkit firmware as a process on real buses (periodic SCHED_FIFO thread)"};
  app.add_option("--bus", bus_specs,
                 "NAME=URI for bus arm, hand, tool or host: udp://GROUP:PORT or socketcan://IFACE")
      ->type_name("NAME=URI");
  app.add_flag(
      "--udp", udp_defaults,
      "buses not given default to gripkit-sim --realtime's: udp://239.74.163.2:43113 (arm), :43114 (hand), "
      ":43115 (tool), :43116 (host)");
  app.add_option("--config", config_file, "firmware parameters (JSON; docs/firmware.md); required");
  app.add_flag("--stats", stats,
               "per-tick timing statistics (wake-up latency, tick cost) and per-module costs");
  app.add_option("--stats-interval", stats_interval,
                 "with --stats: a timing line every S seconds (0: only at exit)");
  app.add_option("--period-us", period_us, "base tick period in us (default: 1e6 / executive.base_rate_hz)");
  app.add_option("--duration", duration, "stop after S seconds (default: until SIGINT/SIGTERM)");
  app.add_option("--priority", priority, "SCHED_FIFO priority 1..99 (when permitted)");
  app.add_option("--cpu", cpu, "pin the firmware thread to this CPU");
  app.add_flag("--no-rt", no_rt, "do not ask for SCHED_FIFO or mlockall");
  app.add_option("--json", json_out, "write the final figures (timing, module costs, faults) as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
  if (priority < 1 || priority > 99) return usage_error("--priority must be in 1..99");
  if (duration && !(*duration > 0.0)) return usage_error("--duration must be > 0");
  if (!(stats_interval >= 0.0 && stats_interval <= 1e6))
    return usage_error("--stats-interval must be in [0, 1e6] s");
  if (duration && *duration > 1e9) return usage_error("--duration must be <= 1e9 s");

  // Parameters: always from a file, so a robot never runs on compiled-in defaults by accident.
  gk::fw::Params params;
  if (config_file.empty())
    return usage_error("--config FILE is required (e.g. config/firmware/sim-cell.json)");
  {
    const gk::fw::LoadResult r = gk::fw::load_params_file(config_file.c_str(), params);
    if (!r.ok) return usage_error("--config " + config_file + ": " + r.message.data());
  }
  if (period_us) {
    if (*period_us <= 0 || 1'000'000 % *period_us != 0) {
      return usage_error("--period-us must divide 1,000,000 (a whole base rate in Hz)");
    }
    params.executive.base_rate_hz = static_cast<std::int32_t>(1'000'000 / *period_us);
  }
  // This boot's host-link session: a fresh random value unless the file fixes one (host.boot_nonce), so
  // host commands recorded during an earlier run are refused (docs/can-protocol.md).
  if (params.host.boot_nonce == 0) {
    std::uint32_t nonce = 0;
    for (int tries = 0; nonce == 0 && tries < 8; ++tries) {
      if (getrandom(&nonce, sizeof nonce, 0) != static_cast<ssize_t>(sizeof nonce)) nonce = 0;
      nonce &= 0x7FFFFFFFu;
    }
    if (nonce == 0) {
      std::fprintf(stderr, "gripkit-fw: cannot draw a boot nonce (getrandom failed); set host.boot_nonce\n");
      return 1;
    }
    params.host.boot_nonce = static_cast<std::int32_t>(nonce);
  }
  const gk::fw::ParamError perr = gk::fw::validate(params);
  if (!perr.ok()) {
    return usage_error(std::string("parameters refused: ") + perr.field +
                       (perr.index >= 0 ? "[" + std::to_string(perr.index) + "]" : std::string()) + ": " +
                       perr.reason);
  }

  // Buses.
  std::map<std::string, std::string> uris;
  if (udp_defaults) {
    for (std::size_t i = 0; i < 4; ++i) uris[kBusNames[i]] = kDefaultUdp[i];
  }
  for (const std::string& spec : bus_specs) {
    const std::size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      return usage_error("bad --bus '" + spec + "': expected NAME=URI");
    const std::string name = spec.substr(0, eq), uri = spec.substr(eq + 1);
    bool known = false;
    for (const char* n : kBusNames) known = known || name == n;
    if (!known)
      return usage_error("bad --bus '" + spec + "': unknown bus '" + name + "' (arm, hand, tool, host)");
    gk::hal::BusUri parsed;
    std::string error;
    if (!gk::hal::parse_bus_uri(uri, parsed, error)) return usage_error("bad --bus '" + spec + "': " + error);
    if (parsed.kind == gk::hal::BusUri::Kind::kInproc) {
      return usage_error("bad --bus '" + spec +
                         "': inproc buses exist only inside one process (use gripkit run)");
    }
    if (std::count_if(bus_specs.begin(), bus_specs.end(),
                      [&](const std::string& o) { return o.rfind(name + "=", 0) == 0; }) > 1) {
      return usage_error("--bus " + name + "= given more than once");
    }
    uris[name] = uri;
  }
  const bool need[4] = {params.arm.enabled, params.hand.enabled, params.gripper.enabled || params.ft.enabled,
                        params.host.enabled};
  for (std::size_t i = 0; i < 4; ++i) {
    if (need[i] && !uris.count(kBusNames[i])) {
      return usage_error(std::string("no bus for ") + kBusNames[i] + " (--bus " + kBusNames[i] +
                         "=URI, or --udp)");
    }
  }
  // The JSON file is opened now, so a bad path is refused before the firmware starts.
  std::ofstream json_file;
  if (!json_out.empty()) {
    json_file.open(json_out);
    if (!json_file) return usage_error("--json " + json_out + ": cannot open for writing");
  }
  std::map<std::string, std::unique_ptr<gk::hal::CanBus>> buses;
  for (std::size_t i = 0; i < 4; ++i) {
    if (!need[i]) continue;
    gk::hal::BusOptions bo;
    bo.name = kBusNames[i];
    gk::hal::OpenedBus opened = gk::hal::open_bus(uris[kBusNames[i]], bo);
    if (!opened) {
      std::fprintf(stderr, "gripkit-fw: bus %s (%s): %s\n", kBusNames[i], uris[kBusNames[i]].c_str(),
                   opened.error.c_str());
      return opened.status == gk::Status::kInvalid ? 2 : 1;
    }
    buses[kBusNames[i]] = std::move(opened.bus);
  }
  auto bus = [&](const char* n) { return buses.count(n) ? buses[n].get() : nullptr; };

  // The firmware (large: static storage, never the stack).
  static gk::fw::Firmware fw;
  gk::fw::ParamError err;
  if (fw.configure(params, {bus("arm"), bus("hand"), bus("tool"), bus("host")}, &err) != gk::Status::kOk) {
    return usage_error(std::string("firmware refused the configuration: ") + err.field + ": " + err.reason);
  }
  MonotonicSource cost_clock;
  if (stats) fw.set_time_source(&cost_clock);

  // Real time: lock memory (process-wide), then the periodic thread makes itself SCHED_FIFO.
  gk::hal::RealtimeReport mem;
  if (!no_rt) gk::hal::lock_process_memory(mem);
  gk::hal::PeriodicConfig pc;
  pc.period_ns = fw.base_period_ns();
  pc.realtime.fifo = !no_rt;
  pc.realtime.priority = priority;
  pc.realtime.cpu = cpu;
  static Loop loop;
  loop.fw = &fw;
  static gk::hal::PeriodicThread thread;
  g_thread = &thread;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  loop.t0 = gk::hal::monotonic_ns();
  if (thread.start(pc, body, &loop) != gk::Status::kOk) {
    std::fprintf(stderr, "gripkit-fw: cannot start the periodic thread\n");
    return 1;
  }
  const gk::hal::RealtimeReport& rt = thread.realtime();
  std::printf("gripkit-fw: running at %d Hz (period %lld us)", params.executive.base_rate_hz,
              static_cast<long long>(pc.period_ns / 1000));
  for (std::size_t i = 0; i < 4; ++i) {
    if (need[i]) std::printf("  %s=%s", kBusNames[i], uris[kBusNames[i]].c_str());
  }
  std::printf("\ngripkit-fw: %s, %s\n",
              rt.fifo ? ("SCHED_FIFO " + std::to_string(rt.priority)).c_str() : "SCHED_OTHER",
              mem.memory_locked ? "memory locked" : "memory not locked");
  if (!mem.ok()) std::printf("gripkit-fw: warning: %s\n", mem.warning.data());
  if (!rt.ok()) std::printf("gripkit-fw: warning: %s\n", rt.warning.data());
  std::fflush(stdout);

  // Main thread: report changes, timing lines, wait for the stop.
  FirmwareSnapshot last{};
  last.arm = last.gripper = last.ft = last.hand = gk::hal::DeviceState::kAbsent;
  gk::TimeNs next_stats = loop.t0 + gk::from_seconds(stats_interval > 0 ? stats_interval : 1e9);
  const gk::TimeNs end = duration ? loop.t0 + gk::from_seconds(*duration) : INT64_MAX;
  while (!g_stop.load()) {
    timespec ts{0, 50'000'000};
    nanosleep(&ts, nullptr);
    FirmwareSnapshot s;
    {
      std::lock_guard<std::mutex> lock(loop.mutex);
      s = loop.snapshot;
    }
    if (s.now_ns != 0) {
      print_changes(s, last, loop.t0);
      last = s;
    }
    const gk::TimeNs now = gk::hal::monotonic_ns();
    if (stats && stats_interval > 0 && now >= next_stats) {
      print_timing(thread.snapshot(), "gripkit-fw: timing:");
      next_stats += gk::from_seconds(stats_interval);
    }
    if (now >= end) break;
  }
  thread.request_stop();
  thread.join();
  g_thread = nullptr;

  const gk::hal::PeriodicStats final_stats = thread.snapshot();
  const gk::fw::Executive& ex = fw.executive();
  std::printf(
      "gripkit-fw: stopped after %.3f s; safety %s, %zu fault(s) latched, sequencer %s\n",
      gk::to_seconds(gk::hal::monotonic_ns() - loop.t0), gk::fw::to_string(fw.topics().safety.latest().state),
      fw.topics().safety.latest().latched.size(), gk::fw::to_string(fw.topics().sequencer.latest().phase));
  const gk::hal::HostLinkAuth auth = fw.host_endpoint().auth();
  if (params.host.enabled) {
    std::printf(
        "gripkit-fw: host link session %08x, last host counter %u; refused: bad MAC %u, stale counter %u, "
        "wrong session %u\n",
        auth.session, auth.host_counter, auth.bad_mac, auth.stale_counter, auth.wrong_session);
  }
  if (stats) {
    print_timing(final_stats, "gripkit-fw: timing:");
    for (std::size_t i = 0; i < ex.module_count(); ++i) {
      const auto& e = ex.entry(i);
      std::printf("gripkit-fw:   %-16s runs %8llu  cost p50 %7.2f p99 %7.2f max %8.2f us\n", e.module->name(),
                  static_cast<unsigned long long>(e.runs), us(e.cost.percentile_ns(0.5)),
                  us(e.cost.percentile_ns(0.99)), us(e.cost.max_ns()));
    }
  }
  if (!json_out.empty()) {
    json j;
    j["rate_hz"] = params.executive.base_rate_hz;
    j["sched_fifo"] = rt.fifo;
    j["priority"] = rt.priority;
    j["memory_locked"] = mem.memory_locked;
    j["warnings"] = std::string(mem.warning.data()) + (mem.ok() || rt.ok() ? "" : "; ") + rt.warning.data();
    j["ticks"] = final_stats.ticks;
    j["overruns"] = final_stats.overruns;
    j["skipped"] = final_stats.skipped;
    j["wake_latency"] = histogram_json(final_stats.wake_latency);
    j["tick_cost"] = histogram_json(final_stats.cost);
    j["modules"] = json::array();
    for (std::size_t i = 0; i < ex.module_count(); ++i) {
      const auto& e = ex.entry(i);
      j["modules"].push_back({{"name", e.module->name()},
                              {"runs", e.runs},
                              {"p50_us", us(e.cost.percentile_ns(0.5))},
                              {"p99_us", us(e.cost.percentile_ns(0.99))},
                              {"max_us", us(e.cost.max_ns())}});
    }
    j["host_link"] = {{"session", auth.session},
                      {"host_counter", auth.host_counter},
                      {"rejected",
                       {{"bad_mac", auth.bad_mac},
                        {"stale_counter", auth.stale_counter},
                        {"wrong_session", auth.wrong_session}}}};
    const auto& safety = fw.topics().safety.latest();
    j["safety"] = gk::fw::to_string(safety.state);
    j["faults"] = json::array();
    for (const auto& f : safety.latched) {
      const std::uint16_t code = gk::fw::fault_code(f.code, f.index);
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%04X", code);
      j["faults"].push_back({{"code", hex},
                             {"name", gk::host::link::fault_name(code)},
                             {"device", gk::host::link::to_string(gk::fw::device_of(f))},
                             {"time_s", gk::to_seconds(f.time_ns - loop.t0)}});
    }
    json_file << j.dump(2) << "\n";
    json_file.close();
    if (!json_file) {
      std::fprintf(stderr, "gripkit-fw: --json %s: write failed\n", json_out.c_str());
      return 1;
    }
  }
  return 0;
}
