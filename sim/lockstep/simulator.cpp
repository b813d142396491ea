#include "sim/lockstep/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "hal/backends/bus_factory.hpp"
#include "sim/devices/noise.hpp"

namespace gk::sim {
namespace inproc = hal::inproc;

namespace {

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool is_inproc_uri(const std::string& uri) {
  return uri.empty() || uri == "inproc" || uri.rfind("inproc:", 0) == 0;
}

}  // namespace

Simulator::Simulator(const Scenario& scenario, const SimulatorOptions& options)
    : scenario_(scenario), seed_(options.seed.value_or(scenario.seed)) {
  const std::string where = scenario_.source.empty() ? scenario_.name : scenario_.source;
  tick_ns_ = static_cast<DurationNs>(std::llround(scenario_.tick_s * 1e9));
  if (tick_ns_ <= 0) throw SimError(where + ": tick must be > 0");
  const auto& names = simulator_bus_names();
  for (const auto& [bus_name, uri] : options.bus_uris) {
    (void)uri;
    if (std::find(names.begin(), names.end(), bus_name) == names.end()) {
      throw SimError("unknown bus '" + bus_name + "' (arm, hand, tool, host)");
    }
  }
  try {
    plant_ = std::make_unique<Plant>(scenario_.plant);
  } catch (const std::exception& e) {
    throw SimError(where + ": plant: " + e.what());
  }
  if (!options.log_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.log_dir, ec);
    if (ec) throw SimError("cannot create log directory '" + options.log_dir + "': " + ec.message());
  }
  for (const std::string& name : names) {
    auto b = std::make_unique<Bus>();
    b->name = name;
    b->log = std::make_unique<BusLogWriter>();
    if (!options.log_dir.empty()) {
      std::string error;
      if (!b->log->open((std::filesystem::path(options.log_dir) / (name + ".log")).string(), error))
        throw SimError(error);
    }
    const auto it = options.bus_uris.find(name);
    const std::string uri = it == options.bus_uris.end() ? std::string() : it->second;
    if (is_inproc_uri(uri)) {
      inproc::InprocBusConfig cfg;
      cfg.name = b->name;
      cfg.rates.nominal_bps = options.bitrate;
      cfg.rates.data_bps = options.bitrate;
      cfg.seed = derive_seed(seed_, "bus:" + name);
      b->inproc = std::make_unique<inproc::InprocBus>(cfg);
      b->inproc->set_log_sink(b->log.get());
    } else {
      hal::BusOptions bo;
      bo.name = name;
      hal::OpenedBus opened = hal::open_bus(uri, bo);
      if (!opened) throw SimError("bus " + name + " (" + uri + "): " + opened.error);
      b->external = std::make_unique<ExternalBus>(std::move(opened.bus), name);
      b->external->set_log(b->log.get());
    }
    buses_.push_back(std::move(b));
  }

  for (const FaultEvent& ev : scenario_.faults) {
    if (ev.kind == FaultEvent::Kind::kBus && ev.spec.kind == inproc::FaultKind::kBusOff &&
        ev.stop_ns != inproc::kForever) {
      held_bus_offs_.push_back({ev.bus, ev.target, ev.stop_ns, false});
    }
  }
  // Devices, in step order: drives, hand, gripper, F/T.
  Bus& arm = bus("arm");
  for (int j = 0; j < Plant::kArmJoints; ++j) {
    Cia402DriveConfig cfg = scenario_.drive;
    cfg.node = static_cast<std::uint8_t>(scenario_.first_node + j);
    cfg.joint = j;
    cfg.seed = derive_seed(seed_, "drive" + std::to_string(cfg.node));
    hal::CanBus& port = device_port(arm, "node" + std::to_string(cfg.node), {std::to_string(cfg.node)});
    drives_.push_back(std::make_unique<Cia402Drive>(port, *plant_, cfg));
    devices_.push_back(drives_.back().get());
    device_names_.push_back({"arm", "node" + std::to_string(cfg.node), std::to_string(cfg.node)});
  }
  if (scenario_.plant.tool == ToolKind::kHand) {
    AllegroHandConfig cfg = scenario_.hand;
    cfg.seed = derive_seed(seed_, "hand");
    hand_ = std::make_unique<AllegroHand>(device_port(bus("hand"), "hand", {}), *plant_, cfg);
    devices_.push_back(hand_.get());
    device_names_.push_back({"hand", "hand", "hand"});
  }
  if (scenario_.plant.tool == ToolKind::kGripper) {
    SmpGripperConfig cfg = scenario_.gripper;
    cfg.seed = derive_seed(seed_, "gripper");
    gripper_ = std::make_unique<SmpGripper>(device_port(bus("tool"), "gripper", {std::to_string(cfg.module)}),
                                            *plant_, cfg);
    devices_.push_back(gripper_.get());
    device_names_.push_back({"tool", "gripper", std::to_string(cfg.module)});
  }
  {
    AtiFtSensorConfig cfg = scenario_.ft;
    cfg.seed = derive_seed(seed_, "ft");
    ft_ = std::make_unique<AtiFtSensor>(device_port(bus("tool"), "ft", {std::to_string(cfg.base)}), *plant_,
                                        cfg);
    devices_.push_back(ft_.get());
    device_names_.push_back({"tool", "ft", std::to_string(cfg.base)});
  }
  for (const FaultEvent& ev : scenario_.faults) {
    if (ev.kind != FaultEvent::Kind::kEmergencyStop) continue;
    estop_edges_.push_back({ev.start_ns, true, false});
    if (ev.stop_ns != inproc::kForever) estop_edges_.push_back({ev.stop_ns, false, false});
  }
  std::stable_sort(estop_edges_.begin(), estop_edges_.end(),
                   [](const Timed& a, const Timed& b) { return a.at < b.at; });
}

Simulator::~Simulator() {
  // Devices hold ports into the buses: destroy them first.
  devices_.clear();
  drives_.clear();
  hand_.reset();
  gripper_.reset();
  ft_.reset();
  for (auto& b : buses_) {
    b->endpoints.clear();
    if (b->inproc) b->inproc->set_log_sink(nullptr);
  }
}

Simulator::Bus& Simulator::bus(std::string_view name) {
  for (auto& b : buses_) {
    if (b->name == name) return *b;
  }
  throw SimError("unknown bus '" + std::string(name) + "' (arm, hand, tool, host)");
}

const Simulator::Bus* Simulator::find_bus(std::string_view name) const {
  for (const auto& b : buses_) {
    if (b->name == name) return b.get();
  }
  return nullptr;
}

bool Simulator::held_bus_off_target(const Bus& b, const std::vector<std::string>& names) const {
  for (const HeldBusOff& h : held_bus_offs_) {
    if (h.bus != b.name) continue;
    if (h.target.empty()) return true;
    for (const std::string& n : names) {
      if (n == h.target) return true;
    }
  }
  return false;
}

inproc::InprocEndpoint& Simulator::add_endpoint(Bus& b, inproc::InprocEndpointConfig cfg,
                                                const std::vector<std::string>& aliases) {
  if (held_bus_off_target(b, aliases)) cfg.auto_bus_off_recovery = false;
  b.endpoints.push_back(std::make_unique<inproc::InprocEndpoint>(*b.inproc, cfg));
  inproc::InprocEndpoint& ep = *b.endpoints.back();
  if (!ep.attached()) throw SimError("bus " + b.name + ": too many endpoints");
  for (const std::string& a : aliases) b.aliases[a] = ep.index();
  return ep;
}

hal::CanBus& Simulator::device_port(Bus& b, const std::string& name,
                                    const std::vector<std::string>& aliases) {
  if (b.external) return b.external->add_tap(name);
  inproc::InprocEndpointConfig cfg;
  cfg.name = name;
  std::vector<std::string> all = {name};
  all.insert(all.end(), aliases.begin(), aliases.end());
  return add_endpoint(b, cfg, all);
}

inproc::InprocEndpoint& Simulator::attach(std::string_view bus_name, std::string_view endpoint_name,
                                          const inproc::InprocEndpointConfig* config) {
  Bus& b = bus(bus_name);
  if (!b.inproc) throw SimError("bus " + b.name + " is external; attach() needs an in-process bus");
  inproc::InprocEndpointConfig cfg = config != nullptr ? *config : inproc::InprocEndpointConfig{};
  const std::string name(endpoint_name);
  cfg.name = name;
  return add_endpoint(b, cfg, {name});
}

void Simulator::release_bus_off(HeldBusOff& held) {
  held.done = true;
  Bus& b = bus(held.bus);
  if (!b.inproc) return;
  for (auto& ep : b.endpoints) {
    bool targeted = held.target.empty();
    for (const auto& [alias, index] : b.aliases)
      targeted = targeted || (alias == held.target && index == ep->index());
    if (targeted && ep->error_state().state == hal::BusErrorState::kBusOff) (void)ep->restart();
  }
}

void Simulator::start() {
  started_ = true;
  for (EmulatedDevice* d : devices_) d->power_on(now_);
  for (const FaultEvent& ev : scenario_.faults) {
    if (ev.kind != FaultEvent::Kind::kReboot) continue;
    Reboot r{ev.start_ns, {}, false};
    for (std::size_t i = 0; i < devices_.size(); ++i) {
      const DeviceNames& n = device_names_[i];
      if (n.bus == ev.bus && (ev.target.empty() || ev.target == n.name || ev.target == n.number))
        r.devices.push_back(i);
    }
    if (r.devices.empty()) {
      throw SimError("fault '" + ev.text + "': no device " +
                     (ev.target.empty() ? "" : "'" + ev.target + "' ") + "on bus " + ev.bus);
    }
    reboots_.push_back(std::move(r));
  }
  for (const FaultEvent& ev : scenario_.faults) {
    if (ev.kind != FaultEvent::Kind::kBus) continue;
    Bus* b = nullptr;
    for (auto& candidate : buses_) {
      if (candidate->name == ev.bus) b = candidate.get();
    }
    if (b == nullptr) throw SimError("fault '" + ev.text + "': unknown bus '" + ev.bus + "'");
    if (!b->inproc) {
      warnings_.push_back("fault '" + ev.text + "' not applied: bus " + ev.bus + " is not in-process");
      continue;
    }
    inproc::FaultSpec spec = ev.spec;
    spec.target = inproc::kAllEndpoints;
    if (!ev.target.empty()) {
      const auto it = b->aliases.find(ev.target);
      if (it == b->aliases.end()) {
        std::string known;
        for (const auto& [alias, index] : b->aliases) {
          (void)index;
          known += (known.empty() ? "" : ", ") + alias;
        }
        throw SimError("fault '" + ev.text + "': no endpoint '" + ev.target + "' on bus " + ev.bus +
                       (known.empty() ? std::string(" (it has none)") : " (known: " + known + ")"));
      }
      spec.target = it->second;
    }
    spec.seed = derive_seed(seed_, "fault:" + ev.text);
    const Expected<inproc::FaultId> id = b->inproc->add_fault(spec);
    if (!id)
      throw SimError("fault '" + ev.text + "': the bus refused it (" + std::string(to_string(id.status())) +
                     ")");
  }
}

void Simulator::set_emergency_stop(bool active) {
  for (EmulatedDevice* d : devices_) d->set_emergency_stop(active, now_);
}

Status Simulator::step() {
  if (!started_) start();
  const double wall0 = wall_now();
  const Tick tick{now_, tick_ns_, tick_index_};
  // 1. Deliver the frames due now.
  for (auto& b : buses_) {
    if (b->inproc)
      b->inproc->advance_to(now_);
    else
      b->external->poll(now_);
  }
  for (HeldBusOff& held : held_bus_offs_) {
    if (!held.done && held.until <= now_) release_bus_off(held);
  }
  for (Timed& edge : estop_edges_) {
    if (!edge.done && edge.at <= now_) {
      set_emergency_stop(edge.active);
      edge.done = true;
    }
  }
  for (Reboot& r : reboots_) {
    if (r.done || r.at > now_) continue;
    for (std::size_t i : r.devices) devices_[i]->power_on(now_);
    r.done = true;
  }
  // 2. Controller. 3. Devices.
  if (controller_ != nullptr) controller_->tick(tick);
  for (EmulatedDevice* d : devices_) d->step(tick);
  // 4. Plant.
  if (!plant_faulted_) {
    const double p0 = wall_now();
    if (plant_->step(to_seconds(tick_ns_)) != Status::kOk) {
      plant_faulted_ = true;
      plant_fault_ = plant_->fault_reason();
    }
    stats_.plant_wall_s += wall_now() - p0;
  }
  // 5. Sensor and periodic frames.
  for (EmulatedDevice* d : devices_) d->publish(tick);
  now_ += tick_ns_;
  ++tick_index_;
  ++stats_.ticks;
  stats_.sim_s = to_seconds(now_);
  stats_.wall_s += wall_now() - wall0;
  return plant_faulted_ ? Status::kFault : Status::kOk;
}

Status Simulator::run_until(TimeNs t) {
  Status s = Status::kOk;
  while (now_ < t) s = step();
  return s;
}

Cia402Drive* Simulator::drive_for_node(std::uint8_t node) const {
  for (const auto& d : drives_) {
    if (d->node() == node) return d.get();
  }
  return nullptr;
}

std::vector<std::string> Simulator::bus_names() const {
  std::vector<std::string> out;
  for (const auto& b : buses_) out.push_back(b->name);
  return out;
}

inproc::InprocBus* Simulator::inproc_bus(std::string_view name) const {
  const Bus* b = find_bus(name);
  return b != nullptr ? b->inproc.get() : nullptr;
}

ExternalBus* Simulator::external_bus(std::string_view name) const {
  const Bus* b = find_bus(name);
  return b != nullptr ? b->external.get() : nullptr;
}

std::uint64_t Simulator::log_digest(std::string_view name) const {
  const Bus* b = find_bus(name);
  return b != nullptr ? b->log->digest() : 0;
}

std::uint64_t Simulator::log_lines(std::string_view name) const {
  const Bus* b = find_bus(name);
  return b != nullptr ? b->log->lines() : 0;
}

std::vector<std::string> Simulator::log_paths() const {
  std::vector<std::string> out;
  for (const auto& b : buses_) {
    if (b->log->is_open()) out.push_back(b->log->path());
  }
  return out;
}

}  // namespace gk::sim
