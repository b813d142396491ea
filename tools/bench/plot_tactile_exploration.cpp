// plot_tactile_exploration [out.png] [steps]: runs the standard kinematic explorations (box and sphere on
// a table, host/tactile/kinematic_explorer.hpp) and draws contacts, faces and the chosen affordance in
// top and side views; prints the figures used in docs/tactile-exploration.md.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "host/tactile/affordances.hpp"
#include "host/tactile/kinematic_explorer.hpp"
#include "sim/scenarios/explore/plot_view.hpp"

namespace {

using gk::host::AffordanceResult;
using gk::host::ImplicitObject;
using gk::host::KinematicExplorer;

constexpr int kPanelW = 560, kPanelH = 460;
constexpr double kScale = 2600.0;  // px per m
const cv::Size kPanel(kPanelW, kPanelH);

using View = gk::explore::OrthoView;
using gk::explore::label_colour;

void draw_object(cv::Mat& img, const View& v, const ImplicitObject& o) {
  const cv::Scalar grey(215, 215, 215);
  if (o.kind == ImplicitObject::Kind::kSphere) {
    cv::circle(img, v.px(o.centre), static_cast<int>(o.half_extents.x() * kScale), grey, 2, cv::LINE_AA);
    return;
  }
  Eigen::Vector3d lo = o.centre - o.half_extents, hi = o.centre + o.half_extents;
  cv::rectangle(img, v.px(Eigen::Vector3d(lo.x(), lo.y(), lo.z())),
                v.px(Eigen::Vector3d(hi.x(), hi.y(), hi.z())), grey, 2, cv::LINE_AA);
}

void draw_panel(cv::Mat& img, const View& v, const KinematicExplorer& ex, const ImplicitObject& object,
                const AffordanceResult& aff, double table_z) {
  cv::rectangle(img, cv::Rect(v.origin, cv::Size(kPanelW, kPanelH)), cv::Scalar(250, 250, 250), cv::FILLED);
  cv::rectangle(img, cv::Rect(v.origin, cv::Size(kPanelW, kPanelH)), cv::Scalar(180, 180, 180), 1);
  if (v.up == 2) {  // side view: the table
    const cv::Point a = v.px(Eigen::Vector3d(0.3, 0.0, table_z)),
                    b = v.px(Eigen::Vector3d(0.7, 0.0, table_z));
    const cv::Point a2(v.origin.x, a.y), b2(v.origin.x + kPanelW, b.y);
    cv::line(img, a2, b2, cv::Scalar(120, 120, 120), 2);
    (void)a;
    (void)b;
  }
  draw_object(img, v, object);
  // RCP traces.
  const auto& trace = ex.trace();
  for (int k = 0; k < gk::fw::kRcpCount; ++k) {
    const cv::Scalar col = k == gk::fw::kRcpTcp ? cv::Scalar(190, 190, 150) : cv::Scalar(225, 205, 185);
    for (std::size_t i = 1; i < trace.size(); ++i)
      cv::line(img, v.px(trace[i - 1][static_cast<std::size_t>(k)]),
               v.px(trace[i][static_cast<std::size_t>(k)]), col, 1, cv::LINE_AA);
  }
  // Contacts, coloured by face (grey: no face), far ones first.
  const auto& pts = ex.contacts().points();
  std::vector<std::size_t> order(pts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return v.depth(pts[a].position) < v.depth(pts[b].position);
  });
  for (std::size_t i : order) {
    const int l = i < aff.labels.size() ? aff.labels[i] : -1;
    const bool big = l >= 0 && aff.faces[static_cast<std::size_t>(l)].area_m2 >=
                                   gk::host::AffordanceConfig{}.min_face_area_m2;
    cv::circle(img, v.px(pts[i].position), big ? 3 : 2, big ? label_colour(l) : cv::Scalar(150, 150, 150),
               cv::FILLED, cv::LINE_AA);
  }
  // The chosen affordance.
  if (const auto* best = aff.best()) {
    for (std::uint32_t fi : {best->thumb_face, best->finger_face}) {
      const auto& f = aff.faces[fi];
      std::vector<cv::Point> poly;
      for (const auto& h : f.hull) poly.push_back(v.px(f.centroid + h.x() * f.u + h.y() * f.v));
      cv::polylines(img, poly, true, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
    }
    const cv::Scalar thumb(0, 0, 230), finger(0, 140, 0);
    for (int k = 0; k < 4; ++k) {
      const auto& t = best->fingers[static_cast<std::size_t>(k)];
      cv::circle(img, v.px(t.position), 8, k == 3 ? thumb : finger, t.used ? cv::FILLED : 2, cv::LINE_AA);
    }
    cv::circle(img, v.px(best->centre), 4, cv::Scalar(0, 0, 0), cv::FILLED);
    cv::arrowedLine(img, v.px(best->tcp_position), v.px(best->centre), cv::Scalar(30, 30, 30), 2, cv::LINE_AA,
                    0, 0.08);
    cv::circle(img, v.px(best->tcp_position), 6, cv::Scalar(30, 30, 30), 2, cv::LINE_AA);
  }
  cv::putText(img, v.name, v.origin + cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
}

struct Run {
  std::unique_ptr<KinematicExplorer> ex;
  gk::host::KinematicExplorerConfig cfg;
  AffordanceResult aff;
};

Run explore(ImplicitObject::Kind kind, std::size_t steps) {
  Run r;
  r.cfg = gk::host::table_scene(kind);
  r.cfg.trace_every = 4;
  r.ex = std::make_unique<KinematicExplorer>(r.cfg);
  const auto init = r.ex->start();
  if (init.status != gk::Status::kOk) {
    std::fprintf(stderr, "plot_tactile_exploration: field init failed: %s\n", gk::fw::to_string(init.reason));
    std::exit(1);
  }
  r.ex->run(steps);
  r.aff = gk::host::find_affordances(r.ex->oriented_points());
  return r;
}

void summary(const char* name, const Run& r) {
  int large = 0, valid = 0;
  for (const auto& f : r.aff.faces)
    large += f.area_m2 >= gk::host::AffordanceConfig{}.min_face_area_m2 ? 1 : 0;
  for (const auto& p : r.aff.pairs) valid += p.valid ? 1 : 0;
  const auto& st = r.ex->stats();
  const auto& fc = r.ex->field().counters();
  std::printf(
      "%s: steps %llu contacts(host) %zu contacts(field) %zu attractors left %zu consumed %u cleared %u "
      "cubic %u "
      "host-commands %llu small %llu large %llu faces %zu (>= min size %d) valid pairs %d",
      name, static_cast<unsigned long long>(st.steps), r.ex->contacts().size(), r.ex->field().contact_count(),
      r.ex->field().attractor_count(), fc.attractors_consumed.value(), fc.attractors_cleared.value(),
      fc.cubic_sets.value(), static_cast<unsigned long long>(st.explore_commands),
      static_cast<unsigned long long>(st.small_reconfigurations),
      static_cast<unsigned long long>(st.large_reconfigurations), r.aff.faces.size(), large, valid);
  if (const auto* b = r.aff.best()) {
    std::printf(
        " best score %.3f (par %.3f size %.3f vis %.3f dist %.3f) width %.4f fingers %d approach (%.2f %.2f "
        "%.2f)",
        b->score, b->scores.parallelism, b->scores.size, b->scores.visibility, b->scores.distance, b->width_m,
        b->fingers_used, b->approach.x(), b->approach.y(), b->approach.z());
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "tactile-exploration.png";
  const std::size_t steps = argc > 2 ? static_cast<std::size_t>(std::strtoul(argv[2], nullptr, 10)) : 2000;
  if (steps == 0 || steps > 1'000'000) {
    std::fprintf(stderr, "plot_tactile_exploration: steps must be 1..1000000\n");
    return 2;
  }
  const Run box = explore(ImplicitObject::Kind::kBox, steps);
  const Run sphere = explore(ImplicitObject::Kind::kSphere, steps);
  summary("box", box);
  summary("sphere", sphere);

  cv::Mat img(2 * kPanelH + 75, 2 * kPanelW + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const Eigen::Vector3d c = box.cfg.object.centre;
  const Eigen::Vector3d side_centre = c + Eigen::Vector3d(0, 0, 0.03);
  draw_panel(img, View{0, 1, c, kScale, cv::Point(10, 10), kPanel, "box, top view (x right, y up)"}, *box.ex,
             box.cfg.object, box.aff, box.cfg.table_z);
  draw_panel(
      img,
      View{1, 2, side_centre, kScale, cv::Point(20 + kPanelW, 10), kPanel, "box, side view (y right, z up)"},
      *box.ex, box.cfg.object, box.aff, box.cfg.table_z);
  draw_panel(img, View{0, 1, c, kScale, cv::Point(10, 20 + kPanelH), kPanel, "sphere, top view"}, *sphere.ex,
             sphere.cfg.object, sphere.aff, sphere.cfg.table_z);
  draw_panel(img,
             View{0, 2, side_centre, kScale, cv::Point(20 + kPanelW, 20 + kPanelH), kPanel,
                  "sphere, side view (x right, z up)"},
             *sphere.ex, sphere.cfg.object, sphere.aff, sphere.cfg.table_z);
  char line1[256], line2[256];
  const auto* b = box.aff.best();
  std::snprintf(line1, sizeof line1,
                "%zu steps of 10 ms, point RCPs, host supervisor every 1 s. Dots: contacts coloured by face "
                "(grey: no face "
                "of the minimum size). Faint lines: RCP paths.",
                steps);
  std::snprintf(line2, sizeof line2,
                "Black outlines: the chosen face pair (box: score %.3f, width %.0f mm). Red: thumb target, "
                "green: finger "
                "targets (hollow: off the face). Arrow: TCP target -> grasp centre.",
                b ? b->score : 0.0, b ? 1000.0 * b->width_m : 0.0);
  cv::putText(img, line1, cv::Point(10, 2 * kPanelH + 45), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, line2, cv::Point(10, 2 * kPanelH + 62), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  if (!cv::imwrite(out, img)) {
    std::fprintf(stderr, "plot_tactile_exploration: cannot write %s\n", out.c_str());
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
