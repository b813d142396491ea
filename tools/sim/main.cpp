// gripkit-sim: runs a scenario's plant and emulated devices (CiA 402 drives, Allegro hand, SMP gripper,
// F/T sensor) as a process on any bus URIs. See docs/simulator.md.
//
//   gripkit-sim --scenario pick-box                       lockstep on in-process buses, as fast as it goes
//   gripkit-sim --scenario pick-box --realtime            paced to the wall clock on the UDP buses
//   gripkit-sim --scenario hand-sphere --bus hand=udp://239.74.163.2:43114 --realtime --duration 0
//   gripkit-sim --list-scenarios
// Exit status: 0 done, 1 run-time failure (plant fault, bus cannot be opened), 2 bad arguments or
// scenario.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/backends/bus_factory.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"
#include "tools/gripkit/config_dir_option.hpp"
#include "tools/gripkit/sim_camera_streamer.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

constexpr const char* kDefaultUdp[] = {"udp://239.74.163.2:43113", "udp://239.74.163.2:43114",
                                       "udp://239.74.163.2:43115", "udp://239.74.163.2:43116"};

struct Args {
  std::string scenario;
  std::vector<std::string> buses;
  bool realtime = false;
  std::string camera_socket;  // stream the scenario's stereo camera here (tools/gripkit/camera_stream.hpp)
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  std::string log_dir;
  bool list = false;
  bool quiet = false;
  double progress_s = 1.0;
};

int usage_error(const std::string& what) {
  std::fprintf(stderr, "gripkit-sim: %s\n", what.c_str());
  return 2;
}

std::timespec add_ns(std::timespec t, std::int64_t ns) {
  const std::int64_t total = static_cast<std::int64_t>(t.tv_nsec) + ns;
  t.tv_sec += static_cast<std::time_t>(total / 1'000'000'000);
  t.tv_nsec = static_cast<long>(total % 1'000'000'000);
  return t;
}

std::uint64_t bus_frames(const gk::sim::Simulator& sim, const std::string& name) {
  if (const auto* b = sim.inproc_bus(name)) return b->stats().frames.value();
  if (const auto* e = sim.external_bus(name)) return e->frames_in() + e->frames_out();
  return 0;
}

void print_progress(const gk::sim::Simulator& sim, const char* prefix) {
  std::printf("%s t=%9.3f s  rtf %6.2f", prefix, gk::to_seconds(sim.now()), sim.stats().real_time_factor());
  for (const std::string& b : sim.bus_names()) {
    std::printf("  %s %llu", b.c_str(), static_cast<unsigned long long>(bus_frames(sim, b)));
  }
  std::printf(" frames\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"gripkit-sim: the simulated robot (Simbody plant + emulated CAN devices) as a process"};
  app.add_option("-s,--scenario", a.scenario,
                 "scenario name (in the config directory's scenarios/) or JSON file");
  gk::tools::add_config_dir_option(app);
  app.add_option("--bus", a.buses,
                 "NAME=URI for bus arm, hand, tool or host: udp://GROUP:PORT, socketcan://IFACE or inproc "
                 "(repeatable)")
      ->type_name("NAME=URI");
  app.add_flag("--realtime", a.realtime,
               "pace virtual time to the wall clock; buses default to udp://239.74.163.2:43113 (arm), :43114 "
               "(hand), :43115 (tool), :43116 (host) instead of inproc");
  app.add_option("--camera-socket", a.camera_socket,
                 "render the scenario's stereo camera and stream the frames on this Unix socket (gripkit "
                 "vision --camera unix:PATH)");
  app.add_option("--duration", a.duration,
                 "seconds of virtual time (default: the scenario's; 0: until SIGINT)");
  app.add_option("--seed", a.seed, "seed (default: the scenario's)");
  app.add_option("--log-dir", a.log_dir, "write each bus as a candump -L log DIR/<bus>.log");
  app.add_option("--progress", a.progress_s, "progress line every S seconds of virtual time (0: none)");
  app.add_flag("--list-scenarios", a.list, "list the scenarios with a one-line description");
  app.add_flag("-q,--quiet", a.quiet, "no progress or summary output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }

  if (a.list) {
    for (const gk::sim::ScenarioInfo& s : gk::sim::list_scenarios()) {
      std::printf("%-20s %s\n", s.name.c_str(), s.description.c_str());
    }
    return 0;
  }
  if (a.scenario.empty()) return usage_error("--scenario is required (see --list-scenarios)");
  if (a.duration && (*a.duration < 0.0 || *a.duration > 1e7))
    return usage_error("--duration must be in [0, 1e7] s");
  if (!(a.progress_s >= 0.0 && a.progress_s <= 1e6)) return usage_error("--progress must be in [0, 1e6] s");

  const auto& names = gk::sim::simulator_bus_names();
  gk::sim::SimulatorOptions opt;
  if (a.realtime) {
    for (std::size_t i = 0; i < names.size(); ++i) opt.bus_uris[names[i]] = kDefaultUdp[i];
  }
  for (const std::string& spec : a.buses) {
    const std::size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
      return usage_error("bad --bus '" + spec + "': expected NAME=URI");
    }
    const std::string name = spec.substr(0, eq), uri = spec.substr(eq + 1);
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      return usage_error("bad --bus '" + spec + "': unknown bus '" + name + "' (arm, hand, tool, host)");
    }
    if (uri != "inproc" && uri.rfind("inproc:", 0) != 0) {
      gk::hal::BusUri parsed;
      std::string error;
      if (!gk::hal::parse_bus_uri(uri, parsed, error))
        return usage_error("bad --bus '" + spec + "': " + error);
    }
    if (std::count_if(a.buses.begin(), a.buses.end(),
                      [&](const std::string& o) { return o.rfind(name + "=", 0) == 0; }) > 1) {
      return usage_error("--bus " + name + "= given more than once");
    }
    opt.bus_uris[name] = uri;
  }
  opt.seed = a.seed;
  opt.log_dir = a.log_dir;

  gk::sim::Scenario scenario;
  try {
    scenario = gk::sim::load_scenario(a.scenario);
  } catch (const gk::sim::ScenarioError& e) {
    return usage_error(e.what());
  }
  const double duration = a.duration.value_or(scenario.duration_s);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    gk::sim::Simulator sim(scenario, opt);
    std::unique_ptr<gk::tools::SimCameraStreamer> camera;
    if (!a.camera_socket.empty()) {
      if (!scenario.camera.present)
        return usage_error("--camera-socket: scenario " + scenario.name + " has no camera block");
      camera = std::make_unique<gk::tools::SimCameraStreamer>(scenario, sim.seed());
      std::string error;
      if (!camera->start(a.camera_socket, &error)) return usage_error("--camera-socket: " + error);
    }
    if (!a.quiet) {
      std::printf("gripkit-sim: scenario %s (seed %llu, tick %.3f ms, %s)", scenario.name.c_str(),
                  static_cast<unsigned long long>(sim.seed()), scenario.tick_s * 1e3,
                  a.realtime ? "realtime" : "lockstep");
      for (const std::string& b : sim.bus_names()) {
        const auto it = opt.bus_uris.find(b);
        std::printf("  %s=%s", b.c_str(), it == opt.bus_uris.end() ? "inproc" : it->second.c_str());
      }
      std::printf("\n");
      std::fflush(stdout);
    }
    const gk::TimeNs end = duration > 0.0 ? gk::from_seconds(duration) : INT64_MAX;
    const gk::DurationNs progress = a.progress_s > 0.0 ? gk::from_seconds(a.progress_s) : 0;
    gk::TimeNs next_progress = progress;
    std::timespec start{}, cpu0{};
    clock_gettime(CLOCK_MONOTONIC, &start);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
    std::uint64_t overruns = 0;
    bool warned = false;
    while (sim.now() < end && g_stop == 0) {
      if (sim.step() != gk::Status::kOk) {
        std::fprintf(stderr, "gripkit-sim: plant fault at t=%.3f s: %s\n", gk::to_seconds(sim.now()),
                     sim.plant_fault().c_str());
        return 1;
      }
      if (camera) camera->step(sim.plant(), sim.now());
      if (!warned) {
        warned = true;
        for (const std::string& w : sim.warnings())
          std::fprintf(stderr, "gripkit-sim: warning: %s\n", w.c_str());
      }
      if (a.realtime) {
        const std::timespec deadline = add_ns(start, sim.now());
        std::timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        if (now.tv_sec > deadline.tv_sec ||
            (now.tv_sec == deadline.tv_sec && now.tv_nsec > deadline.tv_nsec)) {
          ++overruns;
        } else {
          while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR &&
                 g_stop == 0) {
          }
        }
      }
      if (progress > 0 && !a.quiet && sim.now() >= next_progress) {
        print_progress(sim, "gripkit-sim:");
        next_progress += progress;
      }
    }
    if (!a.quiet) {
      const gk::sim::SimulatorStats& st = sim.stats();
      std::timespec cpu1{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
      const double cpu_s = static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) +
                           1e-9 * static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec);
      std::printf(
          "gripkit-sim: done: %.3f s virtual in %.3f s of stepping (real-time factor %.2f, plant alone %.2f",
          st.sim_s, st.wall_s, st.real_time_factor(), st.plant_wall_s > 0 ? st.sim_s / st.plant_wall_s : 0.0);
      if (!a.realtime && cpu_s > 0) std::printf("; per CPU second %.2f", st.sim_s / cpu_s);
      std::printf(")");
      if (a.realtime) std::printf(", %llu late ticks", static_cast<unsigned long long>(overruns));
      std::printf("\n");
      for (const std::string& p : sim.log_paths()) std::printf("gripkit-sim: log %s\n", p.c_str());
      if (camera) {
        std::printf("gripkit-sim: camera: %llu frames captured, %llu sent, %llu dropped\n",
                    static_cast<unsigned long long>(camera->captured()),
                    static_cast<unsigned long long>(camera->sent()),
                    static_cast<unsigned long long>(camera->dropped()));
      }
    }
  } catch (const gk::sim::SimError& e) {
    std::fprintf(stderr, "gripkit-sim: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gripkit-sim: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
