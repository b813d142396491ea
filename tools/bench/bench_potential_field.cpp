// bench_potential_field: cost of the potential-field explorer (firmware/control).
//  - BM_FieldStep/N: PotentialField::step for 5 RCPs over N sources (3/4 attractors, 1/4 contact
//    repulsors), no contact this tick: the O(N x 5) block loop.
//  - BM_FieldStepInsert4/N: the same with all four fingertips inserting a new contact (nearest-contact
//    scan, column clearing, cubic charges): the worst tick.
//  - BM_FullTick/N: PotentialFieldController::step: UR5 + Allegro FK, stacked Jacobian, field, VMC (18x22
//    DLS), joint PD; 16 hand joints and 6 arm joints out.
//  - BM_ExplorationTicks: a 2000-step kinematic sphere exploration (contacts, consumption,
//    reconfigurations as they come), mean us per step.
// Each benchmark reports p50/p99/max of the per-call time (us) and the heap allocations counted by the
// allocation guard over a separate 10,000-call run (0 expected; -1 when built without the guard).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/control/potential_field.hpp"
#include "firmware/control/vmc.hpp"
#include "host/tactile/kinematic_explorer.hpp"
#ifdef GK_BENCH_ALLOC_GUARD
#include "support/alloc_counter/alloc_counter.hpp"
#endif

namespace {

using gk::fw::Vec3;
using Clock = std::chrono::steady_clock;

constexpr gk::DurationNs kPeriod = 3'000'000;

// Counts heap allocations made by f() (run n times) under the guard.
template <typename F>
double allocations(F&& f, int n = 10'000) {
#ifdef GK_BENCH_ALLOC_GUARD
  gk::AllocGuard guard;
  for (int i = 0; i < n; ++i) f(i);
  return static_cast<double>(guard.allocations());
#else
  (void)f;
  (void)n;
  return -1.0;
#endif
}

struct Percentiles {
  std::vector<double> us;
  void reserve(std::size_t n) { us.reserve(n); }
  void add(Clock::duration d) { us.push_back(std::chrono::duration<double, std::micro>(d).count()); }
  void report(benchmark::State& state) {
    if (us.empty()) return;
    std::sort(us.begin(), us.end());
    auto at = [&](double q) {
      return us[std::min(us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(us.size())))];
    };
    state.counters["p50_us"] = at(0.5);
    state.counters["p99_us"] = at(0.99);
    state.counters["max_us"] = us.back();
  }
};

gk::fw::PotentialFieldConfig bench_config() {
  gk::fw::PotentialFieldConfig c;
  c.unreachable_radius_m = 0.0;  // keep N constant whatever the observer does
  return c;
}

// A field with n sources: 3/4 attractors on a grid over a 15 cm box, 1/4 repulsors on a sphere.
void fill(gk::fw::PotentialField& f, std::size_t n) {
  (void)f.configure(bench_config());
  const std::size_t na = n - n / 4;
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(na))));
  std::size_t k = 0;
  for (int i = 0; i < side && k < na; ++i)
    for (int j = 0; j < side && k < na; ++j)
      for (int l = 0; l < side && k < na; ++l, ++k)
        (void)f.add_source(Vec3(0.425 + 0.15 * i / side, -0.075 + 0.15 * j / side, 0.075 + 0.15 * l / side),
                           1.0 / static_cast<double>(na), gk::fw::SourceKind::kGridAttractor);
  for (std::size_t r = 0; r < n / 4; ++r) {
    const double z = 1.0 - (2.0 * static_cast<double>(r) + 1.0) / static_cast<double>(n / 4);
    const double a = 2.39996 * static_cast<double>(r), s = std::sqrt(1 - z * z);
    (void)f.add_source(Vec3(0.5 + 0.05 * s * std::cos(a), 0.05 * s * std::sin(a), 0.15 + 0.05 * z), 0.002,
                       gk::fw::SourceKind::kContactRepulsor);
  }
  (void)f.start();
}

// RCPs on small circles above the object (moving: the observer never sees a stall).
gk::fw::PotentialFieldInputs rcps(std::uint64_t i) {
  gk::fw::PotentialFieldInputs in;
  const double a = 0.01 * static_cast<double>(i % 628);
  for (int k = 0; k < gk::fw::kRcpCount; ++k) {
    in.rcp[static_cast<std::size_t>(k)].position_m =
        Vec3(0.45 + 0.025 * k + 0.003 * std::cos(a), 0.003 * std::sin(a),
             0.26 + (k == gk::fw::kRcpTcp ? 0.08 : 0.0));
  }
  return in;
}

gk::Tick tick(std::uint64_t i) {
  gk::Tick t;
  t.period_ns = kPeriod;
  t.index = i;
  t.now_ns = static_cast<gk::TimeNs>(i) * kPeriod;
  return t;
}

void BM_FieldStep(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto field = std::make_unique<gk::fw::PotentialField>();
  fill(*field, n);
  Percentiles p;
  p.reserve(1 << 20);
  std::uint64_t i = 0;
  for (auto _ : state) {
    const auto in = rcps(i);
    const auto t0 = Clock::now();
    const auto out = field->step(tick(i), in);
    p.add(Clock::now() - t0);
    benchmark::DoNotOptimize(out);
    ++i;
  }
  if (field->source_count() != n) state.SkipWithError("source count changed");
  p.report(state);
  state.counters["sources"] = static_cast<double>(field->source_count());
  state.counters["allocs"] = allocations([&](int k) {
    const auto out =
        field->step(tick(i + static_cast<std::uint64_t>(k)), rcps(i + static_cast<std::uint64_t>(k)));
    benchmark::DoNotOptimize(out);
  });
}
BENCHMARK(BM_FieldStep)->RangeMultiplier(2)->Range(256, 8192)->Unit(benchmark::kMicrosecond);

void BM_FieldStepInsert4(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto field = std::make_unique<gk::fw::PotentialField>();
  Percentiles p;
  p.reserve(1 << 20);
  std::uint64_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fill(*field, n);
    gk::fw::PotentialFieldInputs in = rcps(i);
    for (int k = 0; k < gk::fw::kRcpFingertips; ++k) {
      auto& r = in.rcp[static_cast<std::size_t>(k)];
      r.contact = true;
      r.contact_point_m = r.position_m - Vec3(0, 0, 0.014);
      r.contact_normal = Vec3::UnitZ();
    }
    state.ResumeTiming();
    const auto t0 = Clock::now();
    const auto out = field->step(tick(i), in);
    p.add(Clock::now() - t0);
    benchmark::DoNotOptimize(out);
    ++i;
  }
  p.report(state);
}
BENCHMARK(BM_FieldStepInsert4)->Arg(1024)->Arg(4096)->Arg(8192)->Unit(benchmark::kMicrosecond);

gk::fw::JointVec arm_q() {
  gk::fw::JointVec q;
  q << 0.3, -1.3, 1.6, -1.9, -1.57, 0.2;
  return q;
}

void BM_FullTick(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto ctl = std::make_unique<gk::fw::PotentialFieldController>();
  gk::fw::PotentialFieldControllerConfig c;
  c.field = bench_config();
  (void)ctl->configure(c);
  fill(ctl->field(), n);
  gk::fw::PotentialFieldControllerInputs in;
  in.arm_q = arm_q();
  in.hand_q << 0.05, 0.5, 0.6, 0.5, 0.0, 0.6, 0.5, 0.4, -0.05, 0.5, 0.6, 0.5, 0.9, 0.5, 0.4, 0.5;
  Percentiles p;
  p.reserve(1 << 20);
  std::uint64_t i = 0;
  for (auto _ : state) {
    in.arm_q(0) = 0.3 + 0.01 * std::sin(0.01 * static_cast<double>(i));
    const auto t0 = Clock::now();
    const auto out = ctl->step(tick(i), in);
    p.add(Clock::now() - t0);
    benchmark::DoNotOptimize(out);
    ++i;
  }
  p.report(state);
  state.counters["sources"] = static_cast<double>(ctl->field().source_count());
  state.counters["allocs"] = allocations([&](int k) {
    in.arm_q(0) = 0.3 + 0.01 * std::sin(0.01 * k);
    const auto out = ctl->step(tick(i + static_cast<std::uint64_t>(k)), in);
    benchmark::DoNotOptimize(out);
  });
}
BENCHMARK(BM_FullTick)->Arg(1024)->Arg(4096)->Arg(8192)->Unit(benchmark::kMicrosecond);

// The VMC solve alone (FK + Jacobian + DLS), for the split of the full tick.
void BM_VmcSolve(benchmark::State& state) {
  const gk::fw::Vmc vmc;
  gk::fw::HandJointVec qh;
  qh << 0.05, 0.5, 0.6, 0.5, 0.0, 0.6, 0.5, 0.4, -0.05, 0.5, 0.6, 0.5, 0.9, 0.5, 0.4, 0.5;
  gk::fw::RcpKinematics k;
  gk::fw::VmcCommand cmd;
  for (int r = 0; r < gk::fw::kRcpCount; ++r)
    cmd.rcp_velocity_m_s[static_cast<std::size_t>(r)] = Vec3(0.01, -0.005, 0.002 * r);
  for (auto _ : state) {
    vmc.kinematics(arm_q(), qh, &k);
    const auto s = vmc.solve(k, arm_q(), qh, cmd, 0.003);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_VmcSolve)->Unit(benchmark::kMicrosecond);

// A whole 2000-step kinematic sphere exploration (host supervisor off): field steps with contacts,
// consumption and reconfigurations as they come, plus the trivial point kinematics; us per step.
void BM_ExplorationTicks(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    auto cfg = gk::host::table_scene(gk::host::ImplicitObject::Kind::kSphere);
    cfg.supervisor = false;  // the qhull runs are host work, not the tick
    gk::host::KinematicExplorer ex(cfg);
    (void)ex.start();
    state.ResumeTiming();
    const auto t0 = Clock::now();
    ex.run(2000);
    const auto dt = Clock::now() - t0;
    state.SetIterationTime(std::chrono::duration<double>(dt).count());
    state.counters["contacts"] = static_cast<double>(ex.field().contact_count());
    state.counters["us_per_step"] = std::chrono::duration<double, std::micro>(dt).count() / 2000.0;
  }
}
BENCHMARK(BM_ExplorationTicks)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
