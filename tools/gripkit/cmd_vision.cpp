// gripkit vision: the vision process. Reads stereo pairs from a camera SOURCE, runs host/vision's pipeline
// on each (constellation hand pose, per-frame failure reasons) and, with --bus host=URI, sends a
// VisionMeasurement per good frame to the firmware over the host link, stamped on the firmware clock.
//
//   gripkit vision --camera DIR --calibration calib.json [--json OUT]         left_NNNN.png + right_NNNN.png
//   gripkit vision --camera unix:/tmp/gk-cam --scenario servo-calib-error --bus host=udp://239.74.163.2:43116
//   gripkit vision --camera unix:/tmp/gk-cam --scenario servo-calib-error --record DIR   (frames -> PNGs)
//
// Calibration: --calibration FILE (host/vision/stereo_calibration.hpp JSON), else the scenario's camera
// block. Target pose (flange, arm base frame): --target x,y,z,qw,qx,qy,qz; else, for a scenario whose camera
// block has object_markers, the measured object pose (object constellation) * the planned object->grasp
// transform (as gripkit run's producer: "target_source": "object-markers"); else the scenario's grasp. Clock:
// the firmware - CLOCK_MONOTONIC offset from StatusReport receive times (the largest of the last 64, the
// least delayed); capture times of DIR frames are start + index / --rate. Host link: authenticated with
// host.key of the cell configuration (--config FILE; default as gripkit grasp); measurements wait for the
// firmware's StatusReport (its session). No Heartbeats: the process that commands the cell (gripkit grasp)
// keeps the host watchdog fed. Exit: 0 done, 2 bad input (unknown source, calibration refused with the field
// named), 1 I/O failure.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "hal/backends/bus_factory.hpp"
#include "host/link/host_link_client.hpp"
#include "host/vision/camera_stream.hpp"
#include "host/vision/vision_pipeline.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/plant/plant.hpp"
#include "sim/scenarios/vision/vision_producer.hpp"
#include "tools/gripkit/cell_config.hpp"
#include "tools/gripkit/command.hpp"

namespace {

using gk::tools::Failure;
using gk::tools::UsageError;
using json = nlohmann::json;
namespace fs = std::filesystem;

volatile std::sig_atomic_t g_vision_stop = 0;
void on_vision_stop(int) {
  g_vision_stop = 1;
}

struct VisionArgs {
  std::string camera;
  std::string bus;
  std::string scenario;
  std::string calibration;
  std::string target;
  std::string json_out;
  std::string annotate_dir;
  std::string record_dir;
  std::string config;
  double rate_hz = 30.0;
  double duration_s = 0.0;
  std::uint64_t max_frames = 0;
  bool quiet = false;
};

struct PairFile {
  std::string name;
  fs::path left, right;  // empty when missing
};

// left_<id>.<ext> / right_<id>.<ext>, paired by <id>, sorted by <id>.
std::vector<PairFile> list_pairs(const fs::path& dir) {
  std::vector<PairFile> pairs;
  auto find = [&](const std::string& id) -> PairFile& {
    for (PairFile& p : pairs) {
      if (p.name == id) return p;
    }
    pairs.push_back({id, {}, {}});
    return pairs.back();
  };
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string stem = e.path().stem().string();
    if (stem.rfind("left_", 0) == 0) find(stem.substr(5)).left = e.path();
    if (stem.rfind("right_", 0) == 0) find(stem.substr(6)).right = e.path();
  }
  std::sort(pairs.begin(), pairs.end(), [](const PairFile& a, const PairFile& b) { return a.name < b.name; });
  return pairs;
}

// cv::imread with libpng's and libjpeg's own messages about a corrupt file kept off stderr (the
// failure is reported once, as this tool's own line).
cv::Mat read_image_quietly(const fs::path& path) {
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved >= 0 && null >= 0) ::dup2(null, 2);
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (saved >= 0 && null >= 0) ::dup2(saved, 2);
  if (null >= 0) ::close(null);
  if (saved >= 0) ::close(saved);
  return img;
}

gk::hal::Pose parse_target(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(d))
      throw UsageError("vision: --target: '" + item + "' is not a number");
    v.push_back(d);
  }
  if (v.size() != 7) throw UsageError("vision: --target: expected x,y,z,qw,qx,qy,qz (7 numbers)");
  const double n = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  if (std::abs(n - 1.0) > 1e-3) throw UsageError("vision: --target: quaternion must have unit norm");
  gk::hal::Pose p;
  p.position_m = {v[0], v[1], v[2]};
  p.orientation_wxyz = {v[3] / n, v[4] / n, v[5] / n, v[6] / n};
  return p;
}

json pose_json(const gk::hal::Pose& p) {
  return {{"position_m", p.position_m}, {"orientation_wxyz", p.orientation_wxyz}};
}

class Sender {
 public:
  // object_from_target set: the target is the measured object pose * object_from_target (frames without the
  // object constellation send nothing); else the fixed `target`.
  Sender(const std::string& spec, const gk::hal::Pose& target,
         std::optional<Eigen::Isometry3d> object_from_target, const gk::proto::host_link::LinkKey& key)
      : target_(target), object_from_target_(object_from_target) {
    if (spec.rfind("host=", 0) != 0) throw UsageError("vision: --bus: expected host=URI");
    gk::hal::BusOptions o;
    o.name = "host";
    opened_ = gk::hal::open_bus(spec.substr(5), o);
    if (!opened_) {
      if (opened_.status == gk::Status::kInvalid) throw UsageError("vision: --bus: " + opened_.error);
      throw Failure("vision: --bus: " + opened_.error);
    }
    gk::host::link::HostLinkClientConfig hc;
    hc.key = key;
    hc.heartbeat_period_ns = 0;
    client_ = std::make_unique<gk::host::link::HostLinkClient>(*opened_.bus, hc);
  }
  void poll() {
    const std::int64_t now = gk::host::monotonic_ns();
    client_->poll(now);
    const auto& st = client_->last_status();
    if (st && st->time_ns != last_status_) {
      last_status_ = st->time_ns;
      offsets_.push_back(st->time_ns - client_->last_status_rx_ns());
      while (offsets_.size() > 64) offsets_.pop_front();
      offset_ = *std::max_element(offsets_.begin(), offsets_.end());
    }
  }
  // Sends the frame's measurement; false when there is no clock mapping yet.
  bool send(const gk::host::VisionFrameResult& r, std::int64_t capture_mono_ns) {
    if (!offset_) {
      ++no_clock_;
      return false;
    }
    const auto m = object_from_target_
                       ? gk::host::to_measurement(r, capture_mono_ns + *offset_, *object_from_target_)
                       : gk::host::to_measurement(r, capture_mono_ns + *offset_, target_);
    if (m && client_->send(*m)) ++sent_;
    return true;
  }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t no_clock() const { return no_clock_; }
  std::optional<std::int64_t> offset() const { return offset_; }

 private:
  gk::hal::Pose target_;
  std::optional<Eigen::Isometry3d> object_from_target_;
  gk::hal::OpenedBus opened_;
  std::unique_ptr<gk::host::link::HostLinkClient> client_;
  gk::TimeNs last_status_ = -1;
  std::deque<std::int64_t> offsets_;
  std::optional<std::int64_t> offset_;
  std::uint64_t sent_ = 0, no_clock_ = 0;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void run_vision(const VisionArgs& a) {
  if (a.camera.empty()) throw UsageError("vision: --camera SOURCE is required (a directory or unix:PATH)");
  if (!(a.rate_hz > 0.0 && a.rate_hz <= 1000.0)) throw UsageError("vision: --rate must be in (0, 1000] Hz");
  if (!(a.duration_s >= 0.0 && a.duration_s <= 1e6))
    throw UsageError("vision: --duration must be in [0, 1e6] s");
  // The JSON file is opened before any frame is read, so a bad path is refused at once.
  std::ofstream json_file;
  if (!a.json_out.empty()) {
    json_file.open(a.json_out);
    if (!json_file) throw UsageError("vision: --json " + a.json_out + ": cannot open for writing");
  }

  std::optional<gk::sim::Scenario> scenario;
  if (!a.scenario.empty()) {
    try {
      scenario = gk::sim::load_scenario(a.scenario);
    } catch (const gk::sim::ScenarioError& e) {
      throw UsageError(std::string("vision: ") + e.what());
    }
  }
  gk::host::StereoCalibration calib;
  if (!a.calibration.empty()) {
    const gk::host::CalibrationLoad l = gk::host::load_stereo_calibration(a.calibration);
    if (!l.calibration) throw UsageError("vision: calibration refused: " + l.error);
    calib = *l.calibration;
  } else if (scenario && scenario->camera.present) {
    calib = gk::sim::calibration_for(*scenario, gk::sim::camera_config_for(*scenario, 1));
  } else {
    throw UsageError("vision: needs --calibration FILE or a --scenario with a camera block");
  }
  if (const std::string e = gk::host::check_pipeline_calibration(calib); !e.empty()) {
    throw UsageError("vision: calibration refused: " + e);
  }
  gk::hal::Pose target;
  bool have_target = false;
  std::optional<Eigen::Isometry3d> object_from_target;  // measured-object target (scenario object markers)
  if (!a.target.empty()) {
    target = parse_target(a.target);
    have_target = true;
  } else if (scenario && scenario->grasp.present) {
    const gk::sim::Plant plant(scenario->plant);
    target = gk::sim::grasp_command_for(*scenario, plant, 1).grasp;
    have_target = true;
    object_from_target = gk::sim::planned_object_from_target(*scenario, target);
  }
  // The object constellation is searched when the target comes from it (as gripkit run's producer does).
  gk::host::VisionPipeline pipeline(
      calib, object_from_target ? gk::sim::pipeline_config_for(*scenario) : gk::host::VisionPipelineConfig{});
  std::unique_ptr<Sender> sender;
  if (!a.bus.empty()) {
    if (!have_target) throw UsageError("vision: --bus needs a target: --target or a --scenario with a grasp");
    const gk::fw::Params cell = gk::tools::load_cell_params(a.config, "vision");
    sender = std::make_unique<Sender>(a.bus, target, object_from_target, cell.host.key);
  }

  // Source.
  const bool socket = a.camera.rfind("unix:", 0) == 0;
  std::vector<PairFile> files;
  gk::host::CameraStreamClient stream;
  if (socket) {
    std::string error;
    if (!stream.connect(a.camera.substr(5), &error)) throw Failure("vision: " + error);
  } else {
    std::error_code ec;
    if (!fs::is_directory(a.camera, ec))
      throw UsageError("vision: --camera '" + a.camera + "': not a directory or unix:PATH");
    files = list_pairs(a.camera);
    if (files.empty()) throw UsageError("vision: --camera '" + a.camera + "': no left_*/right_* images");
  }
  if (!a.annotate_dir.empty()) fs::create_directories(a.annotate_dir);
  if (!a.record_dir.empty()) fs::create_directories(a.record_dir);

  std::signal(SIGINT, on_vision_stop);
  std::signal(SIGTERM, on_vision_stop);
  json frames = json::array();
  std::vector<double> tracker_ms;
  const std::int64_t start = gk::host::monotonic_ns();
  const auto deadline =
      a.duration_s > 0.0 ? start + static_cast<std::int64_t>(a.duration_s * 1e9) : INT64_MAX;
  std::uint64_t n = 0;
  std::size_t next_file = 0;
  std::string first_bad_file;  // directory source: the first image that does not decode or has no partner
  while (!g_vision_stop && (a.max_frames == 0 || n < a.max_frames) && gk::host::monotonic_ns() < deadline) {
    if (sender) sender->poll();
    cv::Mat left, right;
    std::string name;
    std::int64_t capture = 0;
    std::optional<gk::host::VisionFrameResult> pre;  // a frame refused before the pipeline
    if (socket) {
      gk::host::StreamFrame f;
      std::string error;
      const int got = stream.read(&f, 5, &error);
      if (got == 0) continue;
      if (got < 0) {
        if (!a.quiet) std::printf("gripkit vision: %s\n", error.c_str());
        break;
      }
      left = f.left;
      right = f.right;
      capture = f.capture_mono_ns;
      name = std::to_string(f.index);
    } else {
      if (next_file >= files.size()) break;
      const PairFile& p = files[next_file++];
      name = p.name;
      capture = start + static_cast<std::int64_t>(static_cast<double>(n) / a.rate_hz * 1e9);
      if (sender) {  // pace the directory at --rate
        while (gk::host::monotonic_ns() < capture && !g_vision_stop) {
          sender->poll();
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      }
      if (!p.left.empty()) left = read_image_quietly(p.left);
      if (!p.right.empty()) right = read_image_quietly(p.right);
      for (int side = 0; side < 2 && !pre; ++side) {
        const fs::path& path = side == 0 ? p.left : p.right;
        const cv::Mat& img = side == 0 ? left : right;
        if (!path.empty() && img.empty()) {
          pre = pipeline.reject(gk::host::FrameFailure::kCorruptImage,
                                path.filename().string() + " does not decode");
          if (first_bad_file.empty()) first_bad_file = path.filename().string() + " does not decode";
        }
      }
      if (first_bad_file.empty() && (p.left.empty() || p.right.empty())) {
        first_bad_file = (p.left.empty() ? p.right : p.left).filename().string() + " has no " +
                         (p.left.empty() ? "left_" : "right_") + p.name + " partner";
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const gk::host::VisionFrameResult r = pre ? *pre : pipeline.process(left, right);
    const double ms = ms_since(t0);
    if (!pre) tracker_ms.push_back(ms);
    ++n;
    bool sent = false;
    if (sender && r.ok) sent = sender->send(r, capture);
    json fj{{"frame", name}, {"ok", r.ok}, {"failure", gk::host::to_string(r.failure)}, {"tracker_ms", ms}};
    if (r.ok) {
      fj["hand"] = pose_json(gk::host::to_hal_pose(r.base_from_hand));
      fj["quality"] = r.quality;
      if (r.object_measured) {
        fj["object"] = pose_json(gk::host::to_hal_pose(r.base_from_object));
        if (object_from_target)
          fj["target"] = pose_json(gk::host::to_hal_pose(r.base_from_object * *object_from_target));
      }
      fj["markers_used"] = r.markers_used;
      fj["fit_rms_mm"] = 1e3 * r.fit_rms_m;
      fj["sent"] = sent;
    } else {
      fj["detail"] = r.detail;
    }
    frames.push_back(fj);
    if (!a.quiet) {
      if (r.ok) {
        const Eigen::Vector3d p = r.base_from_hand.translation();
        std::printf("frame %s: ok hand [%.4f %.4f %.4f] m, %d markers, rms %.2f mm, quality %.2f%s\n",
                    name.c_str(), p.x(), p.y(), p.z(), r.markers_used, 1e3 * r.fit_rms_m, r.quality,
                    sent ? ", sent" : "");
      } else {
        std::printf("frame %s: %s (%s)\n", name.c_str(), gk::host::to_string(r.failure), r.detail.c_str());
      }
    }
    if (!a.record_dir.empty() && socket) {  // a directory source gripkit vision can read back
      char id[32];
      std::snprintf(id, sizeof id, "%06llu", static_cast<unsigned long long>(std::stoull(name)));
      cv::imwrite((fs::path(a.record_dir) / (std::string("left_") + id + ".png")).string(), left);
      cv::imwrite((fs::path(a.record_dir) / (std::string("right_") + id + ".png")).string(), right);
      fj["recorded"] = id;
      frames.back() = fj;
    }
    if (!a.annotate_dir.empty() && !left.empty()) {
      cv::imwrite((fs::path(a.annotate_dir) / ("tracked_" + name + ".png")).string(),
                  gk::host::draw_detections(left, r, calib, true));
    }
  }

  const gk::host::VisionCounters& c = pipeline.counters();
  std::vector<double> sorted = tracker_ms;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  json j;
  j["source"] = a.camera;
  j["frames"] = c.frames;
  j["measurements"] = c.measurements;
  json f;
  for (int i = 1; i < gk::host::kFrameFailureCount; ++i) {
    const auto k = static_cast<gk::host::FrameFailure>(i);
    f[gk::host::to_string(k)] = c.failed(k);
  }
  j["failures"] = f;
  j["tracker_ms_median"] = median;
  j["sent"] = sender ? sender->sent() : 0;
  j["no_clock"] = sender ? sender->no_clock() : 0;
  if (have_target) j["target"] = pose_json(target);
  j["target_source"] = !a.target.empty()    ? "--target"
                       : object_from_target ? "object-markers"
                       : have_target        ? "grasp"
                                            : "none";
  j["per_frame"] = frames;
  if (!a.json_out.empty()) {
    json_file << j.dump(2) << "\n";
    json_file.close();
    if (!json_file) throw Failure("vision: cannot write '" + a.json_out + "'");
  }
  if (!a.quiet) {
    std::printf(
        "gripkit vision: %llu frames, %llu measurements (missing %llu, corrupt %llu, marker not found %llu, "
        "implausible %llu), tracker median %.2f ms, sent %llu\n",
        static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.measurements),
        static_cast<unsigned long long>(c.failed(gk::host::FrameFailure::kMissingImage)),
        static_cast<unsigned long long>(c.failed(gk::host::FrameFailure::kCorruptImage)),
        static_cast<unsigned long long>(c.failed(gk::host::FrameFailure::kMarkerNotFound)),
        static_cast<unsigned long long>(c.failed(gk::host::FrameFailure::kImplausibleTriangulation)), median,
        static_cast<unsigned long long>(sender ? sender->sent() : 0));
  }
  // A directory that gave no measurement because of bad files is bad input (the JSON is still written).
  if (!socket && c.measurements == 0 && !first_bad_file.empty()) {
    throw UsageError("vision: --camera '" + a.camera + "': no frame measured; " + first_bad_file);
  }
}

void add_vision(CLI::App& app) {
  auto a = std::make_shared<VisionArgs>();
  CLI::App* cmd = app.add_subcommand(
      "vision", "vision process: stereo frames -> hand pose -> VisionMeasurement on the host link");
  cmd->add_option(
      "--camera", a->camera,
      "SOURCE: a directory of left_ID/right_ID images, or unix:PATH (gripkit-sim --camera-socket)");
  cmd->add_option("--bus", a->bus,
                  "host=URI: send VisionMeasurements on this host bus (default: none, analyse only)");
  cmd->add_option(
      "--config", a->config,
      "cell configuration (firmware JSON) holding host.key (default $GRIPKIT_FIRMWARE_CONFIG, else "
      "config/firmware/sim-cell.json)");
  cmd->add_option("--scenario", a->scenario, "scenario: camera calibration and grasp target when not given");
  cmd->add_option("--calibration", a->calibration,
                  "stereo calibration JSON (host/vision/stereo_calibration.hpp)");
  cmd->add_option("--target", a->target, "target flange pose x,y,z,qw,qx,qy,qz in the arm base frame");
  cmd->add_option("--rate", a->rate_hz, "frame rate of a directory source, Hz (default 30)");
  cmd->add_option("--duration", a->duration_s, "stop after S seconds (0: at the end of the source)");
  cmd->add_option("--max-frames", a->max_frames, "stop after N frames (0: no limit)");
  cmd->add_option("--json", a->json_out, "write statistics and per-frame results as JSON");
  cmd->add_option("--annotate", a->annotate_dir, "write each left image with the detections drawn into DIR");
  cmd->add_option("--record", a->record_dir,
                  "write the frames of a socket source as left_ID/right_ID PNGs into DIR");
  cmd->add_flag("-q,--quiet", a->quiet, "no per-frame lines");
  cmd->callback([a] { run_vision(*a); });
}

}  // namespace

GK_REGISTER_COMMAND(vision, add_vision);
