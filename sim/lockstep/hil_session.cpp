#include "sim/lockstep/hil_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "host/link/vocabulary.hpp"
#include "host/link/wire_pose.hpp"

namespace gk::sim {

// ---------------------------------------------------------------------------------------------------
// Grasp command

hal::GraspCommand grasp_command_for(const Scenario& scenario, const Plant& plant, std::uint32_t id,
                                    double opening_margin_m) {
  const GraspSpec& g = scenario.grasp;
  host::link::CommandFrames frames;
  frames.base_in_world = scenario.plant.arm.base_pose;
  frames.flange_to_tcp = plant.end_effector_pose().inverse() * plant.tcp_pose();
  hal::GraspCommand c;
  c.id = id;
  c.pre_grasp = host::link::to_wire_pose(g.pre_grasp, frames);
  c.grasp = host::link::to_wire_pose(g.grasp, frames);
  Eigen::Vector3d approach = g.grasp.translation() - g.pre_grasp.translation();
  if (approach.norm() < 1e-9) approach = g.grasp.linear().col(2);
  c.approach = host::link::to_wire_direction(approach, frames);
  const double stroke = scenario.plant.gripper.max_opening_m;
  c.opening_m = g.width_m > 0.0 ? std::min(stroke, g.width_m + opening_margin_m) : stroke;
  c.force_limit_n = g.force_n > 0.0 ? g.force_n : 40.0;
  c.lift_height_m = 0.0;  // the firmware's sequencer.lift_height_m
  c.type = scenario.plant.tool == ToolKind::kHand ? hal::GraspType::kPinch : hal::GraspType::kParallelJaw;
  return c;
}

// ---------------------------------------------------------------------------------------------------
// Fault specs

bool parse_value_corruption(const std::string& text, ValueCorruption& out, std::string& error) {
  const FaultSpecParts s = split_fault_spec(text);
  if (!s.has_time || s.kind != "corrupt" || (s.param != "nan" && s.param != "range")) return false;
  ValueCorruption c;
  c.text = text;
  const std::size_t dot = s.target.find('.');
  c.bus = s.target.substr(0, dot);
  c.target = dot == std::string::npos ? std::string() : s.target.substr(dot + 1);
  c.mode = s.param == "nan" ? ValueCorruption::Mode::kNan : ValueCorruption::Mode::kRange;
  double start = 0.0, stop = -1.0;
  if (c.bus != "arm" && c.bus != "tool") {
    error = fault_error(text, "value corruption (nan/range) applies to bus arm or tool");
    return true;
  }
  if (parse_fault_times(s.times, start, stop) != FaultTimesError::kNone) {
    error = fault_error(text, "bad time (START[-STOP] in seconds, 0..1e6)");
    return true;
  }
  c.start_ns = from_seconds(start);
  c.stop_ns = stop >= 0.0 ? from_seconds(stop) : INT64_MAX;
  out = c;
  error.clear();
  return true;
}

const std::vector<FaultKindInfo>& fault_kinds() {
  static const std::vector<FaultKindInfo> kinds = {
      {"drop", "drop:BUS[.NODE]@T[-T2][:P]",
       "each delivery to the receivers lost with probability P (default 1)"},
      {"burst", "burst:BUS[.NODE]@T:S", "every delivery lost for S seconds (or T-T2); S may be written 50ms"},
      {"delay", "delay:BUS[.NODE]@T[-T2]:D", "deliveries late by D (seconds, or 5ms)"},
      {"duplicate", "duplicate:BUS[.NODE]@T[-T2][:P]", "frames delivered twice with probability P"},
      {"corrupt", "corrupt:BUS[.NODE]@T[-T2][:P]", "one payload bit flipped per delivery with probability P"},
      {"corrupt", "corrupt:BUS[.NODE]@T[-T2]:nan|range",
       "the device's values reach the firmware as NaN (SMP floats) or far out of range (CiA 402 positions, "
       "F/T gauges); BUS arm or tool, NODE a drive node, gripper or ft"},
      {"errors", "errors:BUS[.NODE]@T[-T2][:P]",
       "the node's transmissions destroyed by error frames with probability P"},
      {"silent", "silent:BUS.NODE@T[:S]",
       "the node stops sending (heartbeat loss), for S seconds or to the end"},
      {"busoff", "busoff:BUS[.NODE]@T[:S]",
       "the nodes go bus-off once at T (automatic recovery after 128 x 11 bits), or held bus-off for S "
       "seconds"},
      {"babble", "babble:BUS[.NODE]@T[-T2][:ID]",
       "a babbling node (or a phantom one) floods identifier ID (default 0)"},
      {"estop", "estop@T[:S]",
       "the hard-wired emergency-stop line of every device active from T (for S seconds)"},
      {"reboot", "reboot:BUS[.NODE]@T",
       "power-cycle the device (or every device on the bus) at T: it boots again"},
      {"vision-stale", "vision-stale@T[:S]",
       "without a vision host in the run: accepted and reserved, no effect (gripkit run's vision producer "
       "acts on it in camera scenarios)"},
  };
  return kinds;
}

bool add_fault(Scenario& scenario, const std::string& spec, std::vector<ValueCorruption>& corruptions,
               std::vector<std::string>& reserved, std::string& error) {
  ValueCorruption vc;
  if (parse_value_corruption(spec, vc, error)) {
    if (!error.empty()) return false;
    corruptions.push_back(vc);
    return true;
  }
  if (const FaultSpecParts s = split_fault_spec(spec); s.has_time && s.kind == "vision-stale") {
    double a = 0, b = 0;
    if (!s.target.empty() || parse_fault_times(s.times, a, b) != FaultTimesError::kNone) {
      error = fault_error(spec, "expected vision-stale@T[:S]");
      return false;
    }
    reserved.push_back(spec);
    return true;
  }
  // The command line may write a PARAM in seconds with a unit suffix (5ms).
  FaultEvent ev;
  if (!parse_fault(spec, FaultUnits::kSecondsOrSuffix, ev, error)) return false;
  if (ev.kind == FaultEvent::Kind::kBus || ev.kind == FaultEvent::Kind::kReboot) {
    const auto& names = simulator_bus_names();
    if (std::find(names.begin(), names.end(), ev.bus) == names.end()) {
      error = fault_error(spec, "unknown bus '" + ev.bus + "' (arm, hand, tool, host)");
      return false;
    }
  }
  scenario.faults.push_back(std::move(ev));
  return true;
}

HilFault to_hil_fault(const hal::FaultReport& f) {
  HilFault h;
  h.code = f.code;
  h.name = host::link::fault_name(f.code);
  h.device = f.device;
  h.detail = f.detail;
  h.device_error = f.device_error;
  h.time_s = to_seconds(f.time_ns);
  return h;
}

std::string outcome_name(const HilResult& r) {
  return r.finished ? host::link::to_string(r.outcome) : "incomplete";
}

// ---------------------------------------------------------------------------------------------------
// Session

HilSession::HilSession(const Scenario& scenario, const HilOptions& options)
    : scenario_(scenario), options_(options) {
  SimulatorOptions so = options_.sim;
  so.bus_uris.clear();  // lockstep: in-process buses only
  sim_ = std::make_unique<Simulator>(scenario_, so);
  loop_ = std::make_unique<FirmwareInLoop>(*sim_, firmware_params_for(scenario_, options_.params));
  for (const ValueCorruption& c : options_.corruptions) loop_->add_value_corruption(c);
  loop_->set_hooks(options_.hooks);
  const bool grasp = options_.grasp && scenario_.grasp.present;
  if (scenario_.grasp.present) command_ = grasp_command_for(scenario_, sim_->plant(), 100);
  GraspScriptOptions so_script;
  so_script.reset_fallback_s = options_.reset_fallback_s;
  so_script.reset_wait_s = options_.reset_wait_s;
  so_script.max_attempts = options_.max_attempts;
  so_script.first_id = command_.id;
  std::vector<hal::GraspCommand> commands;
  if (grasp) commands.push_back(command_);
  script_ = std::make_unique<GraspScript>(so_script, std::move(commands));
  loop_->set_host_task(script_.get());
  if (scenario_.grasp.present && !scenario_.grasp.object.empty()) {
    const int object = sim_->plant().find_object(scenario_.grasp.object);
    if (object >= 0) lift_.emplace(sim_->plant(), object);
  }
  end_ns_ = from_seconds(options_.duration_s.value_or(scenario_.duration_s));
}

HilSession::~HilSession() {
  if (loop_) loop_->set_host_task(nullptr);
}

Status HilSession::step() {
  const Status s = sim_->step();
  const Plant& plant = sim_->plant();
  if (lift_) {
    const fw::SequencerPhase p = firmware().topics().sequencer.latest().phase;
    lift_->set_window(p == fw::SequencerPhase::kLift || p == fw::SequencerPhase::kVerify);
    lift_->sample(plant, sim_->now());
  }
  for (GroundTruthProbe* probe : probes_) probe->sample(plant, sim_->now());
  return s;
}

bool HilSession::done() const {
  if (sim_->now() >= end_ns_) return true;
  return options_.stop_at_outcome && script_->done() &&
         sim_->now() - script_->outcome_at_ns() >= from_seconds(options_.settle_s);
}

hal::SequencerPhase HilSession::host_phase() const {
  return script_->phase();
}

HilResult HilSession::run(const std::function<void(const HilSession&)>& progress, double progress_s) {
  const DurationNs every = progress_s > 0.0 ? from_seconds(progress_s) : 0;
  TimeNs next = every;
  while (!done()) {
    step();
    if (progress && every > 0 && sim_->now() >= next) {
      progress(*this);
      next += every;
    }
  }
  return result();
}

HilResult HilSession::result() const {
  HilResult r;
  const GraspScript& s = *script_;
  r.finished = s.final_status().has_value();
  if (const auto& f = s.final_status()) {
    r.outcome = f->outcome;
    r.reason = f->reason;
    r.reason_name = host::link::to_string(f->reason);
    r.outcome_time_s = to_seconds(s.outcome_at_ns());
  }
  r.grasp_sent_s = s.sent().empty() ? 0.0 : to_seconds(s.sent().back().sent_ns);
  r.attempts = s.attempts();
  r.resets = s.resets();
  for (const hal::FaultReport& f : host().faults()) r.faults.push_back(to_hil_fault(f));
  r.phases = s.phases();
  if (lift_) {
    r.lift_height_m = lift_->lift_m();
    r.final_rise_m = lift_->final_rise_m();
  }
  r.reported_lift_height_m = s.reported_lift_m();
  const SimulatorStats& st = sim_->stats();
  r.duration_s = st.sim_s;
  r.ticks = st.ticks;
  r.wall_s = st.wall_s;
  r.real_time_factor = st.real_time_factor();
  r.plant_wall_s = st.plant_wall_s;
  const std::vector<std::string> paths = sim_->log_paths();
  for (const std::string& name : sim_->bus_names()) {
    HilBus b;
    b.name = name;
    b.digest = sim_->log_digest(name);
    b.lines = sim_->log_lines(name);
    if (const auto* bus = sim_->inproc_bus(name)) {
      b.frames = bus->stats().frames.value();
      b.load = bus->load_total();
    }
    for (const std::string& p : paths) {
      const std::string tail = "/" + name + ".log";
      if (p.size() >= tail.size() && p.compare(p.size() - tail.size(), tail.size(), tail) == 0)
        b.log_path = p;
    }
    r.buses.push_back(std::move(b));
  }
  r.corrupted_frames = loop_->corrupted_frames();
  return r;
}

}  // namespace gk::sim
