// The lockstep vision producer in a HilSession of servo-calib-error (camera block, calibration error):
// VisionMeasurements arrive at the firmware's vision topic stamped on the firmware clock with the hand pose
// of the real flange; vision-drop, vision-latency and vision-occlude act as specified; the same seed gives
// the same run.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "firmware/runtime/config/config_loader.hpp"
#include "host/vision/vision_pipeline.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/scenarios/vision/vision_producer.hpp"

namespace gk::sim {
namespace {

struct Arrival {
  TimeNs at_ns;         // firmware time it was published
  TimeNs capture_ns;    // its capture time (firmware clock)
  double hand_error_m;  // vs the real flange at arrival (the arm is at rest before the grasp)
};

struct VisionRun {
  std::vector<Arrival> arrivals;
  VisionProducerStats stats;
  host::VisionCounters counters;
  std::uint64_t dropped = 0;
};

VisionRun run(std::initializer_list<const char*> specs, double duration_s = 1.0) {
  sim::Scenario scenario = sim::load_scenario("servo-calib-error");
  sim::HilOptions o;
  fw::Params p;
  const std::string path = std::string(GK_SOURCE_DIR) + "/config/firmware/sim-cell.json";
  EXPECT_TRUE(fw::load_params_file(path.c_str(), p).ok);
  o.params = p;
  o.grasp = false;  // the arm stays put: ground truth of the hand is the rest pose
  o.duration_s = duration_s;
  VisionFaults faults;
  for (const char* s : specs) {
    std::string error;
    EXPECT_EQ(parse_vision_fault(s, faults, error), 1) << error;
  }
  sim::HilSession session(scenario, o);
  auto vision = attach_vision(session, faults);
  EXPECT_NE(vision, nullptr);
  vision->set_always_on(true);
  VisionRun r;
  TimeNs last_stamp = -1;
  const auto& topic = session.firmware().topics().vision;
  while (!session.done()) {
    session.step();
    if (topic.published() && topic.stamp_ns() != last_stamp) {
      last_stamp = topic.stamp_ns();
      const Eigen::Isometry3d truth =
          scenario.plant.arm.base_pose.inverse() * session.sim().plant().end_effector_pose();
      const Eigen::Isometry3d m = host::from_hal_pose(topic.latest().hand);
      r.arrivals.push_back(
          {topic.stamp_ns(), topic.latest().capture_time_ns, (m.translation() - truth.translation()).norm()});
    }
  }
  r.stats = vision->stats();
  r.counters = vision->counters();
  return r;
}

TEST(HilVision, MeasurementsReachTheFirmwareOnItsClock) {
  const VisionRun r = run({});
  EXPECT_GE(r.stats.sent, 25u);  // 30 Hz over 1 s, minus the frames before the first status
  EXPECT_EQ(r.counters.measurements, r.counters.frames);
  EXPECT_GE(r.arrivals.size(), r.stats.sent - 1);
  for (const Arrival& a : r.arrivals) {
    const double age_ms = 1e-6 * static_cast<double>(a.at_ns - a.capture_ns);
    EXPECT_GE(age_ms, 0.0);
    EXPECT_LT(age_ms, 20.0);  // transfer + ISO-TP, and the clock offset's transport bias
    EXPECT_LT(a.hand_error_m, 0.004);
  }
  EXPECT_LT(r.stats.position_error_mean_m, 0.002);
  EXPECT_LT(r.stats.angle_error_mean_rad, 1.0 * 3.14159265358979 / 180.0);
}

TEST(HilVision, DropAndLatency) {
  const VisionRun r = run({"vision-drop:0.3", "vision-latency:0.05"});
  EXPECT_GT(r.stats.frames_dropped, 3u);
  EXPECT_LT(r.stats.frames_dropped, r.stats.frames_due / 2);
  EXPECT_EQ(r.counters.frames, r.stats.frames_due - r.stats.frames_dropped);
  ASSERT_FALSE(r.arrivals.empty());
  for (const Arrival& a : r.arrivals) {
    const double age_ms = 1e-6 * static_cast<double>(a.at_ns - a.capture_ns);
    EXPECT_GE(age_ms, 50.0);
    EXPECT_LT(age_ms, 70.0);
  }
  // Same seed, same drops.
  const VisionRun again = run({"vision-drop:0.3", "vision-latency:0.05"});
  EXPECT_EQ(again.stats.frames_dropped, r.stats.frames_dropped);
  EXPECT_EQ(again.arrivals.size(), r.arrivals.size());
}

TEST(HilVision, OcclusionStopsMeasurements) {
  const VisionRun r = run({"vision-occlude@0.5"});
  EXPECT_GT(r.stats.frames_occluded, 10u);
  EXPECT_EQ(r.counters.failed(host::FrameFailure::kMarkerNotFound), r.stats.frames_occluded);
  ASSERT_FALSE(r.arrivals.empty());
  for (const Arrival& a : r.arrivals) EXPECT_LT(a.capture_ns, from_seconds(0.5)) << a.capture_ns;
}

TEST(HilVision, FaultSpecs) {
  VisionFaults f;
  std::string e;
  EXPECT_EQ(parse_vision_fault("drop:arm@1.0:0.1", f, e), 0);
  EXPECT_EQ(parse_vision_fault("vision-drop:1.5", f, e), -1);
  EXPECT_EQ(e, "fault 'vision-drop:1.5': expected vision-drop:P with P in [0, 1]");
  EXPECT_EQ(parse_vision_fault("vision-stale@2.0:0.5", f, e), 1);
  EXPECT_DOUBLE_EQ(f.occlude_from_s, 2.0);
  EXPECT_DOUBLE_EQ(f.occlude_for_s, 0.5);
  EXPECT_EQ(parse_vision_fault("vision-blur:1", f, e), -1);
  EXPECT_EQ(parse_vision_fault("vision-occlude@x", f, e), -1);
}

}  // namespace
}  // namespace gk::sim
