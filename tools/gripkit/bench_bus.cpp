// gripkit bench bus: CAN bus load per bus, computed from a schedule (hal/api/can_timing.hpp worst-case
// bit stuffing, the model of `gripkit can busload`) and measured on the in-process buses of lockstep
// runs (same bit model, the frames the firmware and the devices really sent, bring-up included), and the
// highest control rate per bus that stays under the budget for classic CAN and for CAN FD.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "hal/api/can_frame.hpp"
#include "hal/api/can_timing.hpp"
#include "hal/platform/data_dir.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "tools/gripkit/bench_commands.hpp"
#include "tools/gripkit/bench_machine.hpp"
#include "tools/gripkit/bench_replay.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools::bench {

namespace {

using json = nlohmann::json;

double r2(double v) {
  return std::round(v * 100.0) / 100.0;
}

struct Entry {
  std::string bus;
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  double rate_hz = 0;
  bool fd = false, brs = false, ext = false;
  std::uint32_t count = 1;
};

// The schedule format of `gripkit can busload` (docs/can-tools.md): bus id len rate_hz [fd] [brs] [ext] [xN].
std::vector<Entry> read_schedule(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("bench bus: cannot read schedule '" + path + "'");
  std::vector<Entry> v;
  int lineno = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++lineno;
    std::istringstream words(raw.substr(0, raw.find('#')));
    std::vector<std::string> w;
    for (std::string t; words >> t;) w.push_back(t);
    if (w.empty()) continue;
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    if (w.size() < 4)
      throw UsageError("bench bus: " + where + "expected 'bus id len rate_hz [fd] [brs] [ext] [xN]'");
    Entry e;
    e.bus = w[0];
    try {
      e.id = static_cast<std::uint32_t>(std::stoul(w[1], nullptr, 16));
      const unsigned long len = std::stoul(w[2]);
      if (len > 64) throw std::out_of_range("len");
      e.len = static_cast<std::uint8_t>(len);
      e.rate_hz = std::stod(w[3]);
    } catch (const std::exception&) {
      throw UsageError("bench bus: " + where + "bad id, length or rate");
    }
    if (!(e.rate_hz > 0)) throw UsageError("bench bus: " + where + "rate must be > 0");
    for (std::size_t i = 4; i < w.size(); ++i) {
      if (w[i] == "fd")
        e.fd = true;
      else if (w[i] == "brs")
        e.brs = true;
      else if (w[i] == "ext")
        e.ext = true;
      else if (w[i].size() > 1 && w[i][0] == 'x' && std::all_of(w[i].begin() + 1, w[i].end(), ::isdigit))
        e.count = static_cast<std::uint32_t>(std::stoul(w[i].substr(1)));
      else
        throw UsageError("bench bus: " + where + "unknown flag '" + w[i] + "'");
    }
    if (!e.fd && e.len > 8) throw UsageError("bench bus: " + where + "classic frames carry 0..8 bytes");
    v.push_back(e);
  }
  if (v.empty()) throw UsageError("bench bus: " + path + ": no frames");
  return v;
}

// Worst-case seconds on the wire of one frame.
double frame_s(std::uint8_t len, bool fd, bool brs, const hal::Bitrates& rates) {
  hal::CanFrame f;
  f.len = len;
  f.fd = fd;
  f.brs = brs;
  return static_cast<double>(hal::frame_duration_ns(f, rates)) * 1e-9;
}

struct FrameSet {
  std::uint8_t len;
  int count;
};

// Highest rate at which `per_cycle` frames each cycle plus `background_load` stay within budget.
json max_rate(const std::string& bus, const std::string& variant, const std::vector<FrameSet>& per_cycle,
              bool fd, bool brs, const hal::Bitrates& rates, double background_load, double budget,
              double default_rate_hz) {
  double cycle_s = 0;
  int frames = 0;
  for (const FrameSet& f : per_cycle) {
    cycle_s += f.count * frame_s(f.len, fd, brs, rates);
    frames += f.count;
  }
  const double rate = (budget - background_load) / cycle_s;
  // The executive runs groups at integer dividers of its 1 kHz base rate.
  double divider_rate = 0;
  for (int d = 1; d <= 1000; ++d) {
    if (1000.0 / d <= rate) {
      divider_rate = 1000.0 / d;
      break;
    }
  }
  return {{"bus", bus},
          {"variant", variant},
          {"frames_per_cycle", frames},
          {"cycle_us", r2(cycle_s * 1e6)},
          {"background_load_percent", r2(background_load * 100)},
          {"max_rate_hz", std::floor(rate)},
          {"max_rate_on_1khz_base_hz", r2(divider_rate)},
          {"default_rate_hz", default_rate_hz},
          {"load_at_default_rate_percent", r2((background_load + default_rate_hz * cycle_s) * 100)},
          {"nominal_bps", rates.nominal_bps},
          {"data_bps", brs ? rates.data_bps : rates.nominal_bps}};
}

}  // namespace

void run_bench_bus(const BusOptions& o) {
  if (!(o.budget_percent > 0 && o.budget_percent <= 100))
    throw UsageError("bench bus: --budget must be in (0, 100]");
  if (!(o.duration_s >= 0 && o.duration_s <= 1e5))
    throw UsageError("bench bus: --duration-s must be in [0, 1e5]");
  const std::string schedule = o.schedule.empty() ? hal::config_path("schedules/default.txt") : o.schedule;
  const double budget = o.budget_percent / 100.0;
  json out;
  out["benchmark"] = "bus";
  out["machine"] = machine_description();
  out["budget_percent"] = o.budget_percent;
  out["load_before"] = load_snapshot();

  // Computed.
  const hal::Bitrates classic{1'000'000, 1'000'000};
  const std::vector<Entry> entries = read_schedule(schedule);
  std::vector<std::string> order;
  json computed = json::object();
  for (const Entry& e : entries) {
    if (!computed.contains(e.bus)) {
      computed[e.bus] = {{"frames_per_s", 0.0}, {"load_percent", 0.0}};
      order.push_back(e.bus);
    }
    const double fps = e.rate_hz * e.count;
    hal::CanFrame f;
    f.len = e.len;
    f.fd = e.fd;
    f.brs = e.brs;
    f.extended = e.ext;
    const double load = fps * static_cast<double>(hal::frame_duration_ns(f, classic)) * 1e-9;
    computed[e.bus]["frames_per_s"] = computed[e.bus]["frames_per_s"].get<double>() + fps;
    computed[e.bus]["load_percent"] = computed[e.bus]["load_percent"].get<double>() + load * 100.0;
  }
  for (auto& [bus, v] : computed.items()) {
    v["load_percent"] = r2(v["load_percent"].get<double>());
    v["frames_per_s"] = r2(v["frames_per_s"].get<double>());
    v["over_budget"] = v["load_percent"].get<double>() > o.budget_percent;
  }
  out["computed"] = {{"schedule", schedule}, {"bitrate", classic.nominal_bps}, {"buses", computed}};

  // Measured: in-process buses of lockstep runs.
  json measured = json::array();
  for (const std::string& name : o.scenarios) {
    sim::Scenario scenario;
    try {
      scenario = sim::load_scenario(name);
    } catch (const sim::ScenarioError& e) {
      throw UsageError(std::string("bench bus: ") + e.what());
    }
    sim::HilOptions opt;
    opt.params = load_firmware_params(o.config);
    if (o.duration_s > 0) {
      opt.duration_s = o.duration_s;
      opt.stop_at_outcome = false;
    }
    if (!o.quiet) std::fprintf(stderr, "bench bus: lockstep run of %s...\n", name.c_str());
    std::unique_ptr<sim::HilSession> session;
    try {
      session = std::make_unique<sim::HilSession>(scenario, opt);
    } catch (const std::exception& e) {
      throw Failure(std::string("bench bus: ") + name + ": " + e.what());
    }
    const sim::HilResult r = session->run();
    json buses = json::object();
    for (const std::string& b : session->sim().bus_names()) {
      const auto* bus = session->sim().inproc_bus(b);
      if (!bus) continue;
      const double secs = r.duration_s;
      buses[b] = {
          {"frames", bus->stats().frames.value()},
          {"frames_per_s", r2(secs > 0 ? static_cast<double>(bus->stats().frames.value()) / secs : 0.0)},
          {"load_percent", r2(bus->load_total() * 100.0)},
          {"peak_100ms_window_load_percent", r2(bus->load_peak_window() * 100.0)}};
    }
    measured.push_back({{"scenario", scenario.name},
                        {"tool", session->firmware().params().hand.enabled ? "hand" : "gripper"},
                        {"virtual_s", r2(r.duration_s)},
                        {"grasp_outcome", sim::outcome_name(r)},
                        {"buses", buses}});
  }
  out["measured"] = measured;

  // Highest control rates under the budget.
  json rates = json::array();
  const double hb_load = 6 * 10.0 * frame_s(1, false, false, classic);  // heartbeats of the 6 drives
  for (const auto& [label, fd, brs, data] : std::vector<std::tuple<std::string, bool, bool, std::uint32_t>>{
           {"classic 1 Mbit/s", false, false, 1'000'000},
           {"FD, no BRS", true, false, 1'000'000},
           {"FD, BRS 2 Mbit/s", true, true, 2'000'000},
           {"FD, BRS 5 Mbit/s", true, true, 5'000'000}}) {
    const hal::Bitrates br{1'000'000, data};
    // Arm: SYNC + 6 RPDO (controlword + target) + 6 TPDO (statusword + position) per cycle.
    rates.push_back(max_rate("arm", label + ": SYNC + 6 RPDO + 6 TPDO (6 B)", {{0, 1}, {6, 12}}, fd, brs, br,
                             hb_load, budget, 250));
    if (!fd) {
      // Hand: 4 position + 4 torque frames of 8 B (and with the 4 tactile frames).
      rates.push_back(max_rate("hand", label + ": 4 position + 4 torque (8 B)", {{8, 8}}, false, false, br, 0,
                               budget, 333));
      rates.push_back(max_rate("hand", label + ": 4 position + 4 torque + 4 tactile (8 B)", {{8, 12}}, false,
                               false, br, 0, budget, 333));
    } else {
      // Hand on FD: one 64 B state frame (16 positions + tactile) and one 64 B command frame.
      rates.push_back(max_rate("hand", label + ": 2 x 64 B", {{64, 2}}, true, brs, br, 0, budget, 333));
    }
    // Tool: F/T request + 2 replies per sample, gripper request + reply at 100 Hz in the background.
    const double grip = 2 * 100.0 * frame_s(8, fd, brs, br);
    rates.push_back(max_rate("tool", label + ": F/T request + 2 replies (0, 8, 6 B)",
                             {{0, 1}, {8, 1}, {6, 1}}, fd, brs, br, grip, budget, 1000));
  }
  out["max_control_rate"] = rates;
  out["load_after"] = load_snapshot();
  write_output(o.json_out, out.dump(2) + "\n");
  if (!o.quiet) {
    for (const std::string& b : order) {
      std::fprintf(stderr, "bench bus: %-5s computed %5.1f%%\n", b.c_str(),
                   computed[b]["load_percent"].get<double>());
    }
    for (const json& m : measured) {
      for (const auto& [b, v] : m["buses"].items()) {
        std::fprintf(stderr, "bench bus: %-5s measured %5.1f%% (peak window %5.1f%%) in %s\n", b.c_str(),
                     v["load_percent"].get<double>(), v["peak_100ms_window_load_percent"].get<double>(),
                     m["scenario"].get<std::string>().c_str());
      }
    }
  }
}

}  // namespace gk::tools::bench
