// bench_mvbb: our minimum-volume box against CGAL::oriented_bounding_box on the same 200k-point clouds
// (the Stanford bunny resampled, a box and a cylinder surface), and the decomposition time of a
// 120k-point spray bottle at t = 0.9. Prints medians (wall and thread CPU time) and volume ratios.
// Usage: bench_mvbb [--runs N] [--cgal-runs N] [--no-cgal]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "host/decomposition/fit_and_split.hpp"
#include "host/decomposition/mvbb.hpp"
#include "host/perception/cloud_io.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/random.hpp"
#include "host/perception/synthetic.hpp"
#include "tools/bench/bench_mvbb_cgal.hpp"

namespace {

using gk::host::Rng;

struct Times {
  double wall = 0, cpu = 0;
};

double thread_cpu() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Median wall and CPU time of `runs` calls.
Times timed(int runs, const std::function<void()>& f) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < runs; ++r) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu();
    f();
    cpu.push_back(thread_cpu() - c0);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
  }
  return {median(wall), median(cpu)};
}

// Resamples a scanned cloud to `count` points: the originals plus convex combinations of pairs of
// points sharing a small voxel. Convex combinations stay inside the hull, so the optimum box of the
// resampled cloud equals that of the original.
Eigen::Matrix3Xd densify(const Eigen::Matrix3Xd& pts, Eigen::Index count, double cell, std::uint64_t seed) {
  std::unordered_map<std::uint64_t, std::vector<Eigen::Index>> grid;
  auto key = [cell](const Eigen::Vector3d& p) {
    const auto c = (p / cell).array().floor().cast<std::int64_t>();
    return static_cast<std::uint64_t>(c.x() * 73856093LL ^ c.y() * 19349663LL ^ c.z() * 83492791LL);
  };
  for (Eigen::Index i = 0; i < pts.cols(); ++i) grid[key(pts.col(i))].push_back(i);
  Eigen::Matrix3Xd out(3, std::max(count, pts.cols()));
  out.leftCols(pts.cols()) = pts;
  Rng rng(seed);
  for (Eigen::Index k = pts.cols(); k < out.cols(); ++k) {
    const auto i = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(pts.cols())));
    const auto& bucket = grid[key(pts.col(i))];
    const Eigen::Index j = bucket[rng.index(bucket.size())];
    out.col(k) = pts.col(i) + rng.uniform() * (pts.col(j) - pts.col(i));
  }
  return out;
}

Eigen::Isometry3d tilted() {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = gk::host::synthetic::random_rotation(7);
  p.translation() = Eigen::Vector3d(0.4, -0.2, 0.9);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7, cgal_runs = 3;
  bool cgal = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--cgal-runs") && i + 1 < argc)
      cgal_runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--no-cgal"))
      cgal = false;
    else {
      std::fprintf(stderr, "usage: bench_mvbb [--runs N] [--cgal-runs N] [--no-cgal]\n");
      return 2;
    }
  }
  namespace syn = gk::host::synthetic;
  std::vector<std::pair<std::string, Eigen::Matrix3Xd>> clouds;
#ifdef GK_BUNNY_PLY
  if (std::filesystem::exists(GK_BUNNY_PLY)) {
    clouds.emplace_back("bunny 200k",
                        densify(gk::host::read_point_cloud(GK_BUNNY_PLY).points, 200000, 0.004, 1));
  } else {
    std::printf("(bunny.ply not found at %s: skipped)\n", GK_BUNNY_PLY);
  }
#endif
  clouds.emplace_back("box surface 200k",
                      tilted() * gk::host::sample_surface(syn::box({0.2, 0.1, 0.05}), 200000, 2));
  clouds.emplace_back("cylinder surface 200k",
                      tilted() * gk::host::sample_surface(syn::cylinder(0.05, 0.2, 128), 200000, 3));
  clouds.emplace_back("box volume 200k", syn::box_volume_points({0.2, 0.1, 0.05}, 200000, 4, tilted()));
  clouds.emplace_back("sprayer surface 200k", tilted() * gk::host::sample_surface(syn::sprayer(), 200000, 5));

  std::printf("MVBB, median of %d runs (ours) and %d (CGAL 5.5 oriented_bounding_box, convex hull on)\n",
              runs, cgal_runs);
  std::printf("%-24s %9s %9s %9s %9s %12s %12s %8s %9s\n", "cloud", "ours ms", "ours cpu", "cgal ms",
              "cgal cpu", "ours m^3", "cgal m^3", "ratio", "fast ratio");
  for (const auto& [name, pts] : clouds) {
    gk::host::OrientedBox box;
    const Times ours = timed(runs, [&] { box = gk::host::minimum_volume_box(pts); });
    gk::host::OrientedBox fast;
    const auto fast_opt = gk::host::DecomposeOptions::fast_mvbb();
    timed(1, [&] { fast = gk::host::minimum_volume_box(pts, fast_opt); });
    Times theirs{};
    gk::bench::CgalBox cbox;
    if (cgal) theirs = timed(cgal_runs, [&] { cbox = gk::bench::cgal_oriented_bounding_box(pts, 1); });
    const double ratio = cgal ? box.volume() / cbox.volume() : 0.0;
    const double fast_ratio = cgal ? fast.volume() / cbox.volume() : 0.0;
    std::printf("%-24s %9.1f %9.1f %9.1f %9.1f %12.5e %12.5e %8.4f %9.4f\n", name.c_str(), 1e3 * ours.wall,
                1e3 * ours.cpu, 1e3 * theirs.wall, 1e3 * theirs.cpu, box.volume(), cgal ? cbox.volume() : 0.0,
                ratio, fast_ratio);
  }

  std::printf("\nDecomposition (fit-and-split), median of %d runs\n", std::max(3, runs / 2));
  std::printf("%-24s %8s %9s %9s %6s %7s\n", "cloud", "t", "wall ms", "cpu ms", "boxes", "leaves");
  std::vector<std::tuple<std::string, Eigen::Matrix3Xd, double>> scenes;
  scenes.emplace_back("sprayer 120k", gk::host::sample_surface(syn::sprayer(), 120000, 6), 0.9);
  scenes.emplace_back("sprayer 120k", gk::host::sample_surface(syn::sprayer(), 120000, 6), 0.98);
  scenes.emplace_back("mug 120k", gk::host::sample_surface(syn::mug(), 120000, 7), 0.9);
#ifdef GK_BUNNY_PLY
  if (std::filesystem::exists(GK_BUNNY_PLY))
    scenes.emplace_back("bunny 30k", gk::host::read_point_cloud(GK_BUNNY_PLY).points, 0.95);
#endif
  for (const auto& [name, pts, t] : scenes) {
    gk::host::DecomposeOptions o;
    o.gain = t;
    gk::host::BoxTree tree;
    const Times d = timed(std::max(3, runs / 2), [&] { tree = gk::host::decompose(pts, o); });
    std::printf("%-24s %8.2f %9.1f %9.1f %6zu %7zu\n", name.c_str(), t, 1e3 * d.wall, 1e3 * d.cpu,
                tree.boxes.size(), tree.leaves().size());
  }
  return 0;
}
