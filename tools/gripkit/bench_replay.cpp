#include "tools/gripkit/bench_replay.hpp"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>

#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/runtime/config/config_loader.hpp"
#include "hal/platform/clock.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/lockstep/grasp_script.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/host_link_client.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools::bench {

const char* port_name(std::size_t port) {
  static constexpr const char* kNames[kPortCount] = {"arm", "hand", "tool", "host"};
  return port < kPortCount ? kNames[port] : "?";
}

std::uint64_t Recording::frames() const {
  std::uint64_t n = 0;
  for (const PortTrack& p : ports) n += p.rx.size() + p.tx.size();
  return n;
}

fw::Params load_firmware_params(const std::string& path, std::string* used) {
  return load_cell_params(path, "", used);
}

namespace {

// The firmware's port during the recording: passes through and keeps what the firmware saw.
class RecordingPort final : public hal::CanBus {
 public:
  RecordingPort(hal::CanBus& inner, PortTrack& track) : inner_(inner), t_(track) { t_.present = true; }
  Status send(const hal::CanFrame& frame, TimeNs deadline_ns) override {
    const Status s = inner_.send(frame, deadline_ns);
    t_.tx.push_back(frame);
    t_.tx_status.push_back(s);
    return s;
  }
  Status receive(hal::CanFrame& out) override {
    const Status s = inner_.receive(out);
    if (s == Status::kOk) t_.rx.push_back(out);
    return s;
  }
  Status set_filters(std::span<const hal::CanFilter> f) override { return inner_.set_filters(f); }
  hal::BusErrorCounters error_state() const override { return inner_.error_state(); }
  const hal::CanBusCounters& counters() const override { return inner_.counters(); }
  const char* name() const override { return inner_.name(); }

  void before_tick() { t_.state.push_back(inner_.error_state()); }
  void after_tick() {
    t_.rx_begin.push_back(static_cast<std::uint32_t>(t_.rx.size()));
    t_.tx_begin.push_back(static_cast<std::uint32_t>(t_.tx.size()));
  }

 private:
  hal::CanBus& inner_;
  PortTrack& t_;
};

class Recorder final : public sim::LockstepController {
 public:
  Recorder(sim::Simulator& sim, Recording& rec) : sim_(sim), rec_(rec) {
    const bool hand = rec.params.hand.enabled;
    sim::HostLinkClientConfig hc;
    hc.key = rec.params.host.key;
    host_ = std::make_unique<sim::HostLinkClient>(sim.attach("host", "host"), hc);
    ports_[0] = std::make_unique<RecordingPort>(sim.attach("arm", "firmware"), rec.ports[0]);
    if (hand) ports_[1] = std::make_unique<RecordingPort>(sim.attach("hand", "firmware"), rec.ports[1]);
    ports_[2] = std::make_unique<RecordingPort>(sim.attach("tool", "firmware"), rec.ports[2]);
    ports_[3] = std::make_unique<RecordingPort>(sim.attach("host", "firmware"), rec.ports[3]);
    fw::ParamError err;
    if (fw_->configure(rec.params, {ports_[0].get(), ports_[1].get(), ports_[2].get(), ports_[3].get()},
                       &err) != Status::kOk) {
      throw UsageError(std::string("firmware parameters refused: ") + err.field + ": " + err.reason);
    }
    // The host script of HilSession (sim/lockstep/grasp_script.hpp): bring-up, reset, the scenario's grasp.
    std::vector<hal::GraspCommand> commands;
    if (sim.scenario().grasp.present)
      commands.push_back(sim::grasp_command_for(sim.scenario(), sim.plant(), 100));
    script_ = std::make_unique<sim::GraspScript>(sim::GraspScriptOptions{}, std::move(commands));
    sim.set_controller(this);
  }
  ~Recorder() override { sim_.set_controller(nullptr); }

  void tick(const Tick& t) override {
    script_->tick(t, *host_);
    host_->poll(t.now_ns);
    for (auto& p : ports_)
      if (p) p->before_tick();
    fw_->tick(t.now_ns);
    for (auto& p : ports_)
      if (p) p->after_tick();
    rec_.tick_ns.push_back(t.now_ns);
  }
  const sim::GraspScript& script() const { return *script_; }

 private:
  sim::Simulator& sim_;
  Recording& rec_;
  std::unique_ptr<fw::Firmware> fw_ = std::make_unique<fw::Firmware>();  // ~60 KB: not on the stack
  std::unique_ptr<sim::HostLinkClient> host_;
  std::array<std::unique_ptr<RecordingPort>, kPortCount> ports_;
  std::unique_ptr<sim::GraspScript> script_;
};

}  // namespace

Recording record_scenario(const RecordOptions& o) {
  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(o.scenario);
  } catch (const sim::ScenarioError& e) {
    throw UsageError(e.what());
  }
  auto rec = std::make_unique<Recording>();
  rec->scenario = scenario.name;
  rec->params =
      sim::firmware_params_for(scenario, load_firmware_params(o.firmware_config, &rec->firmware_config));
  const double duration = o.duration_s > 0.0 ? o.duration_s : scenario.duration_s;
  const auto ticks = static_cast<std::size_t>(duration / scenario.tick_s + 0.5);
  rec->tick_ns.reserve(ticks);
  for (PortTrack& p : rec->ports) {
    p.rx_begin.reserve(ticks + 1);
    p.tx_begin.reserve(ticks + 1);
    p.state.reserve(ticks);
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim::Simulator sim(scenario);
    Recorder recorder(sim, *rec);
    for (std::size_t k = 0; k < ticks; ++k) sim.step();
    const auto& final_status = recorder.script().final_status();
    rec->outcome = final_status ? sim::to_string(final_status->outcome) : "incomplete";
    rec->outcome_time_s = to_seconds(recorder.script().outcome_at_ns());
    rec->grasp_attempts = recorder.script().attempts();
  } catch (const sim::SimError& e) {
    throw Failure(std::string("recording ") + scenario.name + ": " + e.what());
  }
  rec->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return std::move(*rec);
}

TimeNs LoggingClock::now_ns() {
  const TimeNs t = hal::monotonic_ns();
  if (n_ < kMaxReads) log_[n_++] = t;
  return t;
}

void ReplayPort::begin_tick(std::size_t k) {
  if (!track_) return;
  rx_pos_ = track_->rx_begin[k];
  rx_end_ = track_->rx_begin[k + 1];
  tx_pos_ = track_->tx_begin[k];
  tx_end_ = track_->tx_begin[k + 1];
  state_ = k < track_->state.size() ? track_->state[k] : hal::BusErrorCounters{};
}

Status ReplayPort::send(const hal::CanFrame& frame, TimeNs) {
  if (!track_ || tx_pos_ >= tx_end_) {
    ++mismatches_;
    return Status::kOk;
  }
  const std::size_t i = tx_pos_++;
  if (!(track_->tx[i] == frame)) ++mismatches_;
  const Status s = track_->tx_status[i];
  if (s == Status::kOk) counters_.tx_frames.inc();
  return s;
}

Status ReplayPort::receive(hal::CanFrame& out) {
  if (!track_ || rx_pos_ >= rx_end_) return Status::kWouldBlock;
  out = track_->rx[rx_pos_++];
  counters_.rx_frames.inc();
  return Status::kOk;
}

ReplayFirmware::ReplayFirmware(const Recording& recording)
    : rec_(recording), fw_(std::make_unique<fw::Firmware>()) {
  for (std::size_t i = 0; i < kPortCount; ++i) {
    if (rec_.ports[i].present) ports_[i].bind(&rec_.ports[i], port_name(i));
  }
}

void ReplayFirmware::configure_firmware() {
  for (ReplayPort& p : ports_) p.begin_tick(0);
  auto port = [this](std::size_t i) -> hal::CanBus* { return rec_.ports[i].present ? &ports_[i] : nullptr; };
  fw::ParamError err;
  if (fw_->configure(rec_.params, {port(0), port(1), port(2), port(3)}, &err) != Status::kOk) {
    throw Failure(std::string("replay: firmware refused its parameters: ") + err.field + ": " + err.reason);
  }
  fw_->set_time_source(&clock_);
  k_ = 0;
}

void ReplayFirmware::configure() {
  if (rec_.tick_ns.empty()) throw Failure("replay: the recording has no ticks");
  configure_firmware();
  const fw::Executive& ex = fw_->executive();
  modules_ = ex.module_count();
  for (std::size_t i = 0; i < modules_; ++i) names_[i] = ex.entry(i).module->name();
}

void ReplayFirmware::tick() {
  if (k_ == rec_.tick_ns.size()) {
    configure_firmware();  // same parameters: the same schedule, module order unchanged
    ++wraps_;
  }
  if (k_ > 0) {
    for (ReplayPort& p : ports_) p.begin_tick(k_);
  }
  const fw::Executive& ex = fw_->executive();
  const std::uint64_t exec_tick = ex.ticks();
  clock_.clear();
  fw_->tick(rec_.tick_ns[k_]);
  // Readings: tick start, (start, end) per module that ran, tick end.
  std::size_t r = 1;
  for (std::size_t i = 0; i < modules_; ++i) {
    const fw::Executive::Entry& e = ex.entry(i);
    if (exec_tick % e.divider != e.phase) continue;
    if (r + 1 < clock_.reads()) module_cost_[i].record(clock_.read(r + 1) - clock_.read(r));
    r += 2;
  }
  if (clock_.reads() >= 2) tick_cost_.record(clock_.read(clock_.reads() - 1) - clock_.read(0));
  ++k_;
  ++ticks_;
}

std::uint64_t ReplayFirmware::tx_mismatches() const {
  std::uint64_t n = 0;
  for (const ReplayPort& p : ports_) n += p.tx_mismatches();
  return n;
}

}  // namespace gk::tools::bench
