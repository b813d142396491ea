// bench_stability: stability of box decompositions under noise and point removal, for fit-and-split
// (host/decomposition) and a face-parallel halving baseline.
//
//   bench_stability [--out docs/stability.md] [--trials 5] [--points 3000] [--gain 0.95] [--quick]
//
// For each object (synthetic box, cylinder, sprayer-like, mug-like; surface samples from
// host/perception) the clean cloud is decomposed once per method; every perturbed cloud (19 Gaussian
// noise levels, 14 random point-removal levels, `trials` seeds each) is decomposed again and compared
// with the clean decomposition of the same method:
//   V = sum of leaf volumes / root volume of the clean decomposition          (dimensionless)
//   D = sum over leaves of |leaf centre - cloud centroid| / clean root diagonal (dimensionless)
//   similar  <=>  |D - D_clean| <= 0.1  and  |V - V_clean| <= 0.9   (similarity thresholds)
// The table gives the percentage of similar decompositions per level. See docs/stability.md for the
// normalisation choice. Deterministic (fixed seeds). A benchmark, not a test: it reports figures.
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "host/decomposition/fit_and_split.hpp"
#include "host/decomposition/mvbb.hpp"
#include "host/decomposition/split_gain.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/random.hpp"
#include "host/perception/synthetic.hpp"

namespace {

using Eigen::Matrix3Xd;
using Eigen::Vector3d;

struct Leaf {
  Vector3d center;
  double volume;
};

struct Decomposition {
  std::vector<Leaf> leaves;
  double root_volume = 0.0;
  double root_diagonal = 0.0;
  Vector3d centroid = Vector3d::Zero();
};

struct Params {
  double gain = 0.95;  // middle of the usual 0.90..0.98; at 0.90 the sprayer stays one box
  std::size_t min_points = 50;
  int max_depth = 10;
};

Decomposition fit_and_split(const Matrix3Xd& cloud, const Params& p) {
  gk::host::DecomposeOptions o;
  o.gain = p.gain;
  o.min_points = p.min_points;
  o.max_depth = p.max_depth;
  o.faces.projections = false;
  const gk::host::BoxTree tree = gk::host::decompose(cloud, o);
  Decomposition d;
  for (auto id : tree.leaves()) d.leaves.push_back({tree.box(id).center, tree.box(id).volume});
  d.root_volume = tree.root().volume;
  d.root_diagonal = tree.root().extents.norm();
  d.centroid = cloud.rowwise().mean();
  return d;
}

// Baseline: halve a box at its centre, perpendicular to its longest axis (a face-parallel cut), fit
// MVBBs to the halves, and accept with the same gain test and breadth-first order as fit-and-split.
Decomposition halving(const Matrix3Xd& cloud, const Params& p) {
  struct Node {
    gk::host::OrientedBox box;
    std::vector<Eigen::Index> idx;
    int depth;
  };
  auto gather = [&](const std::vector<Eigen::Index>& idx) {
    Matrix3Xd m(3, static_cast<Eigen::Index>(idx.size()));
    for (size_t i = 0; i < idx.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = cloud.col(idx[i]);
    return m;
  };
  std::vector<Eigen::Index> all(static_cast<size_t>(cloud.cols()));
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) all[static_cast<size_t>(i)] = i;
  Decomposition d;
  const auto root = gk::host::minimum_volume_box(cloud);
  d.root_volume = root.volume();
  d.root_diagonal = root.extents.norm();
  d.centroid = cloud.rowwise().mean();
  double frontier = root.volume();
  std::deque<Node> queue;
  queue.push_back({root, all, 0});
  while (!queue.empty()) {
    Node n = std::move(queue.front());
    queue.pop_front();
    bool split = false;
    if (n.depth < p.max_depth && n.idx.size() >= 2 * p.min_points) {
      Eigen::Index k = 0;
      n.box.extents.maxCoeff(&k);
      const Vector3d axis = n.box.axes.row(k).transpose();
      std::vector<Eigen::Index> a, b;
      for (auto i : n.idx) ((cloud.col(i) - n.box.center).dot(axis) < 0.0 ? a : b).push_back(i);
      std::vector<Node> kids;
      double kids_volume = 0.0;
      for (auto* half : {&a, &b}) {
        if (half->size() < p.min_points) continue;  // dropped half: volume 0
        const auto box = gk::host::minimum_volume_box(gather(*half));
        kids_volume += box.volume();
        kids.push_back({box, std::move(*half), n.depth + 1});
      }
      const double theta = gk::host::split_gain(n.box.volume(), kids_volume, frontier - n.box.volume());
      if (theta < p.gain && !kids.empty()) {
        split = true;
        frontier += kids_volume - n.box.volume();
        for (auto& kid : kids) queue.push_back(std::move(kid));
      }
    }
    if (!split) d.leaves.push_back({n.box.center, n.box.volume()});
  }
  return d;
}

struct Measure {
  double v = 0.0;
  double d = 0.0;
};

Measure measure(const Decomposition& x, const Decomposition& clean) {
  Measure m;
  for (const auto& l : x.leaves) {
    m.v += l.volume;
    m.d += (l.center - x.centroid).norm();
  }
  m.v /= clean.root_volume;
  m.d /= clean.root_diagonal;
  return m;
}

Matrix3Xd with_noise(const Matrix3Xd& c, double sigma, std::uint64_t seed) {
  gk::host::Rng rng(seed);
  Matrix3Xd out = c;
  for (Eigen::Index i = 0; i < out.cols(); ++i)
    for (int k = 0; k < 3; ++k) out(k, i) += sigma * rng.normal();
  return out;
}

Matrix3Xd with_removal(const Matrix3Xd& c, double fraction, std::uint64_t seed) {
  gk::host::Rng rng(seed);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < c.cols(); ++i) {
    if (rng.uniform() >= fraction) keep.push_back(i);
  }
  Matrix3Xd out(3, static_cast<Eigen::Index>(keep.size()));
  for (size_t i = 0; i < keep.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = c.col(keep[i]);
  return out;
}

struct Object {
  std::string name;
  Matrix3Xd cloud;
};

struct Method {
  std::string name;
  Decomposition (*run)(const Matrix3Xd&, const Params&);
};

struct Cell {
  int similar = 0, d_ok = 0, v_ok = 0, total = 0;
  double leaves = 0.0;
  double pct() const { return total ? 100.0 * similar / total : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_stability: decomposition stability under noise and point removal (Table I style)"};
  std::string out_path;
  int trials = 5;  // ~80 s CPU for the full table
  std::size_t points = 3000;
  Params params;
  double d_threshold = 0.1;
  double v_threshold = 0.9;
  double noise_step = 0.0025;
  double removal_step = 0.05;
  bool quick = false;
  app.add_option("--out", out_path, "Write the Markdown report here (e.g. docs/stability.md)");
  app.add_option("--trials", trials, "Perturbed clouds per level and object")->capture_default_str();
  app.add_option("--points", points, "Surface samples per object")->capture_default_str();
  app.add_option("--gain", params.gain, "Gain threshold t of both methods")->capture_default_str();
  app.add_option("--min-points", params.min_points, "Minimum points per box")->capture_default_str();
  app.add_option("--d-threshold", d_threshold, "Similarity threshold on D")->capture_default_str();
  app.add_option("--v-threshold", v_threshold, "Similarity threshold on V")->capture_default_str();
  app.add_option("--noise-step", noise_step, "Noise sigma per level, fraction of the root diagonal")
      ->capture_default_str();
  app.add_option("--removal-step", removal_step, "Removed fraction per level")->capture_default_str();
  app.add_flag("--quick", quick, "3 noise and 3 removal levels, 2 trials (smoke run)");
  CLI11_PARSE(app, argc, argv);
  if (trials < 1 || points < 200 || !(params.gain > 0.0 && params.gain <= 1.0)) {
    std::fprintf(stderr, "bench_stability: --trials >= 1, --points >= 200, --gain in (0, 1]\n");
    return 2;
  }
  const int noise_levels = quick ? 3 : 19;
  const int removal_levels = quick ? 3 : 14;
  if (quick) trials = std::min(trials, 2);

  namespace syn = gk::host::synthetic;
  std::vector<Object> objects;
  objects.push_back({"box", gk::host::sample_surface(syn::box({0.10, 0.06, 0.04}), points, 11)});
  objects.push_back({"cylinder", gk::host::sample_surface(syn::cylinder(0.035, 0.12), points, 12)});
  objects.push_back({"sprayer", gk::host::sample_surface(syn::sprayer(), points, 13)});
  objects.push_back({"mug", gk::host::sample_surface(syn::mug(), points, 14)});
  const std::vector<Method> methods = {{"fit-and-split", fit_and_split}, {"halving", halving}};

  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  // results[level row][object][method]; rows: noise levels then removal levels.
  const int rows = noise_levels + removal_levels;
  std::vector<std::vector<std::vector<Cell>>> cells(
      static_cast<size_t>(rows),
      std::vector<std::vector<Cell>>(objects.size(), std::vector<Cell>(methods.size())));
  std::vector<std::vector<size_t>> clean_leaves(objects.size(), std::vector<size_t>(methods.size()));
  long decompositions = 0;
  for (size_t o = 0; o < objects.size(); ++o) {
    for (size_t m = 0; m < methods.size(); ++m) {
      const Decomposition clean = methods[m].run(objects[o].cloud, params);
      clean_leaves[o][m] = clean.leaves.size();
      const Measure c = measure(clean, clean);
      ++decompositions;
      for (int r = 0; r < rows; ++r) {
        Cell& cell = cells[static_cast<size_t>(r)][o][m];
        for (int t = 0; t < trials; ++t) {
          const std::uint64_t seed =
              1000003ULL * (o + 1) + 7919ULL * static_cast<std::uint64_t>(r) + static_cast<std::uint64_t>(t);
          const Matrix3Xd cloud =
              r < noise_levels
                  ? with_noise(objects[o].cloud, (r + 1) * noise_step * clean.root_diagonal, seed)
                  : with_removal(objects[o].cloud, (r - noise_levels + 1) * removal_step, seed);
          const Decomposition x = methods[m].run(cloud, params);
          ++decompositions;
          const Measure k = measure(x, clean);
          const bool d_ok = std::abs(k.d - c.d) <= d_threshold;
          const bool v_ok = std::abs(k.v - c.v) <= v_threshold;
          cell.d_ok += d_ok;
          cell.v_ok += v_ok;
          cell.similar += d_ok && v_ok;
          ++cell.total;
          cell.leaves += static_cast<double>(x.leaves.size());
        }
        cell.leaves /= cell.total;
      }
      std::fprintf(stderr, "%s / %s: %zu clean leaves done\n", objects[o].name.c_str(),
                   methods[m].name.c_str(), clean_leaves[o][m]);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;

  std::ostringstream md;
  md << "# Decomposition stability (generated)\n\n"
     << "Generated by `bench_stability" << (quick ? " --quick" : "")
     << " --out docs/stability.md` (tools/bench/bench_stability.cpp); "
     << "do not edit by hand. Stability of box decompositions under noise and point removal.\n\n"
     << "- Objects: synthetic meshes from host/perception (`synthetic::box` 0.10 x 0.06 x 0.04 m, `cylinder` "
        "r 0.035 h 0.12 m, "
     << "`sprayer`, `mug`), " << points << " area-uniform surface samples each.\n"
     << "- Methods: **fit-and-split** (`host/decomposition` `decompose()`) and **halving** "
        "(baseline: cut a box in "
     << "half perpendicular to its longest axis, MVBBs of the halves, same gain test and breadth-first "
        "order). "
     << "Gain t = " << params.gain << ", min points " << params.min_points << ", max depth "
     << params.max_depth << ".\n"
     << "- Perturbations: " << noise_levels << " Gaussian noise levels, sigma = k x " << noise_step
     << " x the clean root-box diagonal (k = 1.." << noise_levels << "), and " << removal_levels
     << " point-removal levels, each point removed with probability k x " << removal_step << " (k = 1.."
     << removal_levels << "); " << trials << " seeds per level.\n"
     << "- Similar to the clean decomposition of the same method when |D - D0| <= " << d_threshold
     << " and |V - V0| <= " << v_threshold
     << ", with V = sum of leaf volumes / clean root volume and D = sum over leaves of |leaf centre - "
     << "cloud centroid| / clean root diagonal (both dimensionless; see docs/grasp-planning.md, section "
        "\"Stability criterion\").\n"
     << "- Cells: % similar (mean number of leaves). Clean leaves: ";
  for (size_t o = 0; o < objects.size(); ++o) {
    md << objects[o].name << " " << clean_leaves[o][0] << " / " << clean_leaves[o][1]
       << (o + 1 < objects.size() ? ", " : "");
  }
  md << " (fit-and-split / halving).\n\n";
  md << "| level |";
  for (const auto& ob : objects) md << " " << ob.name << " F&S | " << ob.name << " halving |";
  md << "\n|---|";
  for (size_t i = 0; i < objects.size() * 2; ++i) md << "---|";
  md << "\n";
  char buf[64];
  for (int r = 0; r < rows; ++r) {
    if (r < noise_levels) {
      std::snprintf(buf, sizeof buf, "noise %.2f%%", 100.0 * (r + 1) * noise_step);
    } else {
      std::snprintf(buf, sizeof buf, "removal %d%%",
                    static_cast<int>(std::lround(100.0 * (r - noise_levels + 1) * removal_step)));
    }
    md << "| " << buf << " |";
    for (size_t o = 0; o < objects.size(); ++o) {
      for (size_t m = 0; m < methods.size(); ++m) {
        const Cell& c = cells[static_cast<size_t>(r)][o][m];
        std::snprintf(buf, sizeof buf, " %.0f (%.1f) |", c.pct(), c.leaves);
        md << buf;
      }
    }
    md << "\n";
  }
  // Summary: mean % over noise levels and over removal levels, and which criterion failed.
  md << "\n## Summary\n\n| object | method | noise: similar % | removal: similar % | D within 0.1 % | V "
        "within 0.9 % |\n"
     << "|---|---|---|---|---|---|\n";
  for (size_t o = 0; o < objects.size(); ++o) {
    for (size_t m = 0; m < methods.size(); ++m) {
      int sn = 0, tn = 0, sr = 0, tr = 0, d = 0, v = 0, all = 0;
      for (int r = 0; r < rows; ++r) {
        const Cell& c = cells[static_cast<size_t>(r)][o][m];
        (r < noise_levels ? sn : sr) += c.similar;
        (r < noise_levels ? tn : tr) += c.total;
        d += c.d_ok;
        v += c.v_ok;
        all += c.total;
      }
      std::snprintf(buf, sizeof buf, "| %.1f | %.1f | %.1f | %.1f |", 100.0 * sn / tn, 100.0 * sr / tr,
                    100.0 * d / all, 100.0 * v / all);
      md << "| " << objects[o].name << " | " << methods[m].name << " " << buf << "\n";
    }
  }
  std::snprintf(buf, sizeof buf, "%.0f s CPU (%.0f s wall)", cpu_seconds, seconds);
  md << "\n" << decompositions << " decompositions in " << buf << ", Release, single-threaded.\n";
  const std::string text = md.str();
  if (out_path.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
  } else {
    std::ofstream f(out_path);
    if (!f || !(f << text)) {
      std::fprintf(stderr, "bench_stability: cannot write %s\n", out_path.c_str());
      return 1;
    }
    std::fprintf(stderr, "wrote %s (%ld decompositions, %.1f s)\n", out_path.c_str(), decompositions,
                 seconds);
  }
  return 0;
}
