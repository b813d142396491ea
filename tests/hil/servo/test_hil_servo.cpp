// Lockstep HIL of the visual servo on servo-calib-error: the plant's arm has encoder offsets and link-length
// errors the firmware does not know, so the open-loop approach ends off the grasp pose; the servo, fed with
// VisionMeasurements over the host link, refines it before closing. Ground truth (true TCP vs the scenario's
// grasp pose) comes from the plant. Every run is >= 10,000 ticks with the allocation guard in every
// firmware tick.
//
// Vision producers:
//  - TruthVision (here): the plant's true flange pose in the arm base frame plus noise as the hand, the
//    GraspCommand's grasp pose as the target, at 30 Hz, stamped with the capture time (lockstep: the
//    firmware clock is virtual time); optional frame drops, delivery latency and occlusion (no measurement).
//  - sim/scenarios/vision VisionProducer: the rendered stereo pair through host/vision's pipeline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <random>

#include "sim/scenarios/vision/vision_producer.hpp"
#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

struct TruthOptions {
  double noise_m = 3e-4;    // per axis, on the hand position
  double noise_rad = 2e-3;  // per axis, on the hand orientation
  double drop_probability = 0.0;
  double latency_s = 0.0;  // capture -> host link
  std::uint64_t seed = 6;
};

class TruthVision final : public sim::HostTask {
 public:
  TruthVision(sim::HilSession& s, const TruthOptions& o) : s_(s), o_(o), rng_(o.seed) {
    previous_ = s.loop().host_task();
    s.loop().set_host_task(this);
  }
  ~TruthVision() override {
    if (s_.loop().host_task() == this) s_.loop().set_host_task(previous_);
  }
  void occlude(bool on) { occluded_ = on; }

  void tick(const Tick& t, host::link::HostLinkClient& host) override {
    if (previous_) previous_->tick(t, host);
    while (!pending_.empty() && pending_.front().first <= t.now_ns) {
      if (host.send(pending_.front().second)) ++sent_;
      pending_.pop_front();
    }
    const TimeNs due = static_cast<TimeNs>(std::llround(static_cast<double>(frames_) * 1e9 / 30.0));
    if (t.now_ns < due) return;
    ++frames_;
    if (occluded_) return;
    if (uniform_(rng_) < o_.drop_probability) {
      ++dropped_;
      return;
    }
    const Eigen::Isometry3d flange =
        s_.scenario().plant.arm.base_pose.inverse() * s_.sim().plant().end_effector_pose();
    const Eigen::Vector3d p =
        flange.translation() + o_.noise_m * Eigen::Vector3d(n_(rng_), n_(rng_), n_(rng_));
    const Eigen::Vector3d w = o_.noise_rad * Eigen::Vector3d(n_(rng_), n_(rng_), n_(rng_));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Eigen::Vector3d(w.normalized())
                                                                        : Eigen::Vector3d::UnitX()) *
                               Eigen::Quaterniond(flange.rotation()));
    hal::VisionMeasurement m;
    m.capture_time_ns = t.now_ns;
    m.hand.position_m = {p.x(), p.y(), p.z()};
    m.hand.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
    m.target = s_.grasp_command().grasp;
    m.quality = 1.0;
    pending_.emplace_back(t.now_ns + from_seconds(o_.latency_s), m);
  }

  std::uint64_t frames() const { return frames_; }
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t sent() const { return sent_; }

 private:
  sim::HilSession& s_;
  TruthOptions o_;
  sim::HostTask* previous_ = nullptr;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::deque<std::pair<TimeNs, hal::VisionMeasurement>> pending_;
  bool occluded_ = false;
  std::uint64_t frames_ = 0, dropped_ = 0, sent_ = 0;
};

enum class Producer { kNone, kTruth, kCamera };

struct ServoRun {
  ServoRun(bool servo, Producer producer, const TruthOptions& vo = {}, double duration_s = 12.0,
           bool without_object = false, double refine_standoff_m = -1.0) {
    scenario = sim::load_scenario("servo-calib-error");
    if (without_object) {
      scenario.plant.objects.clear();  // the open-loop approach would put the jaws on the box
      scenario.grasp.object.clear();
    }
    sim::HilOptions o;
    o.params = cell_params();
    EXPECT_FALSE(o.params.servo.enabled);  // off in the cell config
    o.params.servo.enabled = servo;
    if (refine_standoff_m >= 0.0) o.params.servo.refine_standoff_m = refine_standoff_m;
    o.duration_s = duration_s;
    o.stop_at_outcome = false;
    o.hooks = &hooks;
    session = std::make_unique<sim::HilSession>(scenario, o);
    if (producer == Producer::kTruth) truth = std::make_unique<TruthVision>(*session, vo);
    if (producer == Producer::kCamera) camera = sim::attach_vision(*session, sim::VisionFaults{});
  }
  ~ServoRun() {
    camera.reset();
    truth.reset();
  }

  const fw::Firmware& fw() { return session->firmware(); }
  fw::SequencerPhase phase() { return fw().topics().sequencer.latest().phase; }
  double t() { return to_seconds(session->sim().now()); }
  bool step_while(fw::SequencerPhase p) {
    while (!session->done() && phase() == p) session->step();
    return !session->done();
  }
  bool step_until(fw::SequencerPhase p) {
    while (!session->done() && phase() != p) session->step();
    return !session->done();
  }
  // Ground truth: the plant's TCP vs the scenario's grasp pose (world).
  double error_m() {
    return (session->sim().plant().tcp_pose().translation() - scenario.grasp.grasp.translation()).norm();
  }
  // The same against the refine standoff (the pose the servo-on approach aims at): the open-loop error there.
  double standoff_error_m() {
    const Eigen::Vector3d g = scenario.grasp.grasp.translation();
    const Eigen::Vector3d dir = (g - scenario.grasp.pre_grasp.translation()).normalized();
    const Eigen::Vector3d standoff =
        g - fw().params().servo.enabled * fw().params().servo.refine_standoff_m * dir;
    return (session->sim().plant().tcp_pose().translation() - standoff).norm();
  }
  double error_rad() {
    const Eigen::Quaterniond a(session->sim().plant().tcp_pose().rotation());
    const Eigen::Quaterniond b(scenario.grasp.grasp.rotation());
    return a.angularDistance(b);
  }
  sim::HilResult finish() {
    while (!session->done()) session->step();
    return session->result();
  }

  sim::Scenario scenario;
  GuardHooks hooks;
  std::unique_ptr<sim::HilSession> session;
  std::unique_ptr<TruthVision> truth;
  std::unique_ptr<sim::VisionProducer> camera;
};

void expect_clean(const ServoRun& run, const sim::HilResult& r) {
  EXPECT_GE(r.ticks, kMinTicks);
  EXPECT_EQ(run.hooks.ticks(), r.ticks);
  EXPECT_EQ(run.hooks.allocations(), 0u) << "heap allocations inside firmware ticks";
}

// Refines from the end of the approach; returns the refine duration (s), with the errors at its end.
struct Refined {
  double open_loop_m = 0, open_loop_rad = 0, error_m = 0, error_rad = 0, duration_s = 0;
  fw::SequencerPhase next = fw::SequencerPhase::kIdle;
};
Refined refine(ServoRun& run) {
  Refined out;
  EXPECT_TRUE(run.step_until(fw::SequencerPhase::kApproach));
  EXPECT_TRUE(run.step_while(fw::SequencerPhase::kApproach));
  EXPECT_EQ(run.phase(), fw::SequencerPhase::kServo);
  out.open_loop_m = run.standoff_error_m();
  out.open_loop_rad = run.error_rad();
  const double t0 = run.t();
  run.step_while(fw::SequencerPhase::kServo);
  out.duration_s = run.t() - t0;
  out.error_m = run.error_m();
  out.error_rad = run.error_rad();
  out.next = run.phase();
  return out;
}

// Servo off, box removed (with it, the uncorrected approach puts a jaw on the box: a collision stop): the
// approach runs to the grasp pose as the firmware's nominal kinematics see it.
TEST(HilServo, OpenLoopApproachEndsMoreThan10mmOffTheGraspPose) {
  ServoRun run(false, Producer::kNone, {}, 12.0, true);
  ASSERT_TRUE(run.step_until(fw::SequencerPhase::kApproach));
  ASSERT_TRUE(run.step_while(fw::SequencerPhase::kApproach));
  EXPECT_EQ(run.phase(), fw::SequencerPhase::kClose);  // no refine with the servo off
  const double e = run.error_m();
  std::printf("open loop: %.2f mm, %.2f deg at the end of the approach\n", e * 1e3,
              run.error_rad() * 180 / M_PI);
  EXPECT_GT(e, 0.010);
  const sim::HilResult r = run.finish();
  expect_clean(run, r);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kEmpty) << r.reason_name;  // nothing to close on
  for (const auto& p : r.phases) EXPECT_NE(p.phase, hal::SequencerPhase::kServo);
}

struct ServoCase {
  const char* name;
  double drop;
  double latency_s;
};
void PrintTo(const ServoCase& c, std::ostream* os) {
  *os << c.name;
}

class HilServoConverges : public ::testing::TestWithParam<ServoCase> {};

TEST_P(HilServoConverges, ToWithin3mmAnd2degIn3sThenPicks) {
  TruthOptions vo;
  vo.drop_probability = GetParam().drop;
  vo.latency_s = GetParam().latency_s;
  ServoRun run(true, Producer::kTruth, vo);
  const Refined f = refine(run);
  std::printf(
      "%s: open loop %.2f mm %.2f deg -> servo %.2f mm %.2f deg in %.2f s (frames %llu, dropped %llu)\n",
      GetParam().name, f.open_loop_m * 1e3, f.open_loop_rad * 180 / M_PI, f.error_m * 1e3,
      f.error_rad * 180 / M_PI, f.duration_s, static_cast<unsigned long long>(run.truth->frames()),
      static_cast<unsigned long long>(run.truth->dropped()));
  EXPECT_GT(f.open_loop_m, 0.010);
  EXPECT_EQ(f.next, fw::SequencerPhase::kClose);
  EXPECT_LE(f.duration_s, 3.0);
  EXPECT_LE(f.error_m, 0.003);
  EXPECT_LE(f.error_rad, 2.0 * M_PI / 180.0);
  if (GetParam().drop > 0) {
    EXPECT_GT(run.truth->dropped(), 0u);
  }
  const sim::HilResult r = run.finish();
  expect_clean(run, r);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kStable) << r.reason_name;
  std::vector<hal::SequencerPhase> seen;
  for (const auto& p : r.phases) {
    if (p.phase != hal::SequencerPhase::kIdle && (seen.empty() || seen.back() != p.phase))
      seen.push_back(p.phase);
  }
  ASSERT_GE(seen.size(), 4u);
  EXPECT_EQ(seen[1], hal::SequencerPhase::kApproach);
  EXPECT_EQ(seen[2], hal::SequencerPhase::kServo);
  EXPECT_EQ(seen[3], hal::SequencerPhase::kClose);
}

INSTANTIATE_TEST_SUITE_P(Vision, HilServoConverges,
                         ::testing::Values(ServoCase{"clean", 0.0, 0.0},
                                           ServoCase{"drops10_latency50ms", 0.10, 0.050}),
                         [](const auto& p) { return std::string(p.param.name); });

// servo.refine_standoff_m reaches the sequencer: an 80 mm standoff stops the approach 80 mm short (within the
// open-loop error), stage 1 aims there, and the grasp still converges and picks.
TEST(HilServo, RefineStandoffIsAParameter) {
  ServoRun run(true, Producer::kTruth, {}, 12.0, false, 0.08);
  ASSERT_TRUE(run.step_until(fw::SequencerPhase::kServo));
  const fw::SequencerOutput& s = run.fw().topics().sequencer.latest();
  EXPECT_EQ(s.refine.stage, 1);
  EXPECT_NEAR(s.refine.target_offset_m.norm(), 0.08, 1e-9);
  const double short_m =
      (run.session->sim().plant().tcp_pose().translation() - run.scenario.grasp.grasp.translation()).norm();
  EXPECT_GT(short_m, 0.08 - 0.016);
  EXPECT_LT(short_m, 0.08 + 0.016);
  EXPECT_LT(run.standoff_error_m(), 0.016);
  run.step_while(fw::SequencerPhase::kServo);
  EXPECT_EQ(run.phase(), fw::SequencerPhase::kClose);
  EXPECT_LE(run.error_m(), 0.003);
  const sim::HilResult r = run.finish();
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kStable) << r.reason_name;
}

// The real vision pipeline: the plant rendered by the stereo head, markers tracked by host/vision.
TEST(HilServo, RealVisionPipelineConvergesToo) {
  ServoRun run(true, Producer::kCamera);
  ASSERT_NE(run.camera, nullptr);
  const Refined f = refine(run);
  const sim::VisionProducerStats st = run.camera->stats();
  std::printf(
      "camera: open loop %.2f mm %.2f deg -> servo %.2f mm %.2f deg in %.2f s (measurements %llu, tracker "
      "%.1f ms)\n",
      f.open_loop_m * 1e3, f.open_loop_rad * 180 / M_PI, f.error_m * 1e3, f.error_rad * 180 / M_PI,
      f.duration_s, static_cast<unsigned long long>(st.measurements), st.tracker_ms_median);
  EXPECT_GT(f.open_loop_m, 0.010);
  EXPECT_EQ(f.next, fw::SequencerPhase::kClose);
  EXPECT_LE(f.duration_s, 3.0);
  EXPECT_LE(f.error_m, 0.003);
  EXPECT_LE(f.error_rad, 2.0 * M_PI / 180.0);
  EXPECT_GT(st.measurements, 30u);
  const sim::HilResult r = run.finish();
  expect_clean(run, r);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kStable) << r.reason_name;
}

TEST(HilServo, OccludedMarkerHoldsStillThenFaultsAsVisionLost) {
  ServoRun run(true, Producer::kTruth);
  ASSERT_TRUE(run.step_until(fw::SequencerPhase::kApproach));
  ASSERT_TRUE(run.step_while(fw::SequencerPhase::kApproach));
  ASSERT_EQ(run.phase(), fw::SequencerPhase::kServo);
  const double t_refine = run.t();
  while (run.t() < t_refine + 0.3) run.session->step();  // servoing
  ASSERT_EQ(run.phase(), fw::SequencerPhase::kServo);
  run.truth->occlude(true);
  const double t_occ = run.t();
  // hold_age_s (0.2 s) after the last capture the servo holds; give the arm 0.1 s to come to rest.
  while (run.t() < t_occ + 0.3) run.session->step();
  ASSERT_EQ(run.phase(), fw::SequencerPhase::kServo);
  EXPECT_EQ(run.fw().topics().servo.latest().state, fw::ServoState::kHolding);
  const fw::JointVec held = run.fw().topics().trajectory.latest().q_target;
  double moved = 0.0, speed = 0.0;
  while (run.phase() == fw::SequencerPhase::kServo && run.t() < t_occ + 3.0) {
    moved = std::max(moved, (run.fw().topics().trajectory.latest().q_target - held).norm());
    double s = 0;
    for (int j = 0; j < 6; ++j) s += std::fabs(run.session->sim().plant().joint_velocity(j));
    speed = std::max(speed, s);
    run.session->step();
  }
  const double t_fault = run.t() - t_occ;
  std::printf("occluded: held (target moved %.3g rad, plant speed <= %.3g rad/s), fault after %.2f s\n",
              moved, speed, t_fault);
  EXPECT_EQ(moved, 0.0);  // no motion on stale data
  EXPECT_LT(speed, 0.01);
  EXPECT_NEAR(t_fault, 1.0, 0.1);  // servo.vision_timeout_s after the last capture
  EXPECT_EQ(run.phase(), fw::SequencerPhase::kDone);
  const sim::HilResult r = run.finish();
  expect_clean(run, r);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.outcome, hal::GraspOutcome::kFault);
  EXPECT_EQ(r.reason, hal::GraspReason::kVisionLost) << r.reason_name;
  EXPECT_EQ(r.reason_name, "vision-lost");
}

}  // namespace
}  // namespace gk::hiltest
