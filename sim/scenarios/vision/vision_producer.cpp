#include "sim/scenarios/vision/vision_producer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "hal/base/prng.hpp"

namespace gk::sim {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double wall_ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

sim::StereoCameraConfig camera_config_for(const sim::Scenario& s, std::uint64_t seed) {
  const sim::CameraSpec& c = s.camera;
  sim::StereoCameraConfig cfg;
  cfg.left = sim::CameraIntrinsics{c.width, c.height, c.fx, c.fy, c.cx, c.cy};
  cfg.right = cfg.left;
  cfg.right_from_left = Eigen::Isometry3d(Eigen::Translation3d(-c.baseline_m, 0.0, 0.0));
  cfg.world_from_left = sim::look_at(c.eye, c.target);
  cfg.rate_hz = c.rate_hz;
  cfg.blur_sigma_px = c.blur_sigma_px;
  cfg.exposure_sigma = c.exposure_sigma;
  cfg.noise_sigma = c.noise_sigma;
  cfg.seed = seed;
  cfg.draw_arm = c.draw_arm;
  if (!c.object_markers.empty()) {
    int index = -1;
    for (std::size_t i = 0; i < s.plant.objects.size(); ++i) {
      if (s.plant.objects[i].name == s.grasp.object) index = static_cast<int>(i);
    }
    const std::vector<cv::Scalar> colours = sim::object_marker_colours();
    for (std::size_t i = 0; i < c.object_markers.size() && i < colours.size() && index >= 0; ++i) {
      cfg.object_markers.push_back({index, c.object_markers[i], c.object_marker_radius_m, colours[i]});
    }
  }
  return cfg;
}

host::StereoCalibration calibration_for(const sim::Scenario& s, const sim::StereoCameraConfig& cam) {
  host::StereoCalibration h;
  auto k = [](const sim::CameraIntrinsics& i) {
    host::PinholeIntrinsics p;
    p.width = i.width;
    p.height = i.height;
    p.fx = i.fx;
    p.fy = i.fy;
    p.cx = i.cx;
    p.cy = i.cy;
    return p;
  };
  h.left = k(cam.left);
  h.right = k(cam.right);
  h.right_from_left.rotation = cam.right_from_left.linear();
  h.right_from_left.translation_m = cam.right_from_left.translation();
  const Eigen::Isometry3d base_from_left = s.plant.arm.base_pose.inverse() * cam.world_from_left;
  h.base_from_left.rotation = base_from_left.linear();
  h.base_from_left.translation_m = base_from_left.translation();
  return h;
}

namespace {
const sim::Scenario& require_camera(const sim::Scenario& s) {
  if (!s.camera.present)
    throw std::invalid_argument("scenario " + s.name + ": no camera block (vision needs one)");
  return s;
}
}  // namespace

host::VisionPipelineConfig pipeline_config_for(const sim::Scenario& s) {
  host::VisionPipelineConfig p;
  if (!s.camera.object_markers.empty()) {
    p.object = host::object_constellation(s.camera.object_markers, s.camera.object_marker_radius_m);
  }
  return p;
}

std::optional<Eigen::Isometry3d> planned_object_from_target(const sim::Scenario& s, const hal::Pose& grasp) {
  if (s.camera.object_markers.empty() || !s.grasp.present) return std::nullopt;
  for (const auto& o : s.plant.objects) {
    if (o.name != s.grasp.object) continue;
    const Eigen::Isometry3d base_from_object0 = s.plant.arm.base_pose.inverse() * o.pose;
    return base_from_object0.inverse() * host::from_hal_pose(grasp);
  }
  return std::nullopt;
}

VisionProducer::VisionProducer(const sim::Scenario& scenario, const sim::Plant& plant,
                               const VisionFaults& faults, std::uint64_t seed)
    : scenario_(require_camera(scenario)),
      plant_(plant),
      faults_(faults),
      camera_(camera_config_for(scenario, sim::derive_seed(seed, "vision-camera"))),
      pipeline_(calibration_for(scenario, camera_.config()), pipeline_config_for(scenario)),
      drop_rng_(sim::derive_seed(seed, "vision-drop")),
      period_ns_(from_seconds(1.0 / scenario.camera.rate_hz)) {
  if (!camera_.config().object_markers.empty())
    object_index_ = camera_.config().object_markers.front().object;
}

VisionProducer::~VisionProducer() {
  detach();
}

void VisionProducer::attach(sim::FirmwareInLoop& loop) {
  detach();
  loop_ = &loop;
  previous_ = loop.host_task();
  loop.set_host_task(this);
}

void VisionProducer::detach() {
  if (loop_ && loop_->host_task() == this) loop_->set_host_task(previous_);
  loop_ = nullptr;
  previous_ = nullptr;
}

void VisionProducer::update_clock(const host::link::HostLinkClient& host) {
  const auto& st = host.last_status();
  if (!st || st->time_ns == last_status_time_) return;
  last_status_time_ = st->time_ns;
  offsets_.push_back(st->time_ns - host.last_status_rx_ns());
  while (offsets_.size() > 64) offsets_.pop_front();
  offset_ns_ = *std::max_element(offsets_.begin(), offsets_.end());
}

void VisionProducer::tick(const Tick& tick, host::link::HostLinkClient& host) {
  if (previous_) previous_->tick(tick, host);
  update_clock(host);
  const TimeNs now = tick.now_ns;
  // Deliver measurements whose latency has passed.
  while (!pending_.empty() && pending_.front().due_host_ns <= now) {
    if (host.send(pending_.front().m)) {
      ++stats_.sent;
    } else {
      ++stats_.send_refused;
    }
    pending_.pop_front();
  }
  if (now + 1 < next_capture_ns_) return;
  while (next_capture_ns_ <= now) next_capture_ns_ += period_ns_;
  bool active = always_on_;
  if (const auto& st = host.last_status()) {
    const hal::SequencerPhase p = st->phase;
    active = active || p == hal::SequencerPhase::kPreGrasp || p == hal::SequencerPhase::kApproach ||
             p == hal::SequencerPhase::kServo || p == hal::SequencerPhase::kClose;
  }
  if (!active || (object_index_ < 0 ? !target_.has_value() : !object_from_target_.has_value())) return;
  ++stats_.frames_due;
  if (faults_.drop_probability > 0.0 && drop_rng_.bernoulli(faults_.drop_probability)) {
    ++stats_.frames_dropped;
    return;
  }
  const double t = to_seconds(now);
  const bool occluded = t >= faults_.occlude_from_s && t < faults_.occlude_from_s + faults_.occlude_for_s;
  camera_.set_draw_markers(!occluded);
  if (occluded) ++stats_.frames_occluded;
  auto t0 = std::chrono::steady_clock::now();
  const sim::StereoFrame frame = camera_.render(plant_, t);
  render_ms_.push_back(wall_ms_since(t0));
  t0 = std::chrono::steady_clock::now();
  const host::VisionFrameResult r = pipeline_.process(frame.left, frame.right);
  tracker_ms_.push_back(wall_ms_since(t0));

  const Eigen::Isometry3d truth = scenario_.plant.arm.base_pose.inverse() * plant_.end_effector_pose();
  const Eigen::Isometry3d base_inv = scenario_.plant.arm.base_pose.inverse();
  // Ground-truth target for the statistics: the planned one, or the real object pose * object_from_target.
  const Eigen::Isometry3d target =
      object_index_ >= 0
          ? Eigen::Isometry3d(base_inv * plant_.object_pose(object_index_) * *object_from_target_)
          : host::from_hal_pose(*target_);
  VisionTrackSample s;
  s.t_s = t;
  s.true_error_m = (target.translation() - truth.translation()).norm();
  s.true_error_rad = host::rotation_angle_rad(target.linear(), truth.linear());
  if (r.ok) {
    ++stats_.measurements;
    s.measured = true;
    s.meas_error_m = (r.base_from_hand.translation() - truth.translation()).norm();
    s.meas_error_rad = host::rotation_angle_rad(r.base_from_hand.linear(), truth.linear());
    stats_.position_error_mean_m += s.meas_error_m;
    stats_.angle_error_mean_rad += s.meas_error_rad;
    stats_.position_error_max_m = std::max(stats_.position_error_max_m, s.meas_error_m);
    stats_.angle_error_max_rad = std::max(stats_.angle_error_max_rad, s.meas_error_rad);
    if (r.object_measured) {
      const Eigen::Isometry3d obj_truth = base_inv * plant_.object_pose(object_index_);
      const double ep = (r.base_from_object.translation() - obj_truth.translation()).norm();
      const double ea = host::rotation_angle_rad(r.base_from_object.linear(), obj_truth.linear());
      ++stats_.object_measurements;
      stats_.object_position_error_mean_m += ep;
      stats_.object_angle_error_mean_rad += ea;
      stats_.object_position_error_max_m = std::max(stats_.object_position_error_max_m, ep);
      stats_.object_angle_error_max_rad = std::max(stats_.object_angle_error_max_rad, ea);
    }
    if (!offset_ns_) {
      ++stats_.no_clock;
    } else {
      const auto m = object_index_ >= 0 ? host::to_measurement(r, now + *offset_ns_, *object_from_target_)
                                        : host::to_measurement(r, now + *offset_ns_, *target_);
      pending_.push_back({now + from_seconds(faults_.latency_s), *m});
    }
  }
  track_.push_back(s);
}

VisionProducerStats VisionProducer::stats() const {
  VisionProducerStats s = stats_;
  if (s.measurements > 0) {
    s.position_error_mean_m /= static_cast<double>(s.measurements);
    s.angle_error_mean_rad /= static_cast<double>(s.measurements);
  }
  if (s.object_measurements > 0) {
    s.object_position_error_mean_m /= static_cast<double>(s.object_measurements);
    s.object_angle_error_mean_rad /= static_cast<double>(s.object_measurements);
  }
  s.tracker_ms_median = median(tracker_ms_);
  s.render_ms_median = median(render_ms_);
  s.clock_offset_ns = offset_ns_.value_or(0);
  return s;
}

nlohmann::json VisionProducer::to_json(bool with_track) const {
  const VisionProducerStats s = stats();
  const host::VisionCounters& c = counters();
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  nlohmann::json j;
  j["rate_hz"] = scenario_.camera.rate_hz;
  j["faults"] = faults_.specs;
  j["frames_due"] = s.frames_due;
  j["frames_dropped"] = s.frames_dropped;
  j["frames_occluded"] = s.frames_occluded;
  j["frames_processed"] = c.frames;
  j["measurements"] = c.measurements;
  j["sent"] = s.sent;
  j["no_clock"] = s.no_clock;
  j["send_refused"] = s.send_refused;
  nlohmann::json f;
  for (int i = 1; i < host::kFrameFailureCount; ++i) {
    const auto k = static_cast<host::FrameFailure>(i);
    f[host::to_string(k)] = c.failed(k);
  }
  j["failures"] = f;
  j["latency_s"] = faults_.latency_s;
  j["hand_position_error_mean_mm"] = 1e3 * s.position_error_mean_m;
  j["hand_position_error_max_mm"] = 1e3 * s.position_error_max_m;
  j["hand_angle_error_mean_deg"] = kDeg * s.angle_error_mean_rad;
  j["hand_angle_error_max_deg"] = kDeg * s.angle_error_max_rad;
  if (object_index_ >= 0) {
    j["object_measurements"] = s.object_measurements;
    j["object_position_error_mean_mm"] = 1e3 * s.object_position_error_mean_m;
    j["object_position_error_max_mm"] = 1e3 * s.object_position_error_max_m;
    j["object_angle_error_mean_deg"] = kDeg * s.object_angle_error_mean_rad;
    j["object_angle_error_max_deg"] = kDeg * s.object_angle_error_max_rad;
  }
  j["tracker_ms_median"] = s.tracker_ms_median;
  j["render_ms_median"] = s.render_ms_median;
  j["clock_offset_ns"] = s.clock_offset_ns;
  if (with_track) {
    nlohmann::json t = nlohmann::json::array();
    for (const VisionTrackSample& v : track_) {
      t.push_back({v.t_s, v.true_error_m, v.true_error_rad, v.measured ? v.meas_error_m : -1.0});
    }
    j["track"] = t;  // [t_s, true_error_m, true_error_rad, measured_error_m or -1]
  }
  return j;
}

std::unique_ptr<VisionProducer> attach_vision(sim::HilSession& session, const VisionFaults& faults) {
  const sim::Scenario& s = session.scenario();
  if (!s.camera.present) {
    if (!faults.specs.empty()) {
      throw std::invalid_argument("fault '" + faults.specs.front() + "': scenario " + s.name +
                                  " has no camera block");
    }
    return nullptr;
  }
  auto p = std::make_unique<VisionProducer>(s, session.sim().plant(), faults, session.sim().seed());
  if (s.grasp.present) {
    p->set_target(session.grasp_command().grasp);
    if (p->has_object_markers()) {
      // The plan: grasp pose relative to the object's initial (scenario) pose; fixed for the run.
      if (const auto t = planned_object_from_target(s, session.grasp_command().grasp))
        p->set_object_from_target(*t);
    }
  }
  p->attach(session.loop());
  return p;
}

}  // namespace gk::sim
