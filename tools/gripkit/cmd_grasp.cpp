// gripkit grasp: one GraspCommand over the host link to a running firmware (gripkit-fw, or a robot), then
// wait for its final Status. The host side of the link is sim/lockstep's HostLinkClient (ISO-TP + codec).
//
//   gripkit grasp --bus host=udp://239.74.163.2:43116 --pose 0.487,0.109,0.075,3.14159,0,-1.5708 --width
//   0.055
//                 [--force 40] [--timeout 60] [--pre-grasp-distance 0.125] [--tcp-offset 0.1833] --json
//                 out.json
// The pose is the TCP (between the jaws) in the arm base frame, x,y,z in m and roll,pitch,yaw in rad
// (R = Rz(yaw) Ry(pitch) Rx(roll)); the approach runs along the TCP's z axis from the pre-grasp pose
// --pre-grasp-distance before it. The firmware's kinematics end at the flange, so the command carries
// flange poses: TCP minus --tcp-offset along the tool axis (the simulated cell's PG70 + F/T: 0.1833 m).
// Before the grasp the host sends a Reset (the firmware moves nothing before one) unless --no-reset; a
// grasp rejected because the arm or the supervisor was not ready yet is retried after a new reset.
// The link is authenticated (docs/can-protocol.md): the key is host.key of the cell configuration
// (--config FILE; default $GRIPKIT_FIRMWARE_CONFIG, else firmware/sim-cell.json of the config directory,
// hal/platform/data_dir.hpp), the session comes from the firmware's StatusReport; Heartbeats go out every 100
// ms. Once the firmware was seen, 1 s without a StatusReport (30 Hz normally) ends the run: outcome
// "firmware-lost".
// Exit status: 0 a final outcome arrived (whatever it is; read the JSON), 1 no firmware answered, the
// firmware fell silent, or no final outcome within --timeout, 2 bad input.
#include <time.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/control/safety_supervisor.hpp"
#include "hal/backends/bus_factory.hpp"
#include "hal/platform/clock.hpp"
#include "sim/lockstep/host_link_client.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/command.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;
using json = nlohmann::json;

struct GraspArgs {
  std::string bus;  // host=URI
  std::string pose;
  double width = -1.0;
  double force = 40.0;
  double timeout = 60.0;
  double pre_distance = 0.125;
  double tcp_offset = 0.1833;
  std::string json_out;
  bool no_reset = false;
  double reset_wait = 0.6;
  double linger = 0.5;
  int attempts = 4;
  bool quiet = false;
  std::string config;  // cell configuration (host.key)
};

constexpr double kFirmwareSilentS =
    1.0;  // StatusReports come at host.status_rate_hz: 30 Hz by default, 5 Hz at least

std::vector<double> parse_numbers(const std::string& s, std::size_t n, const char* what) {
  std::vector<double> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw UsageError(std::string("grasp: ") + what + ": '" + item + "' is not a number");
    }
    out.push_back(v);
  }
  if (out.size() != n) {
    throw UsageError(std::string("grasp: ") + what + ": expected " + std::to_string(n) +
                     " comma-separated numbers, got " + std::to_string(out.size()));
  }
  return out;
}

gk::hal::Pose to_wire(const Eigen::Isometry3d& p) {
  gk::hal::Pose w;
  const Eigen::Quaterniond q(p.rotation());
  w.position_m = {p.translation().x(), p.translation().y(), p.translation().z()};
  w.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return w;
}

void sleep_ms(int n) {
  timespec t{0, static_cast<long>(n) * 1'000'000L};
  nanosleep(&t, nullptr);
}

json pose_json(const gk::hal::Pose& p) {
  return {{"xyz", p.position_m}, {"wxyz", p.orientation_wxyz}};
}

void run(const GraspArgs& a) {
  // Input.
  const std::size_t eq = a.bus.find('=');
  if (eq == std::string::npos || a.bus.substr(0, eq) != "host" || eq + 1 == a.bus.size()) {
    throw UsageError("grasp: --bus must be host=URI (the host-link bus)");
  }
  const std::string uri = a.bus.substr(eq + 1);
  const std::vector<double> v = parse_numbers(a.pose, 6, "--pose x,y,z,roll,pitch,yaw");
  if (!(a.width > 0.0 && a.width <= 1.0)) throw UsageError("grasp: --width must be in (0, 1] m");
  if (!(a.force > 0.0 && a.force <= 1000.0)) throw UsageError("grasp: --force must be in (0, 1000] N");
  if (!(a.timeout > 0.0 && a.timeout <= 3600.0)) throw UsageError("grasp: --timeout must be in (0, 3600] s");
  if (!(a.pre_distance > 0.0 && a.pre_distance <= 1.0))
    throw UsageError("grasp: --pre-grasp-distance must be in (0, 1] m");
  if (!(a.tcp_offset >= 0.0 && a.tcp_offset <= 1.0))
    throw UsageError("grasp: --tcp-offset must be in [0, 1] m");
  if (a.json_out.empty()) throw UsageError("grasp: --json OUT is required");
  if (a.attempts < 1) throw UsageError("grasp: --attempts must be >= 1");
  if (!(a.linger >= 0.0 && a.linger <= 60.0)) throw UsageError("grasp: --linger must be in [0, 60] s");
  if (!(a.reset_wait >= 0.0 && a.reset_wait <= 60.0))
    throw UsageError("grasp: --reset-wait must be in [0, 60] s");

  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  tcp.linear() =
      (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d approach = tcp.linear().col(2);
  Eigen::Isometry3d tcp_pre = tcp;
  tcp_pre.translation() -= a.pre_distance * approach;
  Eigen::Isometry3d flange_T_tcp = Eigen::Isometry3d::Identity();
  flange_T_tcp.translation() = Eigen::Vector3d(0, 0, a.tcp_offset);
  gk::hal::GraspCommand cmd;
  cmd.grasp = to_wire(tcp * flange_T_tcp.inverse());
  cmd.pre_grasp = to_wire(tcp_pre * flange_T_tcp.inverse());
  cmd.approach = {approach.x(), approach.y(), approach.z()};
  cmd.opening_m = a.width;
  cmd.force_limit_n = a.force;
  cmd.type = gk::hal::GraspType::kParallelJaw;

  const gk::fw::Params cell = gk::tools::load_cell_params(a.config, "grasp");

  gk::hal::BusUri parsed;
  std::string error;
  if (!gk::hal::parse_bus_uri(uri, parsed, error)) throw UsageError("grasp: --bus " + uri + ": " + error);
  gk::hal::BusOptions bo;
  bo.name = "host";
  gk::hal::OpenedBus opened = gk::hal::open_bus(uri, bo);
  if (!opened) {
    if (opened.status == gk::Status::kInvalid) throw UsageError("grasp: --bus " + uri + ": " + opened.error);
    throw Failure("grasp: bus " + uri + ": " + opened.error);
  }
  gk::sim::HostLinkClientConfig hc;
  hc.key = cell.host.key;
  gk::sim::HostLinkClient host(*opened.bus, hc);

  // The host script: wait for the firmware, reset, grasp, wait for the outcome.
  enum class Step { kWaitFirmware, kResetWait, kWaitOutcome, kDone };
  Step step = Step::kWaitFirmware;
  const gk::TimeNs t0 = gk::hal::monotonic_ns();
  const gk::TimeNs deadline = t0 + gk::from_seconds(a.timeout);
  gk::TimeNs reset_at = 0;
  std::int64_t status_time_at_send = 0;
  std::int64_t first_send_fw_ns = INT64_MAX;  // firmware time of the status before the first GraspCommand
  std::uint32_t id = static_cast<std::uint32_t>((t0 / 1000) & 0x7FFFFFFF) | 1u;
  int attempts = 0, resets = 0;
  std::optional<gk::hal::StatusReport> final;
  std::vector<std::pair<double, gk::hal::SequencerPhase>> phases;
  double lift = 0.0;
  bool saw_firmware = false;
  bool firmware_lost = false;
  while (step != Step::kDone) {
    const gk::TimeNs now = gk::hal::monotonic_ns();
    if (now >= deadline) break;
    host.poll(now);
    if (saw_firmware && now - host.last_status_rx_ns() > gk::from_seconds(kFirmwareSilentS)) {
      firmware_lost = true;
      break;
    }
    const auto& st = host.last_status();
    if (st) {
      saw_firmware = true;
      if (phases.empty() || phases.back().second != st->phase)
        phases.push_back({gk::to_seconds(now - t0), st->phase});
      if (st->command_id == cmd.id) lift = std::max(lift, static_cast<double>(st->lift_height_m));
    }
    switch (step) {
      case Step::kWaitFirmware:
        if (st) {
          if (a.no_reset) {
            reset_at = now - gk::from_seconds(a.reset_wait);
          } else {
            host.send(gk::hal::ResetCommand{static_cast<std::uint32_t>(++resets)});
            reset_at = now;
          }
          step = Step::kResetWait;
        }
        break;
      case Step::kResetWait:
        if (now - reset_at >= gk::from_seconds(a.reset_wait)) {
          cmd.id = id + static_cast<std::uint32_t>(attempts++);
          status_time_at_send = st ? st->time_ns : 0;
          first_send_fw_ns = std::min(first_send_fw_ns, status_time_at_send);
          if (!host.send(cmd, &error)) throw UsageError("grasp: " + error);
          if (!a.quiet) {
            std::printf("gripkit grasp: sent GraspCommand %u (attempt %d)\n", cmd.id, attempts);
            std::fflush(stdout);
          }
          step = Step::kWaitOutcome;
        }
        break;
      case Step::kWaitOutcome:
        if (st && st->command_id == cmd.id && gk::sim::is_final(st->outcome) &&
            st->time_ns > status_time_at_send + gk::ms(40)) {
          const auto reason = static_cast<gk::fw::GraspReason>(st->reason);
          if (st->outcome == gk::hal::GraspOutcome::kRejected &&
              (reason == gk::fw::GraspReason::kSafetyNotReady ||
               reason == gk::fw::GraspReason::kArmNotReady) &&
              attempts < a.attempts && !a.no_reset) {
            host.send(gk::hal::ResetCommand{static_cast<std::uint32_t>(++resets)});
            reset_at = now;
            step = Step::kResetWait;
            break;
          }
          final = *st;
          step = Step::kDone;
        }
        break;
      case Step::kDone:
        break;
    }
    sleep_ms(1);
  }
  // Let the fault reports that trail the final status arrive (other devices' staleness timeouts).
  const gk::TimeNs linger_end = gk::hal::monotonic_ns() + gk::from_seconds(final ? a.linger : 0.0);
  while (gk::hal::monotonic_ns() < linger_end) {
    host.poll(gk::hal::monotonic_ns());
    sleep_ms(1);
  }

  json j;
  j["bus"] = uri;
  j["command_id"] = cmd.id;
  j["attempts"] = attempts;
  j["resets"] = resets;
  j["firmware_seen"] = saw_firmware;
  j["outcome"] = final           ? gk::sim::to_string(final->outcome)
                 : firmware_lost ? "firmware-lost"
                 : saw_firmware  ? "incomplete"
                                 : "no-firmware";
  j["reason"] = final ? gk::fw::to_string(static_cast<gk::fw::GraspReason>(final->reason)) : "none";
  j["time_s"] = gk::to_seconds(gk::hal::monotonic_ns() - t0);
  j["lift_height_m"] = lift;
  if (const auto& st = host.last_status()) {
    j["status"] = {{"phase", gk::sim::to_string(st->phase)},
                   {"outcome", gk::sim::to_string(st->outcome)},
                   {"active_faults", st->active_faults},
                   {"first_fault_code", st->first_fault_code},
                   {"firmware_time_s", gk::to_seconds(st->time_ns)}};
  }
  if (const auto& t = host.last_telemetry()) {
    j["telemetry"] = {{"arm_position_rad", t->arm_position_rad},
                      {"gripper_opening_m", t->gripper_opening_m},
                      {"gripper_force_n", t->gripper_force_n}};
  }
  j["faults"] = json::array();
  for (const auto& f : host.faults()) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%04X", f.code);
    const auto c = static_cast<std::uint8_t>(f.code >> 8);
    j["faults"].push_back(
        {{"code", hex},
         {"name", c < static_cast<std::uint8_t>(gk::fw::FaultCode::kCount)
                      ? gk::fw::to_string(static_cast<gk::fw::FaultCode>(c))
                      : "unknown"},
         {"device", gk::sim::to_string(f.device)},
         {"detail", f.detail},
         {"device_error", f.device_error},
         {"before_grasp", f.time_ns <= first_send_fw_ns},  // latched at start-up and cleared by the reset
         {"firmware_time_s", gk::to_seconds(f.time_ns)}});
  }
  j["phases"] = json::array();
  for (const auto& [t, p] : phases) j["phases"].push_back({{"time_s", t}, {"phase", gk::sim::to_string(p)}});
  j["command"] = {{"pre_grasp", pose_json(cmd.pre_grasp)},
                  {"grasp", pose_json(cmd.grasp)},
                  {"approach", cmd.approach},
                  {"opening_m", cmd.opening_m},
                  {"force_limit_n", cmd.force_limit_n},
                  {"tcp_offset_m", a.tcp_offset}};
  j["link"] = {{"statuses", host.counters().statuses},
               {"telemetry", host.counters().telemetry},
               {"fault_reports", host.counters().fault_reports},
               {"decode_rejects", host.counters().decode_rejects},
               {"transfers_failed", host.counters().transfers_failed},
               {"bad_mac", host.counters().bad_mac},
               {"wrong_session", host.counters().wrong_session},
               {"stale_counter", host.counters().stale_counter},
               {"heartbeats_sent", host.counters().heartbeats_sent},
               {"session", host.session()},
               {"counter", host.counter()}};
  if (const auto& st = host.last_status()) {
    // What the firmware refused from the host side of the link since it booted.
    j["link"]["firmware_rejected"] = {{"bad_mac", st->rejected_bad_mac},
                                      {"stale_counter", st->rejected_stale_counter},
                                      {"wrong_session", st->rejected_wrong_session}};
  }
  std::ofstream out(a.json_out);
  out << j.dump(2) << "\n";
  if (!out) throw Failure("grasp: cannot write '" + a.json_out + "'");
  if (!a.quiet) {
    std::printf("gripkit grasp: %s (%s) after %.3f s, %zu fault report(s)\n",
                j["outcome"].get<std::string>().c_str(), j["reason"].get<std::string>().c_str(),
                j["time_s"].get<double>(), host.faults().size());
  }
  if (firmware_lost) {
    char line[64];
    std::snprintf(line, sizeof line, "grasp: firmware silent for %.1f s", kFirmwareSilentS);
    throw Failure(line);
  }
  if (!saw_firmware && host.counters().bad_mac > 0) {
    throw Failure("grasp: " + std::to_string(host.counters().bad_mac) + " firmware message(s) on " + uri +
                  " failed authentication: host.key differs from the firmware's");
  }
  if (!saw_firmware)
    throw Failure("grasp: no firmware answered on " + uri + " within " + std::to_string(a.timeout) + " s");
  if (!final) throw Failure("grasp: no final outcome within " + std::to_string(a.timeout) + " s");
}

void add_grasp(CLI::App& app) {
  auto a = std::make_shared<GraspArgs>();
  CLI::App* cmd = app.add_subcommand(
      "grasp", "send one GraspCommand over the host link to a running firmware, wait for the outcome");
  cmd->add_option("--bus", a->bus, "host=URI: the host-link bus (udp://GROUP:PORT or socketcan://IFACE)")
      ->required();
  cmd->add_option("--pose", a->pose, "grasp TCP pose in the arm base frame: x,y,z,roll,pitch,yaw (m, rad)")
      ->required();
  cmd->add_option("--width", a->width, "jaw opening before closing (m)")->required();
  cmd->add_option("--force", a->force, "grip force limit (N, default 40)");
  cmd->add_option("--timeout", a->timeout, "seconds to wait for the final outcome (default 60)");
  cmd->add_option("--pre-grasp-distance", a->pre_distance,
                  "approach length along the TCP z axis (m, default 0.125)");
  cmd->add_option("--tcp-offset", a->tcp_offset,
                  "flange to TCP along the tool axis (m, default 0.1833: PG70 + F/T)");
  cmd->add_option("--attempts", a->attempts,
                  "grasps sent at most while the firmware is not ready (default 4)");
  cmd->add_option("--reset-wait", a->reset_wait, "seconds between the reset and the grasp (default 0.6)");
  cmd->add_option("--linger", a->linger,
                  "seconds to keep listening for fault reports after the outcome (default 0.5)");
  cmd->add_flag("--no-reset", a->no_reset, "do not send a Reset before the grasp");
  cmd->add_option(
      "--config", a->config,
      "cell configuration (firmware JSON) holding host.key (default $GRIPKIT_FIRMWARE_CONFIG, else "
      "config/firmware/sim-cell.json)");
  cmd->add_option("--json", a->json_out, "write the outcome as JSON to OUT")->required();
  cmd->add_flag("-q,--quiet", a->quiet, "no progress output");
  cmd->callback([a] { run(*a); });
}

}  // namespace

GK_REGISTER_COMMAND(grasp, add_grasp);
