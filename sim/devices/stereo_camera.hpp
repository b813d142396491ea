#pragma once
// Simulated stereo camera: renders the plant (table, objects with flat shading, coarse arm links as
// flat-shaded cylinders, the red wrist marker ball and a constellation of further coloured balls fixed to the
// flange, so the hand's orientation is measurable) into a left and a right BGR image at a fixed rate (30 Hz
// by default), then applies a sensor model: optical blur (Gaussian), a per-frame exposure gain (1 + N(0,
// sigma)), and per-pixel Gaussian read noise. Rendering: a depth buffer at supersample x supersample samples
// per pixel (box-filtered down, so edges are anti-aliased with sub-pixel coverage); triangles are rasterised
// with perspective-correct depth, marker balls are exact spheres (ray-sphere per sample: true silhouette,
// per-sample Lambert shading), so every surface occludes every other by depth (links hide markers behind
// them, a ball in front of a face stays whole). Pixel centres are at integer coordinates (u = fx x / z + cx).
//
// Frames: camera frames are OpenCV's (x right, y down, z forward). world_from_left places the left camera in
// the plant's world frame; x_right = right_from_left * x_left. Intrinsics are pinhole without distortion.
// Units: m, px, s. Ownership: value type; holds its noise streams. Not real-time (renders with OpenCV, which
// allocates). Call update() every plant step; it renders when a frame is due.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/devices/noise.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 800.0, fy = 800.0, cx = 320.0, cy = 240.0;  // px
};

// A ball fixed to the flange (DH frame 6), drawn by the camera only (no physics).
struct FlangeMarker {
  Eigen::Vector3d offset_in_flange = Eigen::Vector3d::Zero();  // m, centre
  double radius_m = 0.015;
  cv::Scalar colour{0, 0, 0};  // BGR
};

// The default constellation beside the plant's red ball (offset (0.028, -0.106, 0.02), r 0.02): green, blue
// and yellow balls on the side of the wrist away from the wrist links (so the coarse arm links hide none from
// the servo-calib-error camera), at flange heights -0.025 and +0.02 m (not coplanar).
std::vector<FlangeMarker> default_flange_markers();

// A ball fixed to a plant object (object frame), drawn by the camera only: the object-marker
// constellation the host fits the object pose to. Colours: object_marker_colours().
struct ObjectMarker {
  int object = 0;                                              // plant object index
  Eigen::Vector3d offset_in_object = Eigen::Vector3d::Zero();  // m, centre
  double radius_m = 0.012;
  cv::Scalar colour{0, 0, 0};  // BGR
};

// The object-marker colours (BGR), in order: orange (H ~15), magenta (H ~150), violet (H ~135) on
// OpenCV's 0..180 hue scale; distinct from the wrist markers and the default object colour (H ~95).
std::vector<cv::Scalar> object_marker_colours();

struct StereoCameraConfig {
  CameraIntrinsics left{};
  CameraIntrinsics right{};
  Eigen::Isometry3d right_from_left = Eigen::Isometry3d(Eigen::Translation3d(-0.12, 0.0, 0.0));
  Eigen::Isometry3d world_from_left = Eigen::Isometry3d::Identity();  // see look_at()
  double rate_hz = 30.0;
  double blur_sigma_px = 0.8;    // 0: none
  double exposure_sigma = 0.05;  // relative gain spread per frame (0: fixed exposure)
  double noise_sigma = 2.0;      // read noise, 8-bit digital numbers
  double near_m = 0.05;          // triangles / balls closer than this are not drawn
  int supersample = 3;           // samples per pixel along each axis (1..4)
  std::uint64_t seed = 1;
  // Colours (BGR, 0..255) and lighting.
  cv::Scalar background{70, 70, 75};
  cv::Scalar table_colour{95, 120, 140};
  cv::Scalar object_colour{180, 160, 60};
  cv::Scalar marker_colour{35, 30, 210};
  Eigen::Vector3d light_direction = Eigen::Vector3d(0.3, 0.2, 1.0);  // towards the light, world
  double ambient = 0.4;          // objects and table: ambient + (1 - ambient) * |n . l|
  double marker_ambient = 0.75;  // the marker is lit almost evenly (keeps it saturated red all over)
  std::vector<FlangeMarker> flange_markers = default_flange_markers();
  bool draw_markers = true;  // false: neither the red ball nor the constellation (occlusion)
  bool draw_arm = false;     // coarse arm links (cylinders between the DH frame origins)
  // Cylinder radius per link 1..6 (from DH frame i-1's origin to frame i's); 0: that link is not drawn.
  std::array<double, 6> arm_link_radius_m{0.06, 0.05, 0.04, 0.035, 0.035, 0.03};
  cv::Scalar arm_colour{150, 150, 155};      // grey: below every marker detector's saturation threshold
  std::vector<ObjectMarker> object_markers;  // default none; drawn regardless of draw_markers
};

// A camera at `eye` looking at `target` (world), image "up" towards `up`: world_from_camera.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

struct StereoFrame {
  std::uint64_t index = 0;      // frames rendered since construction
  double capture_time_s = 0.0;  // plant time of the exposure
  double exposure_gain = 1.0;
  cv::Mat left;  // CV_8UC3, BGR
  cv::Mat right;
};

// What the camera sees at one instant: the scene's triangles in world coordinates. Taken from the plant
// (cheap: vertex transforms) so that rendering can happen later or on another thread.
struct CameraScene {
  struct Triangle {
    std::array<Eigen::Vector3d, 3> world;
    cv::Scalar colour;
    double ambient = 0.4;
    bool underlay = false;  // the table: loses depth ties (an object standing on it is drawn over it)
  };
  struct Sphere {  // a marker ball
    Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();
    double radius_m = 0.01;
    cv::Scalar colour;
    double ambient = 0.75;
  };
  std::vector<Triangle> triangles;
  std::vector<Sphere> spheres;
};

// The real arm's DH frames 0..6 in the world (frame 0 = the arm base, frame 6 = the flange), from the plant's
// encoder readings and its configured calibration error (true angle = reading + offset, scaled lengths).
std::array<Eigen::Isometry3d, 7> arm_dh_frames(const Plant& plant);

class StereoCamera {
 public:
  explicit StereoCamera(const StereoCameraConfig& config = {});
  const StereoCameraConfig& config() const { return config_; }

  // True when a frame is due at plant time t (the first at t = 0, then every 1/rate_hz).
  bool due(double t) const { return t + 1e-9 >= next_capture_s_; }
  // Renders a frame into *frame when one is due at t; returns whether it did.
  bool update(const Plant& plant, double t, StereoFrame* frame);
  // Renders now, unconditionally (does not move the schedule).
  StereoFrame render(const Plant& plant, double t);
  // The scene now (markers as config().draw_markers says).
  CameraScene snapshot(const Plant& plant) const;
  // Renders a snapshot (advances the frame index and the noise streams like render()).
  StereoFrame render(const CameraScene& scene, double t);
  // Hides (false) or shows the markers from the next frame on (an occluded wrist).
  void set_draw_markers(bool draw) { config_.draw_markers = draw; }

 private:
  StereoCameraConfig config_;
  NoiseSource noise_;
  double next_capture_s_ = 0.0;
  std::uint64_t frames_ = 0;
};

}  // namespace gk::sim
