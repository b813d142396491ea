#include "sim/scenarios/vision/sim_camera_streamer.hpp"

#include <stdexcept>

#include "sim/scenarios/vision/vision_producer.hpp"

namespace gk::sim {
namespace {
const sim::Scenario& with_camera(const sim::Scenario& s) {
  if (!s.camera.present) throw std::invalid_argument("scenario " + s.name + " has no camera block");
  return s;
}
}  // namespace

SimCameraStreamer::SimCameraStreamer(const sim::Scenario& scenario, std::uint64_t seed)
    : camera_(camera_config_for(with_camera(scenario), sim::derive_seed(seed, "vision-camera"))),
      period_ns_(from_seconds(1.0 / scenario.camera.rate_hz)) {}

SimCameraStreamer::~SimCameraStreamer() {
  {
    std::lock_guard<std::mutex> l(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

bool SimCameraStreamer::start(const std::string& path, std::string* error) {
  if (!server_.listen(path, error)) return false;
  worker_ = std::thread([this] { run(); });
  return true;
}

void SimCameraStreamer::step(const sim::Plant& plant, TimeNs now_ns) {
  if (now_ns < next_ns_) return;
  while (next_ns_ <= now_ns) next_ns_ += period_ns_;
  Job j{camera_.snapshot(plant), host::monotonic_ns(), now_ns};
  ++captured_;
  {
    std::lock_guard<std::mutex> l(mutex_);
    if (job_) ++replaced_;
    job_ = std::move(j);
  }
  cv_.notify_one();
}

std::uint64_t SimCameraStreamer::sent() const {
  std::lock_guard<std::mutex> l(mutex_);
  return server_.sent();
}

std::uint64_t SimCameraStreamer::dropped() const {
  std::lock_guard<std::mutex> l(mutex_);
  return server_.dropped() + replaced_;
}

void SimCameraStreamer::run() {
  for (;;) {
    Job j;
    {
      std::unique_lock<std::mutex> l(mutex_);
      cv_.wait(l, [this] { return stop_ || job_.has_value(); });
      if (stop_) return;
      j = std::move(*job_);
      job_.reset();
    }
    const sim::StereoFrame f = camera_.render(j.scene, to_seconds(j.plant_ns));
    host::StreamFrame out;
    out.index = f.index;
    out.capture_mono_ns = j.capture_mono_ns;
    out.plant_time_ns = j.plant_ns;
    out.left = f.left;
    out.right = f.right;
    std::lock_guard<std::mutex> l(mutex_);  // server counters are read by sent()/dropped()
    server_.send(out);
  }
}

}  // namespace gk::sim
