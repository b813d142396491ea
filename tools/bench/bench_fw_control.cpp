// bench_fw_control: cost per step of firmware/control, in microseconds.
//   IK solves (warm-started as in a trajectory tick, cold from a fixed seed, unreachable worst case),
//   trajectory steps (joint and Cartesian moves, and the tick that starts a validated Cartesian move),
//   single-module steps, and a whole control-cell tick (safety + sequencer + trajectory + force-stop +
//   collision) during a grasp sequence, with p50/p99/max of the per-tick cost as counters.
// Figures, not tests: run `bench_fw_control --benchmark_min_time=1s` on a quiet machine.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

#include "firmware/control/collision_detector.hpp"
#include "firmware/control/force_stop.hpp"
#include "firmware/control/grasp_sequencer.hpp"
#include "firmware/control/ik_dls.hpp"
#include "firmware/control/safety_supervisor.hpp"
#include "firmware/control/trajectory.hpp"

namespace {

using namespace gk;
using namespace gk::fw;

constexpr double kPi = 3.14159265358979323846;
constexpr DurationNs kPeriod = ms(1);

struct Lcg {
  std::uint64_t s = 0x853C49E6748FEA9Bull;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};

JointVec home() {
  JointVec q;
  q << 0.0, -1.2, 1.5, -1.9, -1.5708, 0.0;
  return q;
}

JointVec random_q(Lcg& rng) {
  JointVec q;
  for (int i = 0; i < kNumJoints; ++i) q(i) = rng.uniform(-kPi, kPi);
  q(2) = rng.uniform(0.4, 2.5);
  q(4) = rng.uniform(0.4, 2.7) * (rng.uniform(0, 1) < 0.5 ? -1 : 1);
  return q;
}

struct IkCase {
  Pose target;
  JointVec seed;
};

std::vector<IkCase> ik_cases(double seed_noise, bool from_home) {
  const ArmKinematics kin;
  Lcg rng;
  std::vector<IkCase> v(256);
  for (IkCase& c : v) {
    const JointVec q = random_q(rng);
    c.target = kin.forward_pose(q);
    c.seed = q;
    for (int i = 0; i < kNumJoints; ++i) c.seed(i) += rng.uniform(-seed_noise, seed_noise);
    if (from_home) c.seed = home();
  }
  return v;
}

void report_iterations(benchmark::State& state, std::uint64_t iterations, std::uint64_t solves) {
  state.counters["iters/solve"] = static_cast<double>(iterations) / static_cast<double>(solves);
}

// Solves the cases round robin, one per iteration; reports iterations per solve and the converged share.
void solve_cases(benchmark::State& state, const IkDls& ik, const std::vector<IkCase>& cases) {
  std::size_t k = 0;
  std::uint64_t it = 0, n = 0, ok = 0;
  for (auto _ : state) {
    const IkCase& c = cases[k++ % cases.size()];
    const IkResult r = ik.solve(c.target, c.seed);
    benchmark::DoNotOptimize(r);
    it += r.iterations;
    ok += r.status == Status::kOk;
    ++n;
  }
  report_iterations(state, it, n);
  state.counters["converged%"] = 100.0 * static_cast<double>(ok) / static_cast<double>(n);
}

// A per-tick IK solve on a Cartesian path: 1 ms worth of motion from the previous solution.
void BM_IkSolveWarm1ms(benchmark::State& state) {
  const IkDls ik;
  solve_cases(state, ik, ik_cases(0.003, false));
}
BENCHMARK(BM_IkSolveWarm1ms)->Unit(benchmark::kMicrosecond);

void BM_IkSolveWarm0p3rad(benchmark::State& state) {
  const IkDls ik;
  solve_cases(state, ik, ik_cases(0.3, false));
}
BENCHMARK(BM_IkSolveWarm0p3rad)->Unit(benchmark::kMicrosecond);

// Arg: restarts.
void BM_IkSolveColdFromHome(benchmark::State& state) {
  IkConfig c;
  c.restarts = static_cast<int>(state.range(0));
  const IkDls ik(c);
  solve_cases(state, ik, ik_cases(0.0, true));
}
BENCHMARK(BM_IkSolveColdFromHome)->Arg(0)->Arg(kIkMaxRestarts)->Unit(benchmark::kMicrosecond);

// Worst case: an unreachable target with every restart (stall detection ends each attempt).
void BM_IkSolveUnreachable(benchmark::State& state) {
  IkConfig c;
  c.restarts = kIkMaxRestarts;
  const IkDls ik(c);
  Pose far;
  far.position = Vec3(1.5, 0.3, 0.4);
  std::uint64_t it = 0, n = 0;
  for (auto _ : state) {
    const IkResult r = ik.solve(far, home());
    benchmark::DoNotOptimize(r);
    it += r.iterations;
    ++n;
  }
  report_iterations(state, it, n);
}
BENCHMARK(BM_IkSolveUnreachable)->Unit(benchmark::kMicrosecond);

// Trajectory steady-state steps. Arg 0: joint move, 1: Cartesian move. The move is restarted when it ends
// (that tick is included; see BM_TrajectoryCartesianStart for its cost alone).
void BM_TrajectoryStep(benchmark::State& state) {
  const bool cartesian = state.range(0) == 1;
  Trajectory traj;
  Tick tick{0, kPeriod, 0};
  TrajectoryInput in;
  in.q_measured = home();
  in.q_measured_valid = true;
  TrajectoryOutput out = traj.step(tick, in);
  const Pose p0 = out.tcp_target;
  std::uint32_t id = 0;
  bool forward = true;
  for (auto _ : state) {
    if (out.phase == TrajectoryPhase::kHolding) {
      in.request.id = ++id;
      if (cartesian) {
        in.request.kind = ArmMotionKind::kCartesianMove;
        in.request.pose_goal = p0;
        if (forward) in.request.pose_goal.position += Vec3(0.1, 0.05, -0.1);
      } else {
        in.request.kind = ArmMotionKind::kJointMove;
        in.request.joint_goal = home();
        if (forward) in.request.joint_goal += JointVec::Constant(0.5);
      }
      forward = !forward;
    }
    tick.now_ns += kPeriod;
    out = traj.step(tick, in);
    benchmark::DoNotOptimize(out);
  }
  state.counters["moves"] = static_cast<double>(id);
}
BENCHMARK(BM_TrajectoryStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The tick that accepts a Cartesian move: validation_samples chained IK solves.
void BM_TrajectoryCartesianStart(benchmark::State& state) {
  Trajectory traj;
  Tick tick{0, kPeriod, 0};
  TrajectoryInput in;
  in.q_measured = home();
  in.q_measured_valid = true;
  const TrajectoryOutput out0 = traj.step(tick, in);
  std::uint32_t id = 0;
  std::uint64_t accepted = 0;
  for (auto _ : state) {
    state.PauseTiming();
    traj = Trajectory();
    in.request = ArmMotionRequest{};
    (void)traj.step(tick, in);
    in.request.id = ++id;
    in.request.kind = ArmMotionKind::kCartesianMove;
    in.request.pose_goal = out0.tcp_target;
    in.request.pose_goal.position += Vec3(0.1, 0.05, -0.1);
    state.ResumeTiming();
    const TrajectoryOutput o = traj.step(tick, in);
    benchmark::DoNotOptimize(o);
    accepted += o.request_state == RequestState::kActive;
  }
  state.counters["accepted%"] = 100.0 * static_cast<double>(accepted) / static_cast<double>(id);
}
BENCHMARK(BM_TrajectoryCartesianStart)->Unit(benchmark::kMicrosecond);

void BM_ForceStopStep(benchmark::State& state) {
  ForceStop fs;
  Tick tick{0, kPeriod, 0};
  ForceStopInput in;
  in.valid = true;
  in.opening_m = 0.05;
  in.force_n = 0.0;
  in.command = ForceStopCommand{1, ForceStopCommandKind::kGrasp, 0.0, 50.0, RecheckStage::kAfterLift};
  double opening = 0.05;
  for (auto _ : state) {
    opening = opening > 0.02 ? opening - 5e-5 : 0.05;  // keeps closing; restarts the grasp at 20 mm
    in.opening_m = opening;
    if (opening == 0.05) ++in.command.id;
    tick.now_ns += kPeriod;
    benchmark::DoNotOptimize(fs.step(tick, in));
  }
}
BENCHMARK(BM_ForceStopStep)->Unit(benchmark::kMicrosecond);

void BM_CollisionStep(benchmark::State& state) {
  CollisionDetector det;
  Tick tick{0, kPeriod, 0};
  CollisionInput in;
  in.valid = true;
  in.armed = true;
  in.tare_request_id = 1;
  in.force_n = Vec3(1, 2, 3);
  for (auto _ : state) {
    tick.now_ns += kPeriod;
    benchmark::DoNotOptimize(det.step(tick, in));
  }
}
BENCHMARK(BM_CollisionStep)->Unit(benchmark::kMicrosecond);

void BM_SafetyStep(benchmark::State& state) {
  SafetyConfig c;
  for (int i = 0; i < kMaxWatchedDevices; ++i)
    c.devices[static_cast<std::size_t>(i)] = {true, DeviceRole::kOther, 0.1};
  SafetySupervisor sup(c);
  Tick tick{0, kPeriod, 0};
  SafetyInput in;
  in.joints_valid = true;
  in.ft_valid = true;
  in.arm_at_rest = true;
  in.q = home();
  for (auto _ : state) {
    tick.now_ns += kPeriod;
    for (auto& d : in.devices) d = DeviceHeartbeat{true, tick.now_ns};
    in.host = DeviceHeartbeat{true, tick.now_ns};
    benchmark::DoNotOptimize(sup.step(tick, in));
  }
}
BENCHMARK(BM_SafetyStep)->Unit(benchmark::kMicrosecond);

// ---- A whole control cell, wired the way a runtime shell would, on an ideal plant ----

ArmKinematicsConfig kinematics_with_tool() {
  ArmKinematicsConfig k = ArmKinematicsConfig::ur5();
  k.tool(2, 3) = 0.15;
  return k;
}

struct Cell {
  SafetySupervisor safety;
  GraspSequencer seq;
  Trajectory traj;
  ForceStop gripper;
  CollisionDetector collision;
  Tick tick{0, kPeriod, 0};
  JointVec q = home();
  double opening = 0.02, virtual_pos = 0.02, force = 0.0;
  SafetyOutput s_out;
  SequencerOutput q_out;
  TrajectoryOutput t_out;
  ForceStopOutput g_out;
  CollisionOutput c_out;
  SequencerInput s_in;
  GraspCommand cmd;

  static SafetyConfig safety_config() {
    SafetyConfig c;
    c.host_watchdog_enabled = false;
    c.require_reset_at_start = false;
    return c;
  }
  static TrajectoryConfig trajectory_config() {
    TrajectoryConfig c;
    c.ik.kinematics = kinematics_with_tool();
    return c;
  }
  static SequencerConfig sequencer_config() {
    SequencerConfig c;
    c.ik.kinematics = kinematics_with_tool();
    return c;
  }
  Cell() : safety(safety_config()), seq(sequencer_config()), traj(trajectory_config()) {
    JointVec qg;
    qg << 0.3, -1.3, 1.9, -2.17, -1.5708, 0.0;
    cmd.grasp = ArmKinematics(kinematics_with_tool()).forward_pose(qg);
    cmd.approach_dir = cmd.grasp.orientation.toRotationMatrix().col(2);
    cmd.pre_grasp = cmd.grasp;
    cmd.pre_grasp.position -= 0.1 * cmd.approach_dir;
    cmd.opening_width_m = 0.05;
    cmd.force_limit_n = 40.0;
    for (int k = 0; k < 5; ++k) tick_once();
  }
  // One tick of every module (what the benchmark times) plus the ideal plant.
  void control_tick() {
    SafetyInput si;
    si.q = q;
    si.joints_valid = true;
    si.arm_at_rest = t_out.phase == TrajectoryPhase::kHolding;
    si.ft_force_n = c_out.force_n;
    si.ft_valid = c_out.tared;
    s_out = safety.step(tick, si);
    s_in.command = cmd;
    s_in.safety_allow_motion = s_out.allow_motion;
    s_in.trajectory = t_out;
    s_in.gripper = g_out;
    s_in.collision = c_out;
    q_out = seq.step(tick, s_in);
    TrajectoryInput ti;
    ti.request = q_out.arm;
    ti.q_measured = q;
    ti.q_measured_valid = true;
    ti.stop = s_out.stop_request;
    t_out = traj.step(tick, ti);
    ForceStopInput gi;
    gi.command = q_out.gripper;
    gi.opening_m = opening;
    gi.force_n = force;
    gi.valid = true;
    g_out = gripper.step(tick, gi);
    CollisionInput ci;
    ci.force_n = Vec3(0.0, 0.0, -9.0);
    ci.valid = true;
    ci.armed = q_out.collision.armed;
    ci.tare_request_id = q_out.collision.tare_request_id;
    ci.clear = q_out.collision.clear;
    c_out = collision.step(tick, ci);
  }
  void plant() {
    const double dt = tick.dt_s();
    if (t_out.valid) q = t_out.q_target;
    const GripperIntent& g = g_out.intent;
    if (g.kind == GripperIntentKind::kMoveGrip) {
      virtual_pos = std::max(virtual_pos - g.speed_m_s * dt, 0.03 - g.force_limit_n / 20000.0);
      opening = std::max(virtual_pos, 0.03);
      force = virtual_pos < 0.03 ? 20000.0 * (0.03 - virtual_pos) : 0.0;
    } else if (g.kind == GripperIntentKind::kOpen) {
      force = 0.0;
      opening = virtual_pos = std::min(opening + g.speed_m_s * dt, g.width_m);
    }
    tick.now_ns += kPeriod;
    ++tick.index;
  }
  void tick_once() {
    control_tick();
    plant();
  }
};

// Arg 0: every module of the cell, timed per tick through complete grasp sequences (a new command whenever
// one ends). Counters: p50/p99/max of single ticks (steady_clock; includes clock overhead, ~20 ns).
void BM_CellTick(benchmark::State& state) {
  Cell cell;
  std::uint32_t id = 0;
  std::vector<double> samples;
  samples.reserve(1 << 20);
  std::uint64_t grasps = 0, successes = 0;
  for (auto _ : state) {
    if (cell.q_out.phase == SequencerPhase::kIdle || cell.q_out.phase == SequencerPhase::kDone ||
        cell.q_out.outcome == GraspOutcome::kRejected) {
      if (cell.q_out.outcome == GraspOutcome::kStable) ++successes;
      cell.cmd.id = ++id;
      ++grasps;
    }
    const auto t0 = std::chrono::steady_clock::now();
    cell.control_tick();
    const auto t1 = std::chrono::steady_clock::now();
    if (samples.size() < samples.capacity())
      samples.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    state.PauseTiming();
    cell.plant();
    state.ResumeTiming();
  }
  std::sort(samples.begin(), samples.end());
  if (!samples.empty()) {
    state.counters["p50_us"] = samples[samples.size() / 2];
    state.counters["p99_us"] = samples[samples.size() * 99 / 100];
    state.counters["max_us"] = samples.back();
  }
  state.counters["grasps"] = static_cast<double>(grasps);
  state.counters["successes"] = static_cast<double>(successes);
}
BENCHMARK(BM_CellTick)->Unit(benchmark::kMicrosecond)->Iterations(60000);

// Sequencer + force-stop + safety only (no trajectory IK, no collision), timed the same way.
void BM_SequencerForceStopSafetyTick(benchmark::State& state) {
  Cell cell;
  std::uint32_t id = 0;
  for (auto _ : state) {
    if (cell.q_out.phase == SequencerPhase::kIdle || cell.q_out.phase == SequencerPhase::kDone ||
        cell.q_out.outcome == GraspOutcome::kRejected) {
      cell.cmd.id = ++id;
    }
    SafetyInput si;
    si.q = cell.q;
    si.joints_valid = true;
    si.arm_at_rest = cell.t_out.phase == TrajectoryPhase::kHolding;
    si.ft_force_n = cell.c_out.force_n;
    si.ft_valid = cell.c_out.tared;
    cell.s_out = cell.safety.step(cell.tick, si);
    cell.s_in.command = cell.cmd;
    cell.s_in.safety_allow_motion = cell.s_out.allow_motion;
    cell.s_in.trajectory = cell.t_out;
    cell.s_in.gripper = cell.g_out;
    cell.s_in.collision = cell.c_out;
    cell.q_out = cell.seq.step(cell.tick, cell.s_in);
    ForceStopInput gi;
    gi.command = cell.q_out.gripper;
    gi.opening_m = cell.opening;
    gi.force_n = cell.force;
    gi.valid = true;
    cell.g_out = cell.gripper.step(cell.tick, gi);
    benchmark::DoNotOptimize(cell.g_out);
    state.PauseTiming();
    TrajectoryInput ti;
    ti.request = cell.q_out.arm;
    ti.q_measured = cell.q;
    ti.q_measured_valid = true;
    ti.stop = cell.s_out.stop_request;
    cell.t_out = cell.traj.step(cell.tick, ti);
    CollisionInput ci;
    ci.force_n = Vec3(0.0, 0.0, -9.0);
    ci.valid = true;
    ci.armed = cell.q_out.collision.armed;
    ci.tare_request_id = cell.q_out.collision.tare_request_id;
    cell.c_out = cell.collision.step(cell.tick, ci);
    cell.plant();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_SequencerForceStopSafetyTick)->Unit(benchmark::kMicrosecond)->Iterations(60000);

// The tick that validates a new grasp command (three IK solves), alone.
void BM_SequencerValidateCommand(benchmark::State& state) {
  std::uint32_t id = 0;
  std::uint64_t started = 0;
  Cell cell;
  for (auto _ : state) {
    state.PauseTiming();
    GraspSequencer seq(Cell::sequencer_config());
    cell.s_in.command = cell.cmd;
    cell.s_in.command.id = ++id;
    cell.s_in.safety_allow_motion = true;
    cell.s_in.trajectory = cell.t_out;
    state.ResumeTiming();
    const SequencerOutput o = seq.step(cell.tick, cell.s_in);
    benchmark::DoNotOptimize(o);
    started += o.outcome == GraspOutcome::kRunning;
  }
  state.counters["started%"] = 100.0 * static_cast<double>(started) / static_cast<double>(id);
}
BENCHMARK(BM_SequencerValidateCommand)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
