#pragma once
// gripkit-sim's camera: renders the scenario's stereo head at its rate and streams the frames on a Unix
// socket (camera_stream.hpp) to gripkit vision. The simulation thread only takes a snapshot of the scene
// when a frame is due (vertex transforms, cheap) and stamps it with CLOCK_MONOTONIC; a worker thread renders
// and sends it, so rendering never stalls the paced plant. At most one snapshot waits: a newer one replaces
// it (counted as dropped).
// Not real-time code. step() from the simulation thread only.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "host/vision/camera_stream.hpp"
#include "sim/devices/stereo_camera.hpp"
#include "sim/lockstep/scenario.hpp"

namespace gk::sim {

class SimCameraStreamer {
 public:
  // Throws std::invalid_argument when the scenario has no camera block.
  SimCameraStreamer(const sim::Scenario& scenario, std::uint64_t seed);
  ~SimCameraStreamer();
  SimCameraStreamer(const SimCameraStreamer&) = delete;
  SimCameraStreamer& operator=(const SimCameraStreamer&) = delete;

  // Listens at `path` and starts the worker. False with `error`.
  bool start(const std::string& path, std::string* error);
  // Every simulation tick: snapshots the plant when a frame is due at `now_ns` (plant time).
  void step(const sim::Plant& plant, TimeNs now_ns);

  std::uint64_t captured() const { return captured_; }
  std::uint64_t sent() const;
  std::uint64_t dropped() const;

 private:
  struct Job {
    sim::CameraScene scene;
    std::int64_t capture_mono_ns = 0;
    TimeNs plant_ns = 0;
  };
  void run();

  sim::StereoCamera camera_;
  host::CameraStreamServer server_;
  TimeNs period_ns_;
  TimeNs next_ns_ = 0;
  std::uint64_t captured_ = 0;
  std::uint64_t replaced_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Job> job_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace gk::sim
