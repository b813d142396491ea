// OpenCV rendering of a box tree.
#include "host/decomposition/render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace gk::host {
namespace {

// Distinct colours (RGB) for leaves.
const std::array<std::array<int, 3>, 10> kPalette = {{{31, 119, 180},
                                                      {255, 127, 14},
                                                      {44, 160, 44},
                                                      {214, 39, 40},
                                                      {148, 103, 189},
                                                      {140, 86, 75},
                                                      {227, 119, 194},
                                                      {127, 127, 127},
                                                      {188, 189, 34},
                                                      {23, 190, 207}}};

struct Camera {
  Eigen::Vector3d right = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitZ(),
                  fwd = Eigen::Vector3d::UnitY();
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  double scale = 1, cx = 0, cy = 0, focal = 1;
  bool perspective = false;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();

  // Pixel coordinates and depth (larger = farther).
  Eigen::Vector3d project(const Eigen::Vector3d& p) const {
    if (perspective) {
      const Eigen::Vector3d d = p - eye;
      const double z = std::max(d.dot(fwd), 1e-9);
      return {cx + focal * d.dot(right) / z, cy - focal * d.dot(up) / z, z};
    }
    const Eigen::Vector3d d = p - centre;
    return {cx + scale * d.dot(right), cy - scale * d.dot(up), d.dot(fwd)};
  }
};

cv::Scalar bgr(const std::array<int, 3>& rgb, double shade = 1.0) {
  return cv::Scalar(rgb[2] * shade, rgb[1] * shade, rgb[0] * shade);
}

}  // namespace

std::vector<std::uint8_t> render_rgb(const BoxTree& tree, const RenderOptions& o) {
  if (o.width <= 0 || o.height <= 0) throw std::invalid_argument("render: image size must be positive");
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Eigen::Index n = tree.points.cols();
  if (n > 0) {
    Camera cam;
    cam.fwd = o.view_direction.normalized();
    Eigen::Vector3d right = cam.fwd.cross(o.up);
    if (right.norm() < 1e-9) right = cam.fwd.cross(Eigen::Vector3d::UnitX());
    cam.right = right.normalized();
    cam.up = cam.right.cross(cam.fwd);
    const Eigen::Vector3d lo = tree.points.rowwise().minCoeff(), hi = tree.points.rowwise().maxCoeff();
    cam.centre = 0.5 * (lo + hi);
    const double radius = std::max(0.5 * (hi - lo).norm(), 1e-6);
    cam.cx = 0.5 * o.width;
    cam.cy = 0.5 * o.height;
    cam.perspective = o.perspective;
    if (o.perspective) {
      cam.eye = cam.centre - 2.5 * radius * cam.fwd;
      cam.focal = 0.5 * o.height / std::tan(0.5 * o.fov_y);
    } else {
      cam.scale = 0.45 * std::min(o.width, o.height) / radius;
    }
    // Which leaf each point belongs to (-1: none).
    std::vector<BoxId> leaves = o.leaves.empty() ? tree.leaves() : o.leaves;
    std::vector<int> colour(static_cast<std::size_t>(n), -1);
    for (std::size_t k = 0; k < leaves.size(); ++k) {
      for (std::uint32_t i : tree.box(leaves[k]).point_indices)
        colour[i] = static_cast<int>(k % kPalette.size());
    }
    const std::size_t stride =
        std::max<std::size_t>(1, static_cast<std::size_t>(n) / std::max<std::size_t>(o.max_points, 1));
    std::vector<std::pair<double, Eigen::Index>> order;
    std::vector<Eigen::Vector3d> proj(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; i += static_cast<Eigen::Index>(stride)) {
      proj[static_cast<std::size_t>(i)] = cam.project(tree.points.col(i));
      order.emplace_back(proj[static_cast<std::size_t>(i)].z(), i);
    }
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    const double zmin = order.empty() ? 0 : order.back().first,
                 zmax = order.empty() ? 1 : order.front().first;
    for (const auto& [z, i] : order) {
      const Eigen::Vector3d& q = proj[static_cast<std::size_t>(i)];
      const double shade =
          0.55 + 0.45 * (zmax > zmin ? (zmax - z) / (zmax - zmin) : 1.0);  // nearer = brighter
      const int c = colour[static_cast<std::size_t>(i)];
      const cv::Scalar col =
          c < 0 ? cv::Scalar(170, 170, 170) : bgr(kPalette[static_cast<std::size_t>(c)], shade);
      const cv::Point pt(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
      if (o.point_radius <= 1) {
        if (pt.x >= 0 && pt.y >= 0 && pt.x < o.width && pt.y < o.height)
          img.at<cv::Vec3b>(pt) =
              cv::Vec3b(static_cast<std::uint8_t>(col[0]), static_cast<std::uint8_t>(col[1]),
                        static_cast<std::uint8_t>(col[2]));
      } else {
        cv::circle(img, pt, o.point_radius, col, cv::FILLED, cv::LINE_AA);
      }
    }
    auto draw_box = [&](const Box& b, const cv::Scalar& col, int thickness) {
      for (int i = 0; i < 8; ++i) {
        for (int k = 0; k < 3; ++k) {
          const int j = i | (1 << k);
          if (j == i) continue;
          const Eigen::Vector3d a = cam.project(b.corners[static_cast<std::size_t>(i)]);
          const Eigen::Vector3d c = cam.project(b.corners[static_cast<std::size_t>(j)]);
          cv::line(img, cv::Point2d(a.x(), a.y()), cv::Point2d(c.x(), c.y()), col, thickness, cv::LINE_AA);
        }
      }
    };
    if (o.inner_boxes) {
      for (const Box& b : tree.boxes) {
        if (std::find(leaves.begin(), leaves.end(), b.id) == leaves.end())
          draw_box(b, cv::Scalar(150, 150, 150), 1);
      }
    }
    for (std::size_t k = 0; k < leaves.size(); ++k)
      draw_box(tree.box(leaves[k]), bgr(kPalette[k % kPalette.size()], 0.6), 2);
    for (const RenderSegment& s : o.segments) {
      const Eigen::Vector3d a = cam.project(s.a), b = cam.project(s.b);
      cv::arrowedLine(img, cv::Point2d(a.x(), a.y()), cv::Point2d(b.x(), b.y()),
                      cv::Scalar(s.rgb[2], s.rgb[1], s.rgb[0]), std::max(s.thickness, 1), cv::LINE_AA, 0,
                      0.15);
    }
  }
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height) * 3);
  cv::Mat out(o.height, o.width, CV_8UC3, rgb.data());
  cv::cvtColor(img, out, cv::COLOR_BGR2RGB);
  return rgb;
}

void render_png(const BoxTree& tree, const std::string& path, const RenderOptions& options) {
  std::vector<std::uint8_t> rgb = render_rgb(tree, options);
  cv::Mat view(options.height, options.width, CV_8UC3, rgb.data());
  cv::Mat bgr_img;
  cv::cvtColor(view, bgr_img, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr_img, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write PNG (" + std::string(e.what()).substr(0, 120) + ")");
  }
  if (!ok) throw std::runtime_error(path + ": cannot write PNG");
}

}  // namespace gk::host
