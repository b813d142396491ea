// bench_quality: cost of the grasp-wrench-space epsilon (L1, qhull) per grasp.
// Figures: median/p90 time per evaluate_grasp() (grasp-quality cost per grasp; budget 1 ms
// for epsilon with 4 contacts x 8 edges), epsilon only (nearest-facet refinement) and epsilon + volume
// (whole hull), per qhull method and a few contact/edge counts, on jaw-like grasps of a box: exactly
// symmetric (the degenerate worst case for qhull) and jittered (generic input).
// Run: bench_quality [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "host/grasp/grasp_planner.hpp"
#include "host/quality/grasp_quality.hpp"

namespace q = gk::host::quality;
using Eigen::Vector3d;

namespace {

// `contacts` contacts spread over the two x faces of a 0.1 x 0.06 x 0.04 m box, optionally jittered.
std::vector<q::Contact> grasp(int contacts, bool jitter, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<q::Contact> c;
  for (int i = 0; i < contacts; ++i) {
    const double side = (i % 2 == 0) ? 1.0 : -1.0;
    const double y = 0.02 * ((i / 2) % 2 == 0 ? 1.0 : -1.0) + (jitter ? 0.005 * u(rng) : 0.0);
    const double z = (i >= 4 ? 0.01 : 0.0) + (jitter ? 0.005 * u(rng) : 0.0);
    Vector3d n(-side, jitter ? 0.05 * u(rng) : 0.0, jitter ? 0.05 * u(rng) : 0.0);
    c.push_back({Vector3d(0.05 * side, y, z), n, 0.5});
  }
  return c;
}

void BM_Epsilon(benchmark::State& state) {
  const int contacts = static_cast<int>(state.range(0));
  q::QualityParams p;
  p.cone_edges = static_cast<int>(state.range(1));
  const q::HullMethod methods[] = {q::HullMethod::kAuto, q::HullMethod::kTriangulated,
                                   q::HullMethod::kJoggled};
  p.hull.method = methods[state.range(2)];
  const bool jitter = state.range(3) != 0;
  p.compute_volume = state.range(4) != 0;
  const q::ObjectFrame frame{Vector3d::Zero(), 0.0608};
  std::mt19937 rng(7);
  std::vector<std::vector<q::Contact>> grasps;
  for (int i = 0; i < 64; ++i) grasps.push_back(grasp(contacts, jitter, rng));
  size_t i = 0;
  int fc = 0;
  for (auto _ : state) {
    const auto g = q::evaluate_grasp(grasps[i++ % grasps.size()], frame, p);
    fc += g.force_closure ? 1 : 0;
    benchmark::DoNotOptimize(g.epsilon);
  }
  state.counters["force_closure"] = benchmark::Counter(fc, benchmark::Counter::kAvgIterations);
}

// Planner throughput (hypotheses per second): two leaf boxes, 48 hypotheses, every filter,
// GWS scoring and IK (8 restarts) on the survivors. Counter: hypotheses generated per second.
gk::host::Box leaf(gk::host::BoxId id, const Vector3d& c, const Vector3d& e) {
  gk::host::Box b;
  b.id = id;
  b.center = c;
  b.extents = e;
  gk::host::finish_box_geometry(b);
  return b;
}

void BM_PlanTwoBoxes(benchmark::State& state) {
  gk::host::BoxTree tree;
  tree.boxes = {leaf(0, Vector3d(0.5, 0.03, 0.04), Vector3d(0.06, 0.11, 0.08)),
                leaf(1, Vector3d(0.5, 0.0, 0.04), Vector3d(0.06, 0.05, 0.08)),
                leaf(2, Vector3d(0.5, 0.07, 0.02), Vector3d(0.03, 0.03, 0.04))};
  tree.boxes[0].leaf = false;
  tree.boxes[0].children = {1, 2};
  tree.root_id = 0;
  gk::host::grasp::PlannerConfig c;
  c.table_z = 0.0;
  c.enable(gk::host::grasp::FilterKind::kTask, state.range(0) != 0);
  size_t n = 0;
  for (auto _ : state) {
    const auto r = gk::host::grasp::plan_grasps(tree, c);
    n += r.hypotheses.size();
    benchmark::DoNotOptimize(r.ranking.data());
  }
  state.counters["hypotheses_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlanTwoBoxes)->ArgNames({"task_filter"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

// args: contacts, edges, hull method (0 = auto: Q0 then Qt then QJ, 1 = Qt, 2 = QJ),
//       jitter (0 = symmetric jaw grasp, 1 = generic), volume (0 = epsilon only, 1 = epsilon + volume)
BENCHMARK(BM_Epsilon)
    ->ArgNames({"contacts", "edges", "method", "jitter", "volume"})
    ->Args({4, 8, 0, 0, 0})
    ->Args({4, 8, 0, 1, 0})
    ->Args({4, 8, 1, 1, 0})
    ->Args({4, 8, 0, 0, 1})
    ->Args({4, 8, 0, 1, 1})
    ->Args({4, 8, 1, 1, 1})
    ->Args({4, 8, 2, 1, 1})
    ->Args({3, 8, 0, 1, 0})
    ->Args({6, 8, 0, 1, 0})
    ->Args({4, 4, 0, 1, 0})
    ->Args({4, 16, 0, 1, 0})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("p90", [](const std::vector<double>& v) {
      auto s = v;
      std::sort(s.begin(), s.end());
      return s[static_cast<size_t>(0.9 * static_cast<double>(s.size() - 1))];
    });

BENCHMARK_MAIN();
