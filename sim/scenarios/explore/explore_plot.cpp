#include "sim/scenarios/explore/explore_plot.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstdio>

#include "sim/scenarios/explore/plot_view.hpp"

namespace gk::explore {
namespace {

constexpr int kPanelW = 520, kPanelH = 440, kCaptionH = 56;

using View = OrthoView;

void draw_panel(cv::Mat& img, const View& v, const ExploreRunResult& r) {
  const host::ExploreFlow& flow = *r.flow;
  cv::rectangle(img, v.origin, v.origin + cv::Point(kPanelW - 1, kPanelH - 1), cv::Scalar(180, 180, 180), 1);
  cv::putText(img, v.name, v.origin + cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(60, 60, 60),
              1, cv::LINE_AA);
  // Exploration box (its corners' extent in this view).
  const fw::ExplorationBox& b = flow.config().box;
  std::vector<cv::Point> corners;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d l((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5);
    corners.push_back(v.px(b.centre_m + b.orientation * l.cwiseProduct(b.size_m)));
  }
  std::vector<cv::Point> hull;
  cv::convexHull(corners, hull);
  cv::polylines(img, hull, true, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  // Contacts, far ones first.
  const host::ExploreAnalysis* a = flow.chosen();
  const auto& pts = flow.contacts().points();
  std::vector<std::size_t> order(pts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return v.depth(pts[x].position) < v.depth(pts[y].position);
  });
  for (std::size_t i : order) {
    const int label = a && i < a->result.labels.size() ? a->result.labels[i] : -1;
    const cv::Scalar c = label >= 0 ? label_colour(label) : cv::Scalar(150, 150, 150);
    cv::circle(img, v.px(pts[i].position), 2, c, cv::FILLED, cv::LINE_AA);
  }
  // Last attractor update.
  if (!flow.updates().empty()) {
    for (const auto& p : flow.updates().back().attractors) {
      const cv::Point q = v.px(p);
      cv::line(img, q + cv::Point(-4, -4), q + cv::Point(4, 4), cv::Scalar(0, 140, 255), 1, cv::LINE_AA);
      cv::line(img, q + cv::Point(-4, 4), q + cv::Point(4, -4), cv::Scalar(0, 140, 255), 1, cv::LINE_AA);
    }
  }
  // Executed affordance.
  if (const host::GraspAffordance* g = flow.executed()) {
    for (std::size_t f = 0; f < g->fingers.size(); ++f) {
      const cv::Scalar c = f == 3 ? cv::Scalar(30, 30, 220) : cv::Scalar(30, 170, 30);
      cv::circle(img, v.px(g->fingers[f].position), 7, c, g->fingers[f].used ? cv::FILLED : 2, cv::LINE_AA);
    }
    const cv::Point tcp = v.px(g->tcp_position);
    cv::circle(img, tcp, 6, cv::Scalar(200, 80, 0), 2, cv::LINE_AA);
    cv::arrowedLine(img, tcp, v.px(g->tcp_position + 0.06 * g->approach), cv::Scalar(200, 80, 0), 2,
                    cv::LINE_AA, 0, 0.2);
  }
}

}  // namespace

bool write_explore_png(const ExploreRunResult& r, const std::string& path, const std::string& caption,
                       std::string* error) {
  cv::Mat img(kPanelH + kCaptionH, 2 * kPanelW, CV_8UC3, cv::Scalar(255, 255, 255));
  const host::ExploreFlow& flow = *r.flow;
  Eigen::Vector3d centre = flow.config().box.centre_m;
  double extent = flow.config().box.size_m.maxCoeff();
  if (const host::GraspAffordance* g = flow.executed()) {
    centre = 0.5 * (centre + g->centre);
    extent = std::max(extent, 2.0 * (g->tcp_position - centre).norm());
  }
  const double scale = std::min(kPanelW, kPanelH) * 0.8 / std::max(extent, 0.05);
  draw_panel(
      img, View{0, 1, centre, scale, cv::Point(0, 0), cv::Size(kPanelW, kPanelH), "top (x right, y up)"}, r);
  draw_panel(
      img,
      View{0, 2, centre, scale, cv::Point(kPanelW, 0), cv::Size(kPanelW, kPanelH), "side (x right, z up)"},
      r);
  cv::putText(img, caption, cv::Point(8, kPanelH + 22), cv::FONT_HERSHEY_SIMPLEX, 0.48, cv::Scalar(0, 0, 0),
              1, cv::LINE_AA);
  char bar[96];
  std::snprintf(bar, sizeof bar, "scale bar 20 mm");
  const cv::Point s0(8, kPanelH + 42);
  cv::line(img, s0, s0 + cv::Point(static_cast<int>(0.02 * scale), 0), cv::Scalar(0, 0, 0), 2);
  cv::putText(img, bar, s0 + cv::Point(static_cast<int>(0.02 * scale) + 8, 5), cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  try {
    if (!cv::imwrite(path, img, {cv::IMWRITE_PNG_COMPRESSION, 9})) {  // ~half the size of the default level
      if (error) *error = "cannot write '" + path + "'";
      return false;
    }
  } catch (const cv::Exception& e) {
    if (error) *error = "cannot write '" + path + "': " + e.what();
    return false;
  }
  return true;
}

}  // namespace gk::explore
