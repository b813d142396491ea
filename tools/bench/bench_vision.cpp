// bench_vision: figures of the vision side of visual servoing. Reports; asserts nothing.
//
//   bench_vision [--frames N] [--json OUT] [--figures docs/figures]
//       renders N stereo pairs of servo-calib-error's camera over arm poses around the grasp, times
//       host::VisionPipeline::process per pair (median, p90, max) and the simulated render, and reports the
//       hand-pose error against the plant (position mm, orientation deg); writes vision-tracked-frame.png
//       (left | right image with the detected constellation and the fitted flange axes).
//   bench_vision --seeds 20 --gripkit PATH [--json OUT] [--figures DIR]
//       runs `gripkit run --scenario servo-calib-error --seed N --json` for N = 1..20 and tabulates
//       open_loop_error_m, servo_error_m, servo_error_rad, converge_s and the vision statistics; writes
//       vision-servo-error.png (ground-truth hand-to-target error against time, one curve per seed).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/vision/vision_pipeline.hpp"
#include "sim/devices/stereo_camera.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/plant/plant.hpp"
#include "sim/scenarios/vision/vision_producer.hpp"

namespace {

using json = nlohmann::json;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

int tracker(int frames, const std::string& json_out, const std::string& figures) {
  const gk::sim::Scenario base = gk::sim::load_scenario("servo-calib-error");
  std::mt19937 rng(6);
  std::normal_distribution<double> dq(0.0, 0.15);
  std::vector<double> track_ms, render_ms, pos_mm, ang_deg;
  int failed = 0;
  const int poses = std::max(1, frames / 5);
  bool png_done = false;
  for (int p = 0; p < poses; ++p) {
    gk::sim::Scenario s = base;
    // Around the scenario's start (the arm over the table, tool down), perturbed per pose.
    for (double& q : s.plant.arm.initial_q) q += p == 0 ? 0.0 : dq(rng);
    gk::sim::Plant plant(s.plant);
    gk::sim::StereoCamera cam(gk::sim::camera_config_for(s, 100 + static_cast<std::uint64_t>(p)));
    gk::host::VisionPipeline pipe(gk::sim::calibration_for(s, cam.config()));
    const Eigen::Isometry3d truth = s.plant.arm.base_pose.inverse() * plant.end_effector_pose();
    for (int k = 0; k < 5; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      const gk::sim::StereoFrame f = cam.render(plant, 0.0);
      render_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      t0 = std::chrono::steady_clock::now();
      const gk::host::VisionFrameResult r = pipe.process(f.left, f.right);
      track_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (!r.ok) {
        ++failed;
        continue;
      }
      pos_mm.push_back(1e3 * (r.base_from_hand.translation() - truth.translation()).norm());
      ang_deg.push_back(kDeg * gk::host::rotation_angle_rad(r.base_from_hand.linear(), truth.linear()));
      if (!png_done && !figures.empty()) {
        cv::Mat both;
        cv::hconcat(gk::host::draw_detections(f.left, r, pipe.calibration(), true),
                    gk::host::draw_detections(f.right, r, pipe.calibration(), false), both);
        std::filesystem::create_directories(figures);
        const std::string path = figures + "/vision-tracked-frame.png";
        if (!cv::imwrite(path, both)) {
          std::fprintf(stderr, "bench_vision: cannot write %s\n", path.c_str());
          return 1;
        }
        std::printf("bench_vision: wrote %s\n", path.c_str());
        png_done = true;
      }
    }
  }
  const int n = static_cast<int>(track_ms.size());
  std::printf("bench_vision: %d stereo pairs 640x480 (%d poses), %d without a measurement\n", n, poses,
              failed);
  std::printf("  tracker per stereo pair: median %.2f ms, p90 %.2f ms, max %.2f ms\n", pct(track_ms, 0.5),
              pct(track_ms, 0.9), pct(track_ms, 1.0));
  std::printf("  simulated render per pair: median %.2f ms\n", pct(render_ms, 0.5));
  std::printf("  hand position error: mean %.2f mm, p95 %.2f mm, max %.2f mm\n", mean(pos_mm),
              pct(pos_mm, 0.95), pct(pos_mm, 1.0));
  std::printf("  hand orientation error: mean %.2f deg, p95 %.2f deg, max %.2f deg\n", mean(ang_deg),
              pct(ang_deg, 0.95), pct(ang_deg, 1.0));
  if (!json_out.empty()) {
    json j{{"pairs", n},
           {"poses", poses},
           {"failed", failed},
           {"tracker_ms",
            {{"median", pct(track_ms, 0.5)}, {"p90", pct(track_ms, 0.9)}, {"max", pct(track_ms, 1.0)}}},
           {"render_ms_median", pct(render_ms, 0.5)},
           {"position_error_mm",
            {{"mean", mean(pos_mm)}, {"p95", pct(pos_mm, 0.95)}, {"max", pct(pos_mm, 1.0)}}},
           {"orientation_error_deg",
            {{"mean", mean(ang_deg)}, {"p95", pct(ang_deg, 0.95)}, {"max", pct(ang_deg, 1.0)}}}};
    std::ofstream(json_out) << j.dump(2) << "\n";
  }
  return 0;
}

// Error-vs-time curves (linear axes) with OpenCV.
void write_error_png(const std::string& path,
                     const std::vector<std::vector<std::pair<double, double>>>& curves) {
  const int w = 900, h = 500, l = 70, r = 20, t = 40, b = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double tmax = 0.1, emax = 0.001;
  for (const auto& c : curves) {
    for (const auto& [x, y] : c) {
      tmax = std::max(tmax, x);
      emax = std::max(emax, y);
    }
  }
  emax = std::min(emax, 0.02) * 1e3;  // mm (the approach from far away is clipped at 20 mm)
  auto px = [&](double x, double y_mm) {
    return cv::Point(l + static_cast<int>((w - l - r) * x / tmax),
                     h - b - static_cast<int>((h - t - b) * std::min(y_mm, emax) / emax));
  };
  cv::rectangle(img, cv::Point(l, t), cv::Point(w - r, h - b), cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 5; ++i) {
    const double y = emax * i / 5.0, x = tmax * i / 5.0;
    char s[32];
    std::snprintf(s, sizeof s, "%.0f", y);
    cv::putText(img, s, cv::Point(l - 40, px(0, y).y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
    std::snprintf(s, sizeof s, "%.1f", x);
    cv::putText(img, s, cv::Point(px(x, 0).x - 10, h - b + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const cv::Point g0 = px(0, 3.0), g1 = px(tmax, 3.0);
  cv::line(img, g0, g1, cv::Scalar(0, 160, 0), 1, cv::LINE_AA);
  cv::putText(img, "3 mm", cv::Point(g1.x - 40, g1.y - 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 160, 0), 1, cv::LINE_AA);
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const cv::Scalar col(static_cast<double>((k * 67) % 200), static_cast<double>((k * 131) % 200),
                         static_cast<double>((k * 197) % 200));
    for (std::size_t i = 1; i < curves[k].size(); ++i) {
      cv::line(img, px(curves[k][i - 1].first, 1e3 * curves[k][i - 1].second),
               px(curves[k][i].first, 1e3 * curves[k][i].second), col, 1, cv::LINE_AA);
    }
  }
  cv::putText(img,
              "servo-calib-error: true hand-to-target error, mm (clipped at 20), vs s since the first frame",
              cv::Point(l, 25), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

int seeds(int count, const std::string& gripkit, const std::string& json_out, const std::string& figures) {
  if (gripkit.empty()) {
    std::fprintf(stderr, "bench_vision: --seeds needs --gripkit PATH\n");
    return 2;
  }
  const std::string tmp = std::filesystem::temp_directory_path().string();
  json rows = json::array();
  std::vector<std::vector<std::pair<double, double>>> curves;
  std::printf("%4s %10s %14s %14s %13s %11s %9s %8s %9s\n", "seed", "outcome", "open_loop_mm", "servo_mm",
              "servo_deg", "converge_s", "vision_n", "fails", "track_ms");
  auto num = [](const json& j, const char* k) {
    return j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
  };
  for (int seed = 1; seed <= count; ++seed) {
    const std::string out = tmp + "/bench_vision_seed" + std::to_string(seed) + ".json";
    const std::string cmd = "'" + gripkit + "' run --scenario servo-calib-error --seed " +
                            std::to_string(seed) + " --json '" + out + "' --quiet";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(out);
    if (!in) {
      std::printf("%4d   gripkit run failed (exit %d)\n", seed, rc);
      continue;
    }
    const json j = json::parse(in);
    const json v = j.value("vision", json::object());
    std::uint64_t fails = 0;
    if (v.contains("failures")) {
      for (const auto& [k, n] : v["failures"].items()) fails += n.get<std::uint64_t>();
    }
    const double ol = num(j, "open_loop_error_m"), se = num(j, "servo_error_m"),
                 sr = num(j, "servo_error_rad"), cs = num(j, "converge_s");
    std::printf("%4d %10s %14.2f %14.2f %13.2f %11.2f %9llu %8llu %9.2f\n", seed,
                j.value("outcome", "?").c_str(), 1e3 * ol, 1e3 * se, kDeg * sr, cs,
                static_cast<unsigned long long>(v.value("measurements", 0ull)),
                static_cast<unsigned long long>(fails), v.value("tracker_ms_median", 0.0));
    rows.push_back({{"seed", seed},
                    {"outcome", j.value("outcome", "?")},
                    {"open_loop_error_m", ol},
                    {"servo_error_m", se},
                    {"servo_error_rad", sr},
                    {"converge_s", cs},
                    {"vision_measurements", v.value("measurements", 0ull)},
                    {"vision_failures", fails},
                    {"tracker_ms_median", v.value("tracker_ms_median", 0.0)},
                    {"hand_position_error_mean_mm", v.value("hand_position_error_mean_mm", 0.0)},
                    {"hand_angle_error_mean_deg", v.value("hand_angle_error_mean_deg", 0.0)}});
    std::vector<std::pair<double, double>> c;
    if (v.contains("track") && !v["track"].empty()) {
      const double t0 = v["track"][0][0].get<double>();
      for (const auto& s : v["track"]) c.emplace_back(s[0].get<double>() - t0, s[1].get<double>());
    }
    curves.push_back(std::move(c));
    std::filesystem::remove(out);
  }
  if (!figures.empty()) {
    std::filesystem::create_directories(figures);
    write_error_png(figures + "/vision-servo-error.png", curves);
    std::printf("bench_vision: wrote %s/vision-servo-error.png\n", figures.c_str());
  }
  if (!json_out.empty()) std::ofstream(json_out) << json{{"seeds", rows}}.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_vision: vision tracker cost and accuracy; --seeds: the servo table over seeds"};
  int frames = 60, n_seeds = 0;
  std::string json_out, figures, gripkit;
  app.add_option("--frames", frames, "stereo pairs to render and track (default 60)");
  app.add_option("--seeds", n_seeds, "run gripkit run on servo-calib-error for seeds 1..N instead");
  app.add_option("--gripkit", gripkit, "the gripkit executable (for --seeds)");
  app.add_option("--json", json_out, "write the figures as JSON");
  app.add_option("--figures", figures, "write the PNGs into DIR (e.g. docs/figures)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (n_seeds > 0) return seeds(n_seeds, gripkit, json_out, figures);
    return tracker(std::max(5, frames), json_out, figures);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_vision: %s\n", e.what());
    return 1;
  }
}
