// host/vision pipeline: hand pose (flange) from the rendered marker constellation against the plant's ground
// truth, over several arm poses and head-like camera placements (mm / deg figures printed); per-frame
// failure reasons (missing, corrupt, occluded, inconsistent) counted and never producing a measurement;
// calibration refused with the field named; the rigid fit itself. Object pose from the object-marker
// constellation (orange, magenta, violet on the zwieback box) against the plant's object pose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/imgproc.hpp>

#include "host/vision/hand_pose.hpp"
#include "host/vision/stereo_triangulation.hpp"
#include "host/vision/vision_pipeline.hpp"
#include "sim/devices/stereo_camera.hpp"
#include "sim/plant/objects.hpp"
#include "sim/plant/plant.hpp"

namespace gk::host {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

PinholeIntrinsics to_host(const sim::CameraIntrinsics& k) {
  PinholeIntrinsics h;
  h.width = k.width;
  h.height = k.height;
  h.fx = k.fx;
  h.fy = k.fy;
  h.cx = k.cx;
  h.cy = k.cy;
  return h;
}

StereoCalibration to_host(const sim::StereoCameraConfig& c, const Eigen::Isometry3d& world_from_base) {
  StereoCalibration h;
  h.left = to_host(c.left);
  h.right = to_host(c.right);
  h.right_from_left.rotation = c.right_from_left.linear();
  h.right_from_left.translation_m = c.right_from_left.translation();
  const Eigen::Isometry3d base_from_left = world_from_base.inverse() * c.world_from_left;
  h.base_from_left.rotation = base_from_left.linear();
  h.base_from_left.translation_m = base_from_left.translation();
  return h;
}

sim::PlantConfig plant_config(const std::array<double, 6>& q) {
  sim::PlantConfig c;
  c.arm.initial_q = q;
  c.arm.base_pose = Eigen::Isometry3d(Eigen::Translation3d(0.02, -0.01, 0.0));
  sim::ObjectConfig box;
  box.name = "box";
  sim::ShapeConfig part;
  part.kind = sim::ShapeKind::kBox;
  part.size = Eigen::Vector3d(0.06, 0.08, 0.10);
  box.parts = {part};
  box.pose = Eigen::Isometry3d(Eigen::Translation3d(0.45, 0.15, 0.05));
  c.objects.push_back(box);
  return c;
}

TEST(VisionConstellation, MatchesTheSimulatedCamera) {
  const Constellation c = default_constellation();
  const auto sim_markers = sim::default_flange_markers();
  ASSERT_EQ(c.markers.size(), sim_markers.size() + 1);
  EXPECT_LT((c.markers[0].offset_m - sim::WristMarkerConfig{}.offset_in_flange).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(c.markers[0].radius_m, sim::WristMarkerConfig{}.radius_m);
  for (std::size_t i = 0; i < sim_markers.size(); ++i) {
    EXPECT_LT((c.markers[i + 1].offset_m - sim_markers[i].offset_in_flange).norm(), 1e-12) << i;
    EXPECT_DOUBLE_EQ(c.markers[i + 1].radius_m, sim_markers[i].radius_m);
    // Each simulated colour is inside its detector's hue range and no other's.
    cv::Mat px(1, 1, CV_8UC3, sim_markers[i].colour), hsv;
    for (std::size_t j = 0; j < c.markers.size(); ++j) {
      const bool in =
          colour_mask(px, MarkerDetectorConfig{c.markers[j].detector.hue_min, c.markers[j].detector.hue_max,
                                               c.markers[j].detector.dominant_channels, 100, 60, 0})
              .at<std::uint8_t>(0, 0) != 0;
      EXPECT_EQ(in, j == i + 1) << "colour " << i + 1 << " vs detector " << j;
    }
  }
}

TEST(VisionRigidFit, RecoversAKnownTransformAndRejectsCollinear) {
  const Constellation c = default_constellation();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.3, -0.1, 0.9);
  std::vector<Eigen::Vector3d> model, measured;
  for (const auto& m : c.markers) {
    model.push_back(m.offset_m);
    measured.push_back(t * m.offset_m);
  }
  const RigidFit f = fit_rigid(model, measured);
  ASSERT_TRUE(f.valid);
  EXPECT_LT((f.measured_from_model.translation() - t.translation()).norm(), 1e-12);
  EXPECT_LT(rotation_angle_rad(f.measured_from_model.linear(), t.linear()), 1e-9);
  EXPECT_LT(f.rms_m, 1e-12);
  // A reflection of the data is not a rotation: the fit stays proper (det +1) and leaves a residual.
  std::vector<Eigen::Vector3d> mirrored = measured;
  for (auto& p : mirrored) p.x() = -p.x();
  const RigidFit g = fit_rigid(model, mirrored);
  ASSERT_TRUE(g.valid);
  EXPECT_NEAR(g.measured_from_model.linear().determinant(), 1.0, 1e-9);
  EXPECT_GT(g.rms_m, 0.01);
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}};
  EXPECT_FALSE(fit_rigid(line, line).valid);
  EXPECT_FALSE(fit_rigid(model, std::vector<Eigen::Vector3d>(model.begin(), model.begin() + 2)).valid);
}

struct View {
  std::array<double, 6> q;
  Eigen::Vector3d eye;  // world
};

TEST(VisionPipeline, HandPoseMatchesPlantGroundTruth) {
  const double pi = 3.14159265358979323846;
  const View views[] = {
      {{0.0, -pi / 2, pi / 2, -pi / 2, -pi / 2, 0.0}, {-0.3, -0.5, 0.9}},
      {{pi, -pi / 2, pi / 2, -pi / 2, -pi / 2, 0.0}, {0.0, -0.6, 0.8}},
      {{pi - 0.3, -1.2, 1.8, -2.1, -pi / 2, 0.4}, {0.0, -0.6, 0.8}},
      {{0.4, -1.9, 1.4, -1.2, -1.3, -0.5}, {-0.4, 0.3, 0.9}},
      {{-0.5, -1.4, 1.7, -1.8, -1.7, 0.9}, {0.5, -0.6, 0.9}},
  };
  double pos_sum = 0.0, pos_worst = 0.0, ang_sum = 0.0, ang_worst = 0.0;
  int n = 0;
  for (const View& v : views) {
    sim::Plant plant(plant_config(v.q));
    const Eigen::Isometry3d flange = plant.end_effector_pose();
    sim::StereoCameraConfig cfg;
    cfg.world_from_left = sim::look_at(v.eye, flange.translation());
    cfg.seed = static_cast<std::uint64_t>(n + 11);
    sim::StereoCamera cam(cfg);
    VisionPipeline pipe(to_host(cfg, plant.config().arm.base_pose));
    const Eigen::Isometry3d truth = plant.config().arm.base_pose.inverse() * flange;
    const double dist = (cfg.world_from_left.inverse() * flange.translation()).norm();
    for (int k = 0; k < 4; ++k) {
      const sim::StereoFrame f = cam.render(plant, 0.0);
      const VisionFrameResult r = pipe.process(f.left, f.right);
      ASSERT_TRUE(r.ok) << "view " << n << " frame " << k << ": " << r.detail;
      const double ep = (r.base_from_hand.translation() - truth.translation()).norm();
      const double ea = rotation_angle_rad(r.base_from_hand.linear(), truth.linear());
      EXPECT_LT(ep, 0.004) << "view " << n << " at " << dist << " m";
      EXPECT_LT(ea * kDeg, 1.5) << "view " << n << " at " << dist << " m";
      EXPECT_GT(r.quality, 0.3);
      EXPECT_GE(r.markers_used, 3);
      pos_sum += ep;
      ang_sum += ea;
      pos_worst = std::max(pos_worst, ep);
      ang_worst = std::max(ang_worst, ea);
      const auto m = to_measurement(r, 1234, hal::Pose{});
      ASSERT_TRUE(m.has_value());
      EXPECT_EQ(m->capture_time_ns, 1234);
      EXPECT_LT((from_hal_pose(m->hand).translation() - r.base_from_hand.translation()).norm(), 1e-12);
    }
    EXPECT_EQ(pipe.counters().measurements, 4u);
    ++n;
  }
  const int frames = 4 * n;
  std::printf(
      "constellation hand pose, %d frames, 5 arm poses, head-like views: position mean %.2f mm worst %.2f "
      "mm, "
      "orientation mean %.2f deg worst %.2f deg\n",
      frames, 1e3 * pos_sum / frames, 1e3 * pos_worst, kDeg * ang_sum / frames, kDeg * ang_worst);
  EXPECT_LT(kDeg * ang_sum / frames, 0.3);
  EXPECT_LT(1e3 * pos_sum / frames, 0.5);
}

class PipelineFailures : public ::testing::Test {
 protected:
  PipelineFailures()
      : plant_(plant_config({3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0})) {
    cfg_.world_from_left =
        sim::look_at(Eigen::Vector3d(0.0, -0.6, 0.8), plant_.end_effector_pose().translation());
    calib_ = to_host(cfg_, plant_.config().arm.base_pose);
  }
  sim::Plant plant_;
  sim::StereoCameraConfig cfg_;
  StereoCalibration calib_;
};

TEST_F(PipelineFailures, EachReasonIsCountedAndGivesNoMeasurement) {
  sim::StereoCamera cam(cfg_);
  VisionPipeline pipe(calib_);
  const sim::StereoFrame f = cam.render(plant_, 0.0);
  ASSERT_TRUE(pipe.process(f.left, f.right).ok);

  VisionFrameResult r = pipe.process(cv::Mat(), f.right);
  EXPECT_EQ(r.failure, FrameFailure::kMissingImage);
  EXPECT_FALSE(to_measurement(r, 0, hal::Pose{}).has_value());
  r = pipe.process(f.left, cv::Mat());
  EXPECT_EQ(r.failure, FrameFailure::kMissingImage);
  EXPECT_EQ(r.detail, "right image missing");

  cv::Mat half;
  cv::resize(f.left, half, cv::Size(320, 240));
  r = pipe.process(half, f.right);
  EXPECT_EQ(r.failure, FrameFailure::kCorruptImage);
  EXPECT_EQ(r.detail, "left image 320x240 does not match the calibration 640x480");
  cv::Mat grey;
  cv::cvtColor(f.right, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(pipe.process(f.left, grey).failure, FrameFailure::kCorruptImage);

  // Occluded wrist: no marker drawn.
  sim::StereoCamera occluded(cfg_);
  occluded.set_draw_markers(false);
  const sim::StereoFrame o = occluded.render(plant_, 0.0);
  r = pipe.process(o.left, o.right);
  EXPECT_EQ(r.failure, FrameFailure::kMarkerNotFound);
  EXPECT_FALSE(to_measurement(r, 0, hal::Pose{}).has_value());

  // Half the constellation hidden in one image (painted over): 2 of 4 seen in both.
  cv::Mat painted = f.right.clone();
  const auto good = pipe.process(f.left, f.right);
  for (const MarkerObservation& m : good.markers) {
    if (m.name == "green" || m.name == "blue") {
      cv::circle(painted, cv::Point(static_cast<int>(m.right_px.x), static_cast<int>(m.right_px.y)),
                 static_cast<int>(m.right_radius_px + 4), cv::Scalar(70, 70, 75), cv::FILLED);
    }
  }
  r = pipe.process(f.left, painted);
  EXPECT_EQ(r.failure, FrameFailure::kMarkerNotFound) << r.detail;
  EXPECT_EQ(r.detail, "2 of 4 markers seen in both images (need 3)");

  // A right image shifted by 30 px vertically: every pair is off the epipolar line.
  cv::Mat shifted = cv::Mat(f.right.size(), f.right.type(), cv::Scalar(70, 70, 75));
  f.right(cv::Rect(0, 0, 640, 450)).copyTo(shifted(cv::Rect(0, 30, 640, 450)));
  r = pipe.process(f.left, shifted);
  EXPECT_EQ(r.failure, FrameFailure::kImplausibleTriangulation) << r.detail;

  // Swapped images (right as left): negative disparity puts the points behind the cameras.
  r = pipe.process(f.right, f.left);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, FrameFailure::kImplausibleTriangulation) << r.detail;

  const VisionCounters& c = pipe.counters();
  EXPECT_EQ(c.frames, 10u);
  EXPECT_EQ(c.measurements, 2u);
  EXPECT_EQ(c.failed(FrameFailure::kMissingImage), 2u);
  EXPECT_EQ(c.failed(FrameFailure::kCorruptImage), 2u);
  EXPECT_EQ(c.failed(FrameFailure::kMarkerNotFound), 2u);
  EXPECT_EQ(c.failed(FrameFailure::kImplausibleTriangulation), 2u);
}

TEST_F(PipelineFailures, ADecoyBlobOfAMarkerColourIsNotUsed) {
  sim::StereoCamera cam(cfg_);
  VisionPipeline pipe(calib_);
  const sim::StereoFrame f = cam.render(plant_, 0.0);
  const VisionFrameResult good = pipe.process(f.left, f.right);
  ASSERT_TRUE(good.ok);
  // A larger green disc elsewhere in both images (at the same row: epipolar-consistent, wrong depth).
  cv::Mat l = f.left.clone(), r = f.right.clone();
  cv::circle(l, cv::Point(80, 400), 14, cv::Scalar(40, 190, 40), cv::FILLED);
  cv::circle(r, cv::Point(40, 400), 14, cv::Scalar(40, 190, 40), cv::FILLED);
  const VisionFrameResult d = pipe.process(l, r);
  ASSERT_TRUE(d.ok) << d.detail;
  EXPECT_LT((d.base_from_hand.translation() - good.base_from_hand.translation()).norm(), 0.002);
}

const char* r_name(std::size_t i) {
  return i == 0 ? "orange" : i == 1 ? "magenta" : "violet";
}

// The servo-calib-error scene: its arm start, its camera, the zwieback box and its object markers.
const std::vector<Eigen::Vector3d> kBoxMarkers = {
    {-0.06, 0.085, 0.03}, {-0.06, 0.0, 0.135}, {-0.135, 0.0, 0.03}};

sim::PlantConfig box_scene(const Eigen::Isometry3d& box_pose) {
  sim::PlantConfig c;
  c.arm.initial_q = {3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0};
  c.objects.push_back(sim::make_builtin_object(sim::BuiltinObject::kZwiebackBox, box_pose, "box"));
  return c;
}

sim::StereoCameraConfig box_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                   std::uint64_t seed) {
  sim::StereoCameraConfig cfg;
  cfg.world_from_left = sim::look_at(eye, target);
  cfg.seed = seed;
  const auto colours = sim::object_marker_colours();
  for (std::size_t i = 0; i < kBoxMarkers.size(); ++i)
    cfg.object_markers.push_back({0, kBoxMarkers[i], 0.016, colours[i]});
  return cfg;
}

TEST(VisionObjectConstellation, ColoursAreSeparatedFromEveryOtherDetector) {
  const Constellation obj = object_constellation(kBoxMarkers);
  ASSERT_EQ(obj.markers.size(), 3u);
  EXPECT_TRUE(object_constellation(std::vector<Eigen::Vector3d>(4, Eigen::Vector3d::Zero())).markers.empty());
  std::vector<MarkerDetectorConfig> all;
  for (const auto& m : default_constellation().markers) all.push_back(m.detector);
  for (const auto& m : obj.markers) all.push_back(m.detector);
  std::vector<cv::Scalar> colours;
  for (const auto& m : sim::default_flange_markers()) colours.push_back(m.colour);
  colours.insert(colours.begin(), sim::StereoCameraConfig{}.marker_colour);
  for (const auto& c : sim::object_marker_colours()) colours.push_back(c);
  colours.push_back(sim::StereoCameraConfig{}.object_colour);  // the object itself: no detector's
  for (std::size_t i = 0; i < colours.size(); ++i) {
    // Shaded from 0.75 to 1.0 of the colour (marker_ambient).
    for (double shade : {0.75, 1.0}) {
      cv::Mat px(1, 1, CV_8UC3, colours[i] * shade);
      for (std::size_t j = 0; j < all.size(); ++j) {
        const bool in = colour_mask(px, MarkerDetectorConfig{all[j].hue_min, all[j].hue_max,
                                                             all[j].dominant_channels, 100, 60, 0})
                            .at<std::uint8_t>(0, 0) != 0;
        EXPECT_EQ(in, j == i) << "colour " << i << " shade " << shade << " vs detector " << j;
      }
    }
  }
}

TEST(VisionPipeline, ObjectPoseMatchesPlantGroundTruth) {
  // Box poses around the servo-calib-error one (0.487, 0.109, yaw 90 deg), camera as in that scenario.
  struct BoxPose {
    double x, y, yaw;
  };
  const BoxPose poses[] = {
      {0.487, 0.109, 1.5708}, {0.45, 0.15, 1.3}, {0.52, 0.07, 1.85}, {0.47, 0.05, 1.6}, {0.50, 0.16, 1.45}};
  const Eigen::Vector3d eye(0.0, -0.7, 0.95), target(0.46, 0.1, 0.28);
  Eigen::Isometry3d object_from_grasp = Eigen::Isometry3d::Identity();  // a grasp 7.5 cm up, flange down
  object_from_grasp.linear() = Eigen::AngleAxisd(3.14159265, Eigen::Vector3d::UnitX()).toRotationMatrix();
  object_from_grasp.translation() = Eigen::Vector3d(0.0, 0.0, 0.2);
  double pos_sum = 0.0, pos_worst = 0.0, ang_sum = 0.0, ang_worst = 0.0, tgt_worst = 0.0;
  int n = 0;
  for (const BoxPose& b : poses) {
    const Eigen::Isometry3d pose =
        Eigen::Translation3d(b.x, b.y, 0.0) * Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ());
    sim::Plant plant(box_scene(pose));
    const sim::StereoCameraConfig cfg = box_camera(eye, target, static_cast<std::uint64_t>(n + 31));
    sim::StereoCamera cam(cfg);
    VisionPipelineConfig pc;
    pc.object = object_constellation(kBoxMarkers, 0.016);
    VisionPipeline pipe(to_host(cfg, plant.config().arm.base_pose), pc);
    const Eigen::Isometry3d truth = plant.config().arm.base_pose.inverse() * plant.object_pose(0);
    for (int k = 0; k < 4; ++k, ++n) {
      const sim::StereoFrame f = cam.render(plant, 0.0);
      const VisionFrameResult r = pipe.process(f.left, f.right);
      ASSERT_TRUE(r.ok) << "pose " << n / 4 << " frame " << k << ": " << r.detail;
      ASSERT_TRUE(r.object_measured);
      EXPECT_EQ(r.object_markers_used, 3);
      EXPECT_GT(r.object_quality, 0.3);
      EXPECT_DOUBLE_EQ(r.quality, std::min(r.hand_quality, r.object_quality));
      const double ep = (r.base_from_object.translation() - truth.translation()).norm();
      const double ea = rotation_angle_rad(r.base_from_object.linear(), truth.linear());
      EXPECT_LT(ep, 0.004) << "pose " << n / 4;
      EXPECT_LT(ea * kDeg, 2.0) << "pose " << n / 4;
      pos_sum += ep;
      ang_sum += ea;
      pos_worst = std::max(pos_worst, ep);
      ang_worst = std::max(ang_worst, ea);
      // The measurement's target is the measured object pose times the planned object->grasp transform.
      const auto m = to_measurement(r, 99, object_from_grasp);
      ASSERT_TRUE(m.has_value());
      const Eigen::Isometry3d t_true = truth * object_from_grasp;
      const double et = (from_hal_pose(m->target).translation() - t_true.translation()).norm();
      tgt_worst = std::max(tgt_worst, et);
      EXPECT_LT(et, 0.008);
      EXPECT_LT((from_hal_pose(m->hand).translation() - r.base_from_hand.translation()).norm(), 1e-12);
    }
  }
  std::printf(
      "object-marker pose, %d frames, 5 box poses: position mean %.2f mm worst %.2f mm, orientation mean "
      "%.2f deg worst %.2f deg; target (20 cm above the object origin) worst %.2f mm\n",
      n, 1e3 * pos_sum / n, 1e3 * pos_worst, kDeg * ang_sum / n, kDeg * ang_worst, 1e3 * tgt_worst);
  EXPECT_LT(kDeg * ang_sum / n, 0.45);
  EXPECT_LT(1e3 * tgt_worst, 2.0);
}

// Per object marker in the servo-calib-error scene (the violet ball in front of the box's end, the orange
// beside its long side, the magenta above it): the detected silhouette centre against the projected true
// centre in each image, and the triangulated centre against the true one, averaged over noisy frames. The
// pipeline removes the steady biases that would otherwise shift the object pose (shading-weighted
// centroids, the box's colour blurred into the edge, faceted balls, a sphere's perspective offset).
TEST(VisionPipeline, ObjectMarkerCentresAreUnbiased) {
  sim::Plant plant(box_scene(Eigen::Translation3d(0.487, 0.109, 0.0) *
                             Eigen::AngleAxisd(1.5708, Eigen::Vector3d::UnitZ())));
  const sim::StereoCameraConfig cfg = box_camera({0.0, -0.7, 0.95}, {0.46, 0.1, 0.28}, 17);
  sim::StereoCamera cam(cfg);
  VisionPipelineConfig pc;
  pc.object = object_constellation(kBoxMarkers, 0.016);
  const StereoCalibration calib = to_host(cfg, plant.config().arm.base_pose);
  VisionPipeline pipe(calib, pc);
  const Eigen::Isometry3d left_from_world = cfg.world_from_left.inverse();
  constexpr int kFrames = 12;
  std::array<Eigen::Vector3d, 3> err3;
  std::array<Eigen::Vector4d, 3> err_px;
  for (auto& e : err3) e.setZero();  // Eigen does not zero on {}
  for (auto& e : err_px) e.setZero();
  double ang = 0.0;
  for (int k = 0; k < kFrames; ++k) {
    const sim::StereoFrame f = cam.render(plant, 0.0);
    const VisionFrameResult r = pipe.process(f.left, f.right);
    ASSERT_TRUE(r.object_measured) << r.detail;
    ang += rotation_angle_rad(r.left_from_object.linear(), (left_from_world * plant.object_pose(0)).linear());
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Vector3d truth = left_from_world * (plant.object_pose(0) * kBoxMarkers[i]);
      const MarkerObservation& o = r.object_markers[i];
      ASSERT_TRUE(o.used);
      err3[i] += (o.position_left_m - truth) / kFrames;
      const cv::Point2d el = o.left_px - project_left(calib, truth),
                        er = o.right_px - project_right(calib, truth);
      err_px[i] += Eigen::Vector4d(el.x, el.y, er.x, er.y) / kFrames;
    }
  }
  for (std::size_t i = 0; i < 3; ++i) {
    std::printf(
        "%-8s silhouette centre - projected centre: left (%+.3f, %+.3f) right (%+.3f, %+.3f) px; "
        "triangulated - true (%+.2f, %+.2f, %+.2f) mm\n",
        r_name(i), err_px[i][0], err_px[i][1], err_px[i][2], err_px[i][3], 1e3 * err3[i].x(),
        1e3 * err3[i].y(), 1e3 * err3[i].z());
    // Silhouette centres lie ~0.03 px outward of the projected centres (perspective); beyond that, no bias.
    EXPECT_LT(err_px[i].cwiseAbs().maxCoeff(), 0.12) << r_name(i);
    // Disparity bias 0.1 px is ~1 mm in depth here.
    EXPECT_LT(err3[i].norm(), 0.0006) << r_name(i);
  }
  EXPECT_LT(kDeg * ang / kFrames, 0.3);
}

TEST(VisionPipeline, MissingObjectMarkersAreCountedAndGiveNoMeasurement) {
  sim::Plant plant(box_scene(Eigen::Translation3d(0.487, 0.109, 0.0) *
                             Eigen::AngleAxisd(1.5708, Eigen::Vector3d::UnitZ())));
  sim::StereoCameraConfig cfg = box_camera({0.0, -0.7, 0.95}, {0.46, 0.1, 0.28}, 5);
  cfg.object_markers.pop_back();  // the violet ball is not on the object: 2 of 3 seen
  sim::StereoCamera cam(cfg);
  VisionPipelineConfig pc;
  pc.object = object_constellation(kBoxMarkers, 0.016);
  VisionPipeline pipe(to_host(cfg, plant.config().arm.base_pose), pc);
  const sim::StereoFrame f = cam.render(plant, 0.0);
  const VisionFrameResult r = pipe.process(f.left, f.right);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, FrameFailure::kObjectNotFound) << r.detail;
  EXPECT_STREQ(to_string(r.failure), "object-not-found");
  EXPECT_FALSE(to_measurement(r, 1, Eigen::Isometry3d::Identity()).has_value());
  EXPECT_EQ(pipe.counters().failed(FrameFailure::kObjectNotFound), 1u);
  EXPECT_EQ(pipe.counters().measurements, 0u);
  // The same frame without an object constellation: the hand alone is measured.
  VisionPipeline hand_only(to_host(cfg, plant.config().arm.base_pose));
  const VisionFrameResult h = hand_only.process(f.left, f.right);
  EXPECT_TRUE(h.ok) << h.detail;
  EXPECT_FALSE(h.object_measured);
  // An object constellation with fewer than min_markers markers is refused.
  pc.object.markers.pop_back();
  EXPECT_NE(check_pipeline_calibration(to_host(cfg, plant.config().arm.base_pose), pc), "");
}

TEST(VisionPipelineCalibration, RefusedWithTheFieldNamed) {
  StereoCalibration c;
  c.left = PinholeIntrinsics{640, 480, 800, 800, 320, 240, {}};
  c.right = c.left;
  c.right_from_left.translation_m = Eigen::Vector3d(-0.12, 0, 0);
  EXPECT_EQ(check_pipeline_calibration(c), "");
  auto refused = [](const StereoCalibration& bad) {
    try {
      VisionPipeline p(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  StereoCalibration b = c;
  b.left.fx = 0.0;
  EXPECT_EQ(refused(b), "left.fx: must be a finite number > 0");
  b = c;
  b.right_from_left.translation_m.setZero();
  EXPECT_EQ(refused(b), "right_from_left.translation_m: baseline must be >= 0.01 m");
  b = c;
  b.base_from_left.rotation(0, 1) = 0.1;
  EXPECT_EQ(refused(b), "base_from_left.rotation: must be orthonormal (R R^T = I within 1e-6)");
  b = c;
  b.right.width = 800;
  b.right.cx = 400;
  EXPECT_EQ(refused(b), "right.width: must equal left.width (one image size per pair)");
  VisionPipelineConfig few;
  few.constellation.markers.resize(2);
  EXPECT_EQ(check_pipeline_calibration(c, few), "constellation: needs at least min_markers markers");
}

}  // namespace
}  // namespace gk::host
