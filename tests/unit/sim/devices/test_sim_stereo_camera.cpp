// The simulated stereo camera: 30 Hz schedule, sensor model (noise, exposure), and the host/vision tracker
// recovering the wrist marker from the rendered images (ground truth from the plant).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "host/vision/marker_detector.hpp"
#include "host/vision/stereo_calibration.hpp"
#include "host/vision/stereo_triangulation.hpp"
#include "sim/devices/stereo_camera.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace {

host::PinholeIntrinsics to_host(const CameraIntrinsics& k) {
  host::PinholeIntrinsics h;
  h.width = k.width;
  h.height = k.height;
  h.fx = k.fx;
  h.fy = k.fy;
  h.cx = k.cx;
  h.cy = k.cy;
  return h;
}

host::StereoCalibration to_host(const StereoCameraConfig& c) {
  host::StereoCalibration h;
  h.left = to_host(c.left);
  h.right = to_host(c.right);
  h.right_from_left.rotation = c.right_from_left.linear();
  h.right_from_left.translation_m = c.right_from_left.translation();
  h.base_from_left.rotation = c.world_from_left.linear();
  h.base_from_left.translation_m = c.world_from_left.translation();
  return h;
}

PlantConfig scene_config() {
  PlantConfig c;
  ObjectConfig box;
  box.name = "box";
  ShapeConfig part;
  part.kind = ShapeKind::kBox;
  part.size = Eigen::Vector3d(0.06, 0.08, 0.10);
  box.parts = {part};
  box.mass_kg = 0.3;
  box.pose = Eigen::Isometry3d(Eigen::Translation3d(0.45, 0.25, 0.05));
  c.objects.push_back(box);
  return c;
}

TEST(StereoCamera, RendersAt30Hz) {
  Plant plant(scene_config());
  StereoCameraConfig cfg;
  cfg.world_from_left =
      look_at(plant.wrist_marker_center() + Eigen::Vector3d(0.7, 0.5, 0.5), plant.wrist_marker_center());
  StereoCamera cam(cfg);
  StereoFrame f;
  int frames = 0;
  double last = -1.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 1e-3;
    if (cam.update(plant, t, &f)) {
      ++frames;
      EXPECT_DOUBLE_EQ(f.capture_time_s, t);
      if (last >= 0.0) {
        EXPECT_NEAR(t - last, 1.0 / 30.0, 1.01e-3);
      }
      last = t;
      EXPECT_EQ(f.left.type(), CV_8UC3);
      EXPECT_EQ(f.left.cols, 640);
      EXPECT_EQ(f.right.rows, 480);
    }
  }
  EXPECT_EQ(frames, 30);
  EXPECT_EQ(f.index, 29u);
}

TEST(StereoCamera, NoiseAndExposureVaryBetweenFrames) {
  Plant plant(scene_config());
  StereoCameraConfig cfg;
  cfg.exposure_sigma = 0.1;
  cfg.world_from_left =
      look_at(plant.wrist_marker_center() + Eigen::Vector3d(0.7, 0.5, 0.5), plant.wrist_marker_center());
  StereoCamera cam(cfg);
  const StereoFrame a = cam.render(plant, 0.0);
  const StereoFrame b = cam.render(plant, 0.0);
  EXPECT_NE(a.exposure_gain, b.exposure_gain);
  const double ma = cv::mean(a.left)[0], mb = cv::mean(b.left)[0];
  EXPECT_NEAR(ma / mb, a.exposure_gain / b.exposure_gain, 0.03);
  cv::Mat diff;
  cv::absdiff(a.left, b.left, diff);
  EXPECT_GT(cv::norm(diff, cv::NORM_L1), 0.0);
  // Without noise and exposure variation the render is deterministic.
  cfg.exposure_sigma = 0.0;
  cfg.noise_sigma = 0.0;
  StereoCamera clean(cfg);
  const StereoFrame c = clean.render(plant, 0.0), d = clean.render(plant, 0.0);
  EXPECT_EQ(cv::norm(c.left, d.left, cv::NORM_L1), 0.0);
}

TEST(StereoCamera, TrackerRecoversTheWristMarker) {
  Plant plant(scene_config());
  const Eigen::Vector3d marker = plant.wrist_marker_center();
  const Eigen::Vector3d views[] = {{0.7, 0.5, 0.5}, {0.9, -0.3, 0.4}, {0.2, 0.8, 0.6}, {0.6, 0.0, 0.8}};
  double worst = 0.0;
  for (const Eigen::Vector3d& v : views) {
    StereoCameraConfig cfg;
    cfg.world_from_left = look_at(marker + v, marker + Eigen::Vector3d(0.03, -0.02, 0.01));
    StereoCamera cam(cfg);
    const host::StereoCalibration calib = to_host(cfg);
    ASSERT_EQ(host::validate(calib), "");
    for (int n = 0; n < 3; ++n) {
      const StereoFrame f = cam.render(plant, 0.0);
      const host::StereoMarker m = host::track_marker(calib, f.left, f.right);
      ASSERT_TRUE(m.found) << v.transpose() << " frame " << n << " reprojection " << m.reprojection_error_px;
      const double e = (m.position_base_m - marker).norm();
      worst = std::max(worst, e);
      EXPECT_LT(e, 0.004) << v.transpose();
    }
  }
  std::printf("rendered wrist marker at 0.8..1.0 m: worst error %.2f mm\n", 1e3 * worst);
}

TEST(StereoCamera, MarkerOutOfViewIsNotFound) {
  Plant plant(scene_config());
  const Eigen::Vector3d marker = plant.wrist_marker_center();
  StereoCameraConfig cfg;
  // Looking at the table away from the arm: the box is in view, the marker is not.
  cfg.world_from_left = look_at(Eigen::Vector3d(0.45, 0.25, 0.05) + Eigen::Vector3d(0.3, 0.6, 0.4),
                                Eigen::Vector3d(0.45, 0.25, 0.05));
  StereoCamera cam(cfg);
  const host::StereoMarker m =
      host::track_marker(to_host(cfg), cam.render(plant, 0.0).left, cam.render(plant, 0.0).right);
  const Eigen::Vector3d in_cam = cfg.world_from_left.inverse() * marker;
  const double u = cfg.left.fx * in_cam.x() / in_cam.z() + cfg.left.cx;
  const double v = cfg.left.fy * in_cam.y() / in_cam.z() + cfg.left.cy;
  ASSERT_TRUE(in_cam.z() < 0.0 || u < -20 || u > 660 || v < -20 || v > 500) << u << " " << v;
  EXPECT_FALSE(m.found);
}

// The arm's DH frames match the plant's own flange (calibration error included), and links hide what is
// behind them by depth: a camera looking at the wrist marker past the forearm's middle loses the marker
// only when the links are drawn.
TEST(StereoCamera, ArmLinksFollowThePlantAndOccludeByDepth) {
  PlantConfig pc = scene_config();
  pc.arm.calibration.joint_offset_rad = {0.012, -0.009, 0.015, 0.006, -0.011, 0.008};
  pc.arm.calibration.link_length_scale = {1.0, 1.01, 0.99, 1.0, 1.0, 1.0};
  Plant plant(pc);
  const std::array<Eigen::Isometry3d, 7> f = arm_dh_frames(plant);
  EXPECT_LT((f[6].matrix() - plant.end_effector_pose().matrix()).norm(), 1e-9);
  EXPECT_LT((f[0].matrix() - pc.arm.base_pose.matrix()).norm(), 1e-12);
  const Eigen::Vector3d marker = plant.wrist_marker_center();
  const Eigen::Vector3d mid = 0.5 * (f[2].translation() + f[3].translation());  // forearm middle
  StereoCameraConfig cfg;
  cfg.noise_sigma = 0.0;
  cfg.exposure_sigma = 0.0;
  cfg.right_from_left =
      Eigen::Isometry3d(Eigen::Translation3d(-0.01, 0.0, 0.0));  // both views behind the link
  cfg.world_from_left = look_at(mid + 0.3 * (mid - marker).normalized(), marker);
  const host::StereoCalibration calib = to_host(cfg);
  StereoCamera open(cfg);
  EXPECT_TRUE(host::track_marker(calib, open.render(plant, 0.0).left, open.render(plant, 0.0).right).found);
  cfg.draw_arm = true;
  StereoCamera with_arm(cfg);
  const StereoFrame fr = with_arm.render(plant, 0.0);
  EXPECT_FALSE(host::track_marker(calib, fr.left, fr.right).found);
  const cv::Vec3b centre = fr.left.at<cv::Vec3b>(cfg.left.height / 2, cfg.left.width / 2);
  EXPECT_LT(std::abs(centre[0] - centre[2]), 40) << "grey link in front";
}

// A ball just in front of a large face is drawn whole (a painter's algorithm drew the face over the part of
// the ball in its far half): its red area matches the projected disc.
TEST(StereoCamera, BallInFrontOfAFaceIsWhole) {
  PlantConfig pc;
  ObjectConfig wall;
  wall.name = "wall";
  ShapeConfig part;
  part.kind = ShapeKind::kBox;
  part.size = Eigen::Vector3d(0.4, 0.02, 0.4);
  wall.parts = {part};
  wall.pose = Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.4, 0.25));
  pc.objects.push_back(wall);
  Plant plant(pc);
  StereoCameraConfig cfg;
  cfg.noise_sigma = 0.0;
  cfg.exposure_sigma = 0.0;
  cfg.blur_sigma_px = 0.0;
  cfg.draw_markers = false;
  const Eigen::Vector3d ball(0.5, 0.4 - 0.01 - 0.021, 0.25);  // 1 mm off the face
  cfg.object_markers.push_back({0, ball - wall.pose.translation(), 0.02, cv::Scalar(35, 30, 210)});
  cfg.world_from_left = look_at(ball + Eigen::Vector3d(0.3, -0.8, 0.1), ball);
  StereoCamera cam(cfg);
  const StereoFrame fr = cam.render(plant, 0.0);
  const cv::Mat mask = host::colour_mask(fr.left, host::red_marker_config());
  const double dist = (cfg.world_from_left.inverse() * ball).norm();
  const double disc = 3.14159265 * std::pow(cfg.left.fx * 0.02 / dist, 2);
  EXPECT_NEAR(cv::countNonZero(mask) / disc, 1.0, 0.06);
}

}  // namespace
}  // namespace gk::sim
