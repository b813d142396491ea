// host/vision: calibration JSON validation with field-named errors, red-ball detection and stereo
// triangulation on synthetic images (a red disc drawn at the projection of a known 3D point, with blur,
// sensor noise and distractors).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>

#include "host/vision/stereo_calibration.hpp"
#include "host/vision/stereo_triangulation.hpp"

namespace gk::host {
namespace {

const char* kCalibJson = R"({
  "left":  {"width": 640, "height": 480, "fx": 800, "fy": 800, "cx": 320, "cy": 240},
  "right": {"width": 640, "height": 480, "fx": 805, "fy": 803, "cx": 318, "cy": 242,
            "distortion": [0.0, 0.0, 0.0, 0.0, 0.0]},
  "right_from_left": {"rotation": [[0.99984769515, 0.0, -0.01745240644], [0, 1, 0],
                                   [0.01745240644, 0.0, 0.99984769515]],
                      "translation_m": [-0.12, 0.0, 0.0]},
  "base_from_left": {"rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]], "translation_m": [0.5, 0.0, 1.2]}
})";

StereoCalibration calib() {
  const CalibrationLoad l = parse_stereo_calibration(kCalibJson);
  EXPECT_TRUE(l.calibration.has_value()) << l.error;
  return *l.calibration;
}

// Renders a red ball (radius_m) centred at p (camera frame) over a textured grey background.
cv::Mat render(const PinholeIntrinsics& k, const cv::Point2d& centre_px, double depth_m, double radius_m,
               std::mt19937& rng, double noise_sigma = 4.0) {
  cv::Mat img(k.height, k.width, CV_8UC3, cv::Scalar(110, 115, 120));
  // Distractors: an orange-brown table strip, a thin red line (not round), a small red speck.
  cv::rectangle(img, cv::Rect(0, k.height - 80, k.width, 80), cv::Scalar(60, 90, 140), cv::FILLED);
  cv::line(img, cv::Point(40, 60), cv::Point(240, 80), cv::Scalar(30, 30, 210), 3);
  cv::circle(img, cv::Point(600, 400), 1, cv::Scalar(30, 30, 210), cv::FILLED);
  constexpr int kShift = 4;
  const double r_px = k.fx * radius_m / depth_m;
  cv::circle(img,
             cv::Point(static_cast<int>(std::lround(centre_px.x * (1 << kShift))),
                       static_cast<int>(std::lround(centre_px.y * (1 << kShift)))),
             static_cast<int>(std::lround(r_px * (1 << kShift))), cv::Scalar(35, 30, 200), cv::FILLED,
             cv::LINE_AA, kShift);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.2);
  cv::Mat noise(img.size(), CV_16SC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(noise_sigma));
  cv::Mat out;
  img.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(img, CV_8UC3);
  (void)rng;
  return img;
}

TEST(StereoCalibration, ParsesAndReportsBaseline) {
  const StereoCalibration c = calib();
  EXPECT_NEAR(c.baseline_m(), 0.12, 1e-12);
  EXPECT_EQ(c.left.width, 640);
  EXPECT_DOUBLE_EQ(c.right.fx, 805.0);
  EXPECT_EQ(validate(c), "");
}

TEST(StereoCalibration, ErrorsNameTheField) {
  auto error_of = [](const std::string& from, const std::string& to) {
    std::string j = kCalibJson;
    const auto pos = j.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    j.replace(pos, from.size(), to);
    const CalibrationLoad l = parse_stereo_calibration(j);
    EXPECT_FALSE(l.calibration.has_value());
    return l.error;
  };
  EXPECT_EQ(error_of("\"fx\": 800", "\"fx\": -1"), "left.fx: must be a finite number > 0");
  EXPECT_EQ(error_of("\"fx\": 805", "\"fx\": \"a\""), "right.fx: must be a number");
  EXPECT_EQ(error_of("\"cx\": 320", "\"cx\": 900"), "left.cx: must lie inside [0, width]");
  EXPECT_EQ(error_of("\"width\": 640, \"height\": 480, \"fx\": 800", "\"height\": 480, \"fx\": 800"),
            "left.width: missing");
  EXPECT_EQ(error_of("[0, 1, 0]", "[0, 2, 0]"),
            "right_from_left.rotation: must be orthonormal (R R^T = I within 1e-6)");
  EXPECT_EQ(error_of("[-0.12, 0.0, 0.0]", "[-0.005, 0.0, 0.0]"),
            "right_from_left.translation_m: baseline must be >= 0.01 m");
  EXPECT_EQ(error_of("[0.0, 0.0, 0.0, 0.0, 0.0]", "[0.0, 0.0]"),
            "right.distortion: must be an array of 4 or 5 numbers (k1 k2 p1 p2 [k3])");
  EXPECT_EQ(error_of("[[1, 0, 0], [0, -1, 0], [0, 0, -1]]", "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]"),
            "base_from_left.rotation: must have determinant +1");
  EXPECT_EQ(parse_stereo_calibration("{").error.rfind("calibration: not valid JSON", 0), 0u);
  EXPECT_EQ(load_stereo_calibration("/nonexistent/calib.json").error, "/nonexistent/calib.json: cannot open");
}

TEST(MarkerDetector, FindsTheBallAndRejectsLinesAndSpecks) {
  const StereoCalibration c = calib();
  std::mt19937 rng(1);
  cv::setRNGSeed(1);
  const cv::Point2d centre(301.37, 222.81);
  const cv::Mat img = render(c.left, centre, 1.0, 0.02, rng);
  const MarkerDetection d = detect_marker(img);
  ASSERT_TRUE(d.found);
  EXPECT_GE(d.candidates, 2);  // the line (and maybe the speck) were seen and rejected
  EXPECT_NEAR(d.centre_px.x, centre.x, 0.15);
  EXPECT_NEAR(d.centre_px.y, centre.y, 0.15);
  EXPECT_NEAR(d.radius_px, 16.0, 2.0);
  EXPECT_GT(d.circularity, 0.8);
  // No ball: nothing found (the line is not round, the speck too small).
  cv::Mat empty = render(c.left, cv::Point2d(-100, -100), 1.0, 0.02, rng);
  EXPECT_FALSE(detect_marker(empty).found);
}

TEST(StereoTriangulation, ExactPixelsGiveThePoint) {
  const StereoCalibration c = calib();
  const Eigen::Vector3d p(0.05, -0.03, 1.0);
  const Triangulation t = triangulate(c, project_left(c, p), project_right(c, p));
  ASSERT_TRUE(t.valid);
  EXPECT_LT((t.point_left_m - p).norm(), 1e-9);
  EXPECT_LT(t.reprojection_error_px, 1e-6);
}

TEST(StereoTriangulation, RecoversRenderedBallWithinMillimetresAt1m) {
  const StereoCalibration c = calib();
  std::mt19937 rng(7);
  cv::setRNGSeed(7);
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  double worst = 0.0, sum = 0.0;
  constexpr int kN = 20;
  for (int i = 0; i < kN; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng) * 0.8, 1.0 + u(rng) * 0.5);
    const Eigen::Vector3d pr = c.right_from_left.apply(p);
    const cv::Mat l = render(c.left, project_left(c, p), p.z(), 0.02, rng);
    const cv::Mat r = render(c.right, project_right(c, p), pr.z(), 0.02, rng);
    const StereoMarker m = track_marker(c, l, r);
    ASSERT_TRUE(m.found) << i;
    const double e = (m.position_left_m - p).norm();
    worst = std::max(worst, e);
    sum += e;
    EXPECT_GT(m.quality, 0.5);
    EXPECT_LT((m.position_base_m - c.base_from_left.apply(p)).norm(), 1e-9 + e);
  }
  std::printf("stereo ball at ~1 m: mean error %.2f mm, worst %.2f mm\n", 1e3 * sum / kN, 1e3 * worst);
  EXPECT_LT(worst, 0.004);
  EXPECT_LT(sum / kN, 0.002);
}

TEST(StereoTriangulation, MismatchedBlobsAreRejected) {
  const StereoCalibration c = calib();
  std::mt19937 rng(3);
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  const cv::Mat l = render(c.left, project_left(c, p), 1.0, 0.02, rng);
  cv::Point2d off = project_right(c, p);
  off.y += 25.0;  // off the epipolar line
  const cv::Mat r = render(c.right, off, 1.0, 0.02, rng);
  const StereoMarker m = track_marker(c, l, r);
  EXPECT_TRUE(m.left.found);
  EXPECT_TRUE(m.right.found);
  EXPECT_FALSE(m.found);
  EXPECT_GT(m.reprojection_error_px, 2.0);
}

// A sphere's silhouette centre lies outward of its projected centre; sphere_centre_normalised undoes that.
TEST(SphereSilhouette, CentreCorrectionInvertsThePerspectiveOffset) {
  const double r = 0.016, dist = 1.0, alpha = std::asin(r / dist);
  for (double theta : {0.0, 0.05, 0.2, 0.4}) {
    for (double phi : {0.0, 1.0, 2.5}) {
      const double rho_s = 0.5 * (std::tan(theta + alpha) + std::tan(theta - alpha));
      const cv::Point2d sil(rho_s * std::cos(phi), rho_s * std::sin(phi));
      const cv::Point2d c = sphere_centre_normalised(sil, r, dist);
      EXPECT_NEAR(c.x, std::tan(theta) * std::cos(phi), 1e-10) << theta;
      EXPECT_NEAR(c.y, std::tan(theta) * std::sin(phi), 1e-10) << theta;
      if (theta >= 0.2) {
        EXPECT_GT(800.0 * (rho_s - std::tan(theta)), 0.04);  // px at f = 800: it matters
      }
    }
  }
  EXPECT_EQ(sphere_centre_normalised({0.1, 0.0}, 0.0, 1.0).x, 0.1);
}

// A shaded red disc straddling two backgrounds, one of them reddish (brown table), blurred: the detected
// centre is the disc's, neither pulled to its lit side nor towards the neighbour whose colour bleeds into
// its edge.
TEST(MarkerDetector, CentreIgnoresShadingAndTheNeighbourColour) {
  const cv::Point2d centre(320.37, 240.61);
  const double radius = 13.2;
  cv::Mat img(480, 640, CV_32FC3);
  constexpr int kSub = 4;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      cv::Vec3f acc(0, 0, 0);
      for (int sy = 0; sy < kSub; ++sy) {
        for (int sx = 0; sx < kSub; ++sx) {
          const double px = x - 0.5 + (sx + 0.5) / kSub, py = y - 0.5 + (sy + 0.5) / kSub;
          const double dx = px - centre.x, dy = py - centre.y;
          if (dx * dx + dy * dy <= radius * radius) {
            const double shade =
                0.75 + 0.25 * (0.5 - 0.5 * dy / radius) * (0.5 - 0.5 * dx / radius);  // lit top-left
            acc += cv::Vec3f(35.0f, 30.0f, 210.0f) * static_cast<float>(shade);
          } else {
            acc += px < centre.x ? cv::Vec3f(60, 90, 140) : cv::Vec3f(110, 115, 120);
          }
        }
      }
      img.at<cv::Vec3f>(y, x) = acc / static_cast<float>(kSub * kSub);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
  cv::Mat bgr;
  img.convertTo(bgr, CV_8UC3);
  const MarkerDetection d = detect_marker(bgr, MarkerDetectorConfig{});
  ASSERT_TRUE(d.found);
  EXPECT_NEAR(d.centre_px.x, centre.x, 0.04);
  EXPECT_NEAR(d.centre_px.y, centre.y, 0.04);
}

}  // namespace
}  // namespace gk::host
