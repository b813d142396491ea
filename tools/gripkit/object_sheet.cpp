#include "tools/gripkit/object_sheet.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace gk::tools {
namespace {

constexpr int kCaptionPx = 40;
const cv::Scalar kColours[] = {{70, 130, 230}, {80, 180, 90}, {200, 120, 60}, {60, 170, 200},
                               {170, 90, 170}, {90, 90, 200}, {40, 160, 160}, {150, 150, 60}};

// View from the front right and above: camera axes in world.
struct View {
  Eigen::Vector3d right, up, toward;  // toward: from the object to the camera
  View() {
    const double az = -0.6, el = 0.45;  // rad
    toward = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    right = Eigen::Vector3d::UnitZ().cross(toward).normalized();
    up = toward.cross(right);
  }
};

}  // namespace

void write_contact_sheet(const std::vector<SheetObject>& objects, const SheetOptions& o,
                         const std::string& png_path) {
  if (objects.empty()) throw std::runtime_error(png_path + ": no objects to draw");
  const int columns = std::max(1, std::min(o.columns, static_cast<int>(objects.size())));
  const int rows = (static_cast<int>(objects.size()) + columns - 1) / columns;
  const int tile_h = o.tile_px + kCaptionPx;
  cv::Mat img(rows * tile_h, columns * o.tile_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const View view;
  // One scale for every tile: the largest projected extent fills 80 % of a tile.
  double extent = 1e-6;
  for (const SheetObject& ob : objects) {
    for (const Eigen::Vector3d& v : ob.surface.vertices) {
      extent = std::max({extent, 2.0 * std::fabs(v.dot(view.right)), std::fabs(v.dot(view.up)) * 1.6});
    }
  }
  const double px_per_m = 0.8 * o.tile_px / extent;
  const Eigen::Vector3d light = (view.toward + 0.6 * view.up + 0.4 * view.right).normalized();
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const SheetObject& ob = objects[i];
    const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    const cv::Point2d origin(col * o.tile_px + 0.5 * o.tile_px, row * tile_h + 0.8 * o.tile_px);
    const auto project = [&](const Eigen::Vector3d& p) {
      return cv::Point2d(origin.x + px_per_m * p.dot(view.right), origin.y - px_per_m * p.dot(view.up));
    };
    // The table: a shaded ellipse under the object.
    cv::ellipse(img, project(Eigen::Vector3d::Zero()), cv::Size(o.tile_px * 2 / 5, o.tile_px / 10), 0, 0, 360,
                cv::Scalar(228, 228, 228), cv::FILLED, cv::LINE_AA);
    const sim::SurfaceMesh& m = ob.surface;
    std::vector<std::size_t> order(m.faces.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::vector<double> depth(m.faces.size());
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      const auto& t = m.faces[f];
      depth[f] = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]).dot(view.toward);
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
    const cv::Scalar base = kColours[i % (sizeof(kColours) / sizeof(kColours[0]))];
    for (const std::size_t f : order) {
      const auto& t = m.faces[f];
      const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.dot(view.toward) <= 0 || !(n.norm() > 0)) continue;  // back face
      const double shade = 0.35 + 0.65 * std::max(0.0, n.normalized().dot(light));
      const cv::Point pts[3] = {project(a), project(b), project(c)};
      cv::fillConvexPoly(img, pts, 3, base * shade, cv::LINE_AA);
    }
    const cv::Point text(col * o.tile_px + 8, row * tile_h + o.tile_px + 14);
    cv::putText(img, ob.label, text, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
    cv::putText(img, ob.caption, text + cv::Point(0, 18), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  bool written = false;
  try {
    written = cv::imwrite(png_path, img, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) throw std::runtime_error(png_path + ": cannot write the PNG");
}

}  // namespace gk::tools
