// bench_plant: real-time factor of the Simbody plant at a 1 ms step, per configuration, and the
// integrator study behind the pinned default (energy drift of a passive arm, free-fall accuracy, cost
// of a grasp-and-lift). Reports figures; asserts nothing.
//
// Usage: bench_plant [--quick]    (--quick: the two RTF figures with the default integrator only)
//
// RTF = simulated time / wall-clock time spent in Plant::step(). The CPU-time RTF (thread CPU clock)
// is printed as well because build machines are shared; docs/plant.md quotes both.

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "sim/plant/nominal_arm.hpp"  // nominal DH kinematics and IK
#include "sim/plant/objects.hpp"
#include "sim/plant/plant.hpp"
#include "sim/plant/ur5_data.hpp"

namespace {

using gk::sim::BuiltinObject;
using gk::sim::IntegratorKind;
using gk::sim::Plant;
using gk::sim::PlantConfig;
using gk::sim::nominal::dh_forward;
using gk::sim::nominal::Joints;

Joints ik_tool_down(const Eigen::Vector3d& flange, const Joints& seed) {
  return gk::sim::nominal::dh_inverse(gk::sim::nominal::tool_down(flange), seed);
}

constexpr double kG = 9.80665;
const Joints kHome = {0.0, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0.0};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a;
  in >> a;
  return a.empty() ? "?" : a;
}

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

struct Timing {
  double sim_s = 0, wall_s = 0, cpu_s = 0;
  long long integrator_steps = 0;
  double rtf_wall() const { return wall_s > 0 ? sim_s / wall_s : 0; }
  double rtf_cpu() const { return cpu_s > 0 ? sim_s / cpu_s : 0; }
};

// Steps the plant `seconds`, calling `command(plant, k)` before every 1 ms step; times only step().
template <class Command>
bool run(Plant& plant, double seconds, Timing& timing, Command&& command) {
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  const long long steps0 = plant.stats().integrator_steps;
  for (int k = 0; k < n; ++k) {
    command(plant, k);
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    const gk::Status st = plant.step(1e-3);
    timing.cpu_s += thread_cpu_s() - c0;
    timing.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    if (st != gk::Status::kOk) {
      std::printf("  step failed: %s\n", plant.fault_reason().c_str());
      return false;
    }
  }
  timing.sim_s += seconds;
  timing.integrator_steps += plant.stats().integrator_steps - steps0;
  return true;
}

void servo_arm_towards(Plant& plant, const Joints& start, const Joints& goal, double s) {
  const double blend = 0.5 - 0.5 * std::cos(M_PI * std::min(1.0, s));
  for (int i = 0; i < 6; ++i) {
    const auto j = static_cast<std::size_t>(i);
    gk::sim::JointServo servo = plant.suggest_joint_servo(i, 8.0, 1.0);
    servo.q_target = start[j] + blend * (goal[j] - start[j]);
    plant.set_joint_servo(i, servo);
  }
}

// Arm + gripper + 0.3 kg box: close (1 s), lift 10 cm (1 s), hold (3 s). Returns the F/T weight error.
double gripper_scenario(IntegratorKind kind, double accuracy, Timing& timing, bool& ok) {
  PlantConfig c;
  c.integrator.kind = kind;
  c.integrator.accuracy = accuracy;
  const double tcp_offset = c.ft_sensor.thickness_m + c.gripper.housing_size.z() + c.gripper.finger_length_m -
                            c.gripper.pad_height_m / 2;
  const Eigen::Vector3d tcp(-0.45, -0.11, 0.045);
  const Joints grasp = ik_tool_down(tcp + Eigen::Vector3d(0, 0, tcp_offset), kHome);
  const Joints lifted = ik_tool_down(tcp + Eigen::Vector3d(0, 0, tcp_offset + 0.1), grasp);
  c.arm.initial_q = grasp;
  const Eigen::Vector3d jaw_axis = dh_forward(grasp).linear().col(1);
  const double yaw = std::atan2(jaw_axis.y(), jaw_axis.x()) - M_PI / 2;
  const double mass = 0.3;
  c.objects.push_back(
      gk::sim::make_box_object("box", Eigen::Vector3d(0.04, 0.05, 0.08), mass, at(tcp.x(), tcp.y(), 0, yaw)));
  Plant plant(c);
  const Eigen::Vector3d tare = plant.ft_sensor_pose().linear() * plant.ft_wrench().head<3>();
  ok = run(plant, 1.0, timing, [](Plant& p, int k) {
    if (k == 100) p.command_gripper_velocity(-0.05, 0.5);
  });
  ok = ok &&
       run(plant, 1.0, timing, [&](Plant& p, int k) { servo_arm_towards(p, grasp, lifted, (k + 1) * 1e-3); });
  ok = ok && run(plant, 3.0, timing, [&](Plant& p, int) { servo_arm_towards(p, grasp, lifted, 1.0); });
  const Eigen::Vector3d f = plant.ft_sensor_pose().linear() * plant.ft_wrench().head<3>();
  const double lift = plant.object_pose(0).translation().z();
  if (lift < 0.09) ok = false;  // dropped
  return std::abs(-(f.z() - tare.z()) - mass * kG) / (mass * kG);
}

// Arm + Allegro-class hand + zwieback box standing across the three fingers (5 s): the fingers curl
// onto the box face (exploration style when `fixed`; a free box gets pushed). Returns the number of
// fingertips in contact at the end.
int hand_scenario(IntegratorKind kind, double accuracy, bool fixed, Timing& timing, bool& ok) {
  PlantConfig c;
  c.tool = gk::sim::ToolKind::kHand;
  c.integrator.kind = kind;
  c.integrator.accuracy = accuracy;
  const Joints q =
      ik_tool_down(Eigen::Vector3d(-0.45, -0.11, 0.30), kHome);  // fingertips 45 mm above the table
  c.arm.initial_q = q;
  {
    Plant probe(c);
    const Eigen::Isometry3d tcp = probe.tcp_pose();
    const Eigen::Vector3d palm_normal = tcp.linear().col(0);  // palm frame x: the fingers curl this way
    const Eigen::Vector3d p = tcp.translation() + 0.0765 * palm_normal;  // box face 5 mm beyond the tips
    auto box = gk::sim::make_builtin_object(
        BuiltinObject::kZwiebackBox,
        at(p.x(), p.y(), 0.0, std::atan2(palm_normal.y(), palm_normal.x()) + M_PI / 2));
    box.fixed = fixed;
    c.objects.push_back(box);
  }
  Plant plant(c);
  std::array<double, 16> q0{}, q1{};
  for (int i = 0; i < 16; ++i) {
    q0[static_cast<std::size_t>(i)] = plant.hand_joint_position(i);
    q1[static_cast<std::size_t>(i)] = (i % 4 == 0) ? 0.0 : 0.9;
  }
  q1[12] = 1.2;
  q1[13] = 0.6;
  ok = run(plant, 5.0, timing, [&](Plant& p, int k) {
    const double s = std::min(1.0, k * 1e-3 / 2.0);
    for (int i = 0; i < 16; ++i) {
      const auto j = static_cast<std::size_t>(i);
      gk::sim::JointServo servo = p.suggest_hand_joint_servo(i, 6.0, 1.0);
      servo.q_target = q0[j] + s * (q1[j] - q0[j]);
      p.set_hand_joint_servo(i, servo);
    }
  });
  int touching = 0;
  for (int f = 0; f < 4; ++f) touching += plant.fingertip_tactile(f).contact ? 1 : 0;
  return touching;
}

struct EnergyResult {
  double drift_end = 0, drift_max = 0, drift_min = 0, e0 = 0;
  Timing timing;
};

// Passive UR5 (no tool, no joint friction) swinging under gravity for 10 s.
EnergyResult energy_study(IntegratorKind kind, double accuracy) {
  PlantConfig c;
  c.tool = gk::sim::ToolKind::kNone;
  c.integrator.kind = kind;
  c.integrator.accuracy = accuracy;
  c.arm.joint_damping.fill(0.0);
  c.arm.initial_q = {0.3, -1.0, 1.2, -0.8, -1.2, 0.4};
  Plant plant(c);
  for (int i = 0; i < 6; ++i) plant.set_joint_torque(i, 0.0);
  EnergyResult r;
  r.e0 = plant.mechanical_energy();
  double hi = 0, lo = 0;
  run(plant, 10.0, r.timing, [&](Plant& p, int) {
    const double d = p.mechanical_energy() - r.e0;
    hi = std::max(hi, d);
    lo = std::min(lo, d);
  });
  r.drift_end = plant.mechanical_energy() - r.e0;
  r.drift_max = hi;
  r.drift_min = lo;
  return r;
}

// Ball released from 0.5 m: relative error of the drop after 0.25 s against g t^2 / 2.
double fall_study(IntegratorKind kind, double accuracy) {
  PlantConfig c;
  c.integrator.kind = kind;
  c.integrator.accuracy = accuracy;
  auto ball = gk::sim::make_builtin_object(BuiltinObject::kBall, at(0.4, 0.3, 0.5));
  ball.fixed = true;
  c.objects.push_back(ball);
  Plant plant(c);
  plant.set_object_fixed("ball", false);
  Timing t;
  run(plant, 0.25, t, [](Plant&, int) {});
  const double drop = 0.5 - plant.object_pose(0).translation().z();
  return (drop - 0.5 * kG * 0.25 * 0.25) / (0.5 * kG * 0.25 * 0.25);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const PlantConfig defaults;
  const IntegratorKind pinned = defaults.integrator.kind;
  const double pinned_accuracy = defaults.integrator.accuracy;
  std::printf("bench_plant: 1 ms steps; load average at start %s\n\n", load_average().c_str());

  std::printf("Real-time factor, default integrator %s @ %.0e\n", gk::sim::to_string(pinned),
              pinned_accuracy);
  std::printf("  %-34s %9s %9s %10s  %s\n", "configuration", "RTF wall", "RTF cpu", "steps/ms", "outcome");
  {
    Timing t;
    bool ok = false;
    const double err = gripper_scenario(pinned, pinned_accuracy, t, ok);
    std::printf("  %-34s %9.2f %9.2f %10.2f  %s, F/T weight error %.2f%%\n",
                "arm + gripper + box (grasp, lift)", t.rtf_wall(), t.rtf_cpu(),
                static_cast<double>(t.integrator_steps) / (t.sim_s * 1e3), ok ? "held" : "FAILED", 100 * err);
  }
  for (bool fixed : {true, false}) {
    Timing t;
    bool ok = false;
    const int touching = hand_scenario(pinned, pinned_accuracy, fixed, t, ok);
    std::printf("  %-34s %9.2f %9.2f %10.2f  %s, %d fingertips in contact\n",
                fixed ? "arm + hand + fixed box (press)" : "arm + hand + free box (push)", t.rtf_wall(),
                t.rtf_cpu(), static_cast<double>(t.integrator_steps) / (t.sim_s * 1e3), ok ? "ran" : "FAILED",
                touching);
  }
  if (quick) return 0;

  std::printf(
      "\nIntegrator study (passive arm 10 s: energy change in J, start energy %.2f J; free fall: drop "
      "error;\n"
      "grasp and lift: outcome, RTF)\n",
      energy_study(pinned, pinned_accuracy).e0);
  std::printf("  %-20s %7s | %10s %10s %10s %8s | %9s | %8s %8s %8s\n", "integrator", "accur.", "dE end",
              "dE max", "dE min", "RTF cpu", "fall err", "grasp", "RTF cpu", "steps/ms");
  struct Case {
    IntegratorKind kind;
    double accuracy;
  };
  const std::vector<Case> cases = {
      {IntegratorKind::kRungeKutta3, 1e-3},
      {IntegratorKind::kRungeKutta3, 1e-4},
      {IntegratorKind::kRungeKutta3, 1e-5},
      {IntegratorKind::kRungeKuttaMerson, 1e-3},
      {IntegratorKind::kRungeKuttaMerson, 1e-4},
      {IntegratorKind::kSemiExplicitEuler2, 1e-3},
      {IntegratorKind::kSemiExplicitEuler2, 1e-4},
      {IntegratorKind::kVerlet, 1e-4},
      {IntegratorKind::kCPodes, 1e-4},
  };
  for (const Case& c : cases) {
    const EnergyResult e = energy_study(c.kind, c.accuracy);
    const double fall = fall_study(c.kind, c.accuracy);
    Timing t;
    bool ok = false;
    const double err = gripper_scenario(c.kind, c.accuracy, t, ok);
    std::printf("  %-20s %7.0e | %+10.2e %+10.2e %+10.2e %8.1f | %+8.2e | %8s %8.2f %8.2f\n",
                gk::sim::to_string(c.kind), c.accuracy, e.drift_end, e.drift_max, e.drift_min,
                e.timing.rtf_cpu(), fall, ok && err < 0.05 ? "held" : "FAILED", t.rtf_cpu(),
                static_cast<double>(t.integrator_steps) / (t.sim_s * 1e3));
  }
  std::printf("\nload average at end %s\n", load_average().c_str());
  return 0;
}
