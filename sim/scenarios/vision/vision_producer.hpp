#pragma once
// The vision host agent of lockstep runs (gripkit run, tests/hil): every 1/rate_hz of virtual time it
// renders the scenario's stereo camera from the plant (in process), runs host/vision's VisionPipeline and
// sends a VisionMeasurement over the host link, as `gripkit vision` does in real time.
//
//   VisionProducer vision(session.scenario(), session.sim().plant(), faults, seed);
//   vision.set_target(session.grasp_command().grasp);
//   vision.attach(session.loop());   // runs after the session's host script, every tick
//
// Clock: the capture time is stamped on the firmware clock the way a real host does it: the offset
// firmware - host is the largest (status time - host receive time) over the last 64 StatusReports
// (the one with the least transport delay). Before the first status no measurement is sent.
// Hand = the fitted flange pose in the arm base frame. Target: with object markers in the scenario's camera
// block, the measured object pose (object constellation fit) * object_from_target, where object_from_target
// is fixed once by attach_vision() from the grasp pose and the object's INITIAL scenario pose (the host's
// plan; the live object pose is never read for a measurement); without object markers, set_target() (the
// GraspCommand's grasp pose, flange, base frame). Frames whose pipeline fails (incl. object-not-found:
// no fallback to an older object pose) are counted and never sent.
// Gating: frames are rendered only while the last StatusReport's phase is pre-grasp, approach, servo or
// close (a host tracks the hand while a grasp is under way), unless always_on.
// Faults (VisionFaults): drop each frame with a probability (seeded PRNG), deliver every measurement
// `latency_s` after its capture, occlude the markers from a time (for a duration).
// Ground truth (from the plant, for the statistics only): the measured hand vs the real flange, the
// measured object vs the real object pose.
// Lifetime: destroy the producer (or detach()) before the loop it is attached to.
// Not real-time code (OpenCV, std containers). Not thread-safe. tick() at the controller rate (1 kHz).

#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hal/base/prng.hpp"
#include "host/vision/vision_pipeline.hpp"
#include "sim/devices/stereo_camera.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/session/vision_faults.hpp"

namespace gk::sim {

// The stereo camera of a scenario's camera block, and the exact calibration the host gets for it
// (base_from_left relative to the arm base).
sim::StereoCameraConfig camera_config_for(const sim::Scenario& scenario, std::uint64_t seed);
host::StereoCalibration calibration_for(const sim::Scenario& scenario, const sim::StereoCameraConfig& camera);
// The pipeline for a scenario's camera block: the wrist constellation, plus the object constellation when
// the block has object_markers.
host::VisionPipelineConfig pipeline_config_for(const sim::Scenario& scenario);
// The planned grasp in the grasp object's frame: (base_from_object at the object's INITIAL scenario pose)^-1
// * grasp (flange, base frame). Empty without object_markers, a grasp, or the named object.
std::optional<Eigen::Isometry3d> planned_object_from_target(const sim::Scenario& scenario,
                                                            const hal::Pose& grasp);

struct VisionTrackSample {
  double t_s = 0.0;             // capture, plant time
  double true_error_m = 0.0;    // ground truth: |target - real flange| (position)
  double true_error_rad = 0.0;  // ground truth: rotation angle target vs real flange
  bool measured = false;        // the frame gave a measurement
  double meas_error_m = 0.0;    // measured hand vs real flange (position), when measured
  double meas_error_rad = 0.0;
};

struct VisionProducerStats {
  std::uint64_t frames_due = 0;       // capture instants while gating allowed
  std::uint64_t frames_dropped = 0;   // vision-drop
  std::uint64_t frames_occluded = 0;  // rendered with the markers hidden
  std::uint64_t measurements = 0;     // pipeline ok
  std::uint64_t sent = 0;             // VisionMeasurements queued on the host link
  std::uint64_t no_clock = 0;         // ok but no firmware clock mapping yet
  std::uint64_t send_refused = 0;
  double position_error_mean_m = 0.0, position_error_max_m = 0.0;  // measured vs real flange
  double angle_error_mean_rad = 0.0, angle_error_max_rad = 0.0;
  std::uint64_t object_measurements = 0;                                         // frames with an object pose
  double object_position_error_mean_m = 0.0, object_position_error_max_m = 0.0;  // measured vs real object
  double object_angle_error_mean_rad = 0.0, object_angle_error_max_rad = 0.0;
  double tracker_ms_median = 0.0;  // pipeline wall time per stereo pair
  double render_ms_median = 0.0;
  TimeNs clock_offset_ns = 0;
};

class VisionProducer final : public sim::HostTask {
 public:
  // Throws std::invalid_argument when the scenario has no camera block or the calibration is refused.
  VisionProducer(const sim::Scenario& scenario, const sim::Plant& plant, const VisionFaults& faults,
                 std::uint64_t seed);
  ~VisionProducer() override;

  void set_target(const hal::Pose& target_base) { target_ = target_base; }
  // The grasp pose in the object frame (only used with object markers: target from the object pose).
  void set_object_from_target(const Eigen::Isometry3d& t) { object_from_target_ = t; }
  bool has_object_markers() const { return object_index_ >= 0; }
  void set_always_on(bool on) { always_on_ = on; }
  // Installs this producer after the loop's current host task (which it calls first).
  void attach(sim::FirmwareInLoop& loop);
  void detach();

  void tick(const Tick& tick, host::link::HostLinkClient& host) override;

  VisionProducerStats stats() const;
  const host::VisionCounters& counters() const { return pipeline_.counters(); }
  const std::vector<VisionTrackSample>& track() const { return track_; }
  nlohmann::json to_json(bool with_track = false) const;

 private:
  struct Pending {
    TimeNs due_host_ns;
    hal::VisionMeasurement m;
  };
  void update_clock(const host::link::HostLinkClient& host);

  sim::Scenario scenario_;
  const sim::Plant& plant_;
  VisionFaults faults_;
  sim::StereoCamera camera_;
  host::VisionPipeline pipeline_;
  Xoshiro256 drop_rng_;
  std::optional<hal::Pose> target_;
  int object_index_ = -1;  // plant object carrying the markers, -1: none
  std::optional<Eigen::Isometry3d> object_from_target_;
  bool always_on_ = false;
  TimeNs next_capture_ns_ = 0;
  TimeNs period_ns_ = 0;
  std::deque<Pending> pending_;
  std::deque<TimeNs> offsets_;
  TimeNs last_status_time_ = -1;
  std::optional<TimeNs> offset_ns_;
  sim::FirmwareInLoop* loop_ = nullptr;
  sim::HostTask* previous_ = nullptr;
  VisionProducerStats stats_;
  std::vector<double> tracker_ms_, render_ms_;
  std::vector<VisionTrackSample> track_;
};

// gripkit run's hook: a producer attached to the session when the scenario has a camera block (null
// otherwise), targeting the session's GraspCommand. Throws std::invalid_argument (one line) for vision
// faults on a scenario without a camera, or a refused calibration. Destroy it before the session.
std::unique_ptr<VisionProducer> attach_vision(sim::HilSession& session, const VisionFaults& faults);

}  // namespace gk::sim
