#pragma once
// The simulated plant: UR5 arm, F/T sensor, PG70-class gripper or Allegro-class hand, table and objects,
// built on Simbody (hidden behind a pimpl; this header does not include Simbody).
//
// Use: construct from a PlantConfig (throws PlantError with a one-line reason on a bad configuration,
// e.g. an unreadable mesh), then alternate "set commands -> step(dt) -> read sensors". The lockstep
// harness calls step(1e-3). Commands hold until changed (zero-order hold), except the plant-side servos
// (set_joint_servo, command_gripper_*), which are evaluated continuously inside the integrator like a
// drive's fast inner loop.
//
// Contracts: not thread-safe; SI units; step() never throws (it reports a latched fault instead). Reads
// are cheap getters of the current state; ft_wrench() and the contact reads realize the state through
// accelerations if a command changed since the last step. Not real-time code (the plant allocates).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hal/base/status.hpp"
#include "sim/plant/plant_config.hpp"

namespace gk::sim {

// Thrown only by the constructor, for a configuration that cannot be built.
class PlantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Wrench = Eigen::Matrix<double, 6, 1>;  // [fx fy fz tx ty tz]
using Twist = Eigen::Matrix<double, 6, 1>;   // [wx wy wz vx vy vz]

// A plant-side joint servo: tau = kp (q_target - q) + kd (qd_target - qd) + tau_ff, clamped to the
// joint's torque limit. q is the encoder reading (joint_position).
struct JointServo {
  double q_target = 0;
  double qd_target = 0;
  double kp = 0;      // Nm/rad
  double kd = 0;      // Nm s/rad
  double tau_ff = 0;  // Nm, e.g. gravity_torque()
};

// What a fingertip's tactile pad reports: no tangential force, as on real pads.
struct TactileReading {
  bool contact = false;
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  // m, on the tip sphere, in the fingertip frame
  double normal_force_n = 0;
};

// One robot-object contact sample, world frame.
struct RobotContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // m, middle of the overlap
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, the object's outward surface normal
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  // applied to the object (normal + friction), N
  int jaw = -1;                                       // gripper pad 0 or 1, else -1
  int fingertip = -1;  // hand fingertip 0..3 (tip sphere), else -1 (links, palm)
};

struct StepStats {
  long long steps = 0;             // step() calls
  long long integrator_steps = 0;  // internal steps taken
  long long realizations = 0;      // system realizations by the integrator (force evaluations): the cost
  double wall_s = 0;               // wall-clock time spent in step()
  double sim_s = 0;                // simulated time advanced
  double real_time_factor() const { return wall_s > 0 ? sim_s / wall_s : 0; }
};

class Plant {
 public:
  explicit Plant(const PlantConfig& config);
  ~Plant();
  Plant(Plant&&) noexcept;
  Plant& operator=(Plant&&) noexcept;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const PlantConfig& config() const;

  // --- Stepping ---
  // Advances exactly dt (> 0) with the configured integrator. Returns kOk, kInvalid for a bad dt, or kFault
  // once the integrator failed (the fault latches; fault_reason() says why; the state stays put).
  Status step(double dt = 1e-3) noexcept;
  double time() const;
  const StepStats& stats() const;
  const std::string& fault_reason() const;
  // Kinetic plus potential energy (gravity, springs, contact), J.
  double mechanical_energy() const;

  // --- Arm (joints 0..5) ---
  static constexpr int kArmJoints = ur5::kJoints;
  // Joint torque, clamped to the UR5 limit; holds until changed. Switches the joint to torque mode.
  void set_joint_torque(int i, double tau_n_m);
  // Plant-side servo (drive inner loop), evaluated continuously; holds until changed.
  void set_joint_servo(int i, const JointServo& servo);
  double joint_position(int i) const;  // rad, encoder reading (true angle - calibration offset)
  double joint_velocity(int i) const;  // rad/s
  double joint_torque(int i) const;    // Nm, actuator torque applied now (after clamping)
  double joint_torque_limit(int i) const;
  // Torque that holds the arm's own weight (robot bodies only, no payload) at the current configuration.
  double gravity_torque(int i) const;
  // Servo gains for a bandwidth (Hz) and damping ratio from the current mass-matrix diagonal.
  JointServo suggest_joint_servo(int i, double bandwidth_hz = 8.0, double damping_ratio = 1.0) const;

  // Ground-truth poses in world (the real arm, including calibration errors).
  Eigen::Isometry3d end_effector_pose() const;  // flange, DH frame 6
  Eigen::Isometry3d ft_sensor_pose() const;     // F/T measurement frame (tool mounting face)
  Eigen::Isometry3d tcp_pose() const;           // gripper: between the pad centres; hand: palm centre
  Eigen::Vector3d wrist_marker_center() const;

  // --- F/T sensor ---
  // Wrench the tool exerts on the sensor at the measurement frame origin, in the measurement frame.
  // A static tool of mass m reads m g in the direction of gravity. No bias, no noise (device side adds).
  Wrench ft_wrench() const;

  // --- Gripper (tool == kGripper) ---
  // Motor current (A): > 0 closes with grip force k_f * current per jaw, < 0 opens. Clamped to max.
  void set_gripper_current(double current_a);
  // Velocity servo: opening rate (m/s, > 0 opens), clamped to the rated speed, with a current limit (A).
  void command_gripper_velocity(double opening_rate_m_s, double current_limit_a);
  // Position servo: move to an opening at up to max_rate with a current limit.
  void command_gripper_position(double opening_m, double max_rate_m_s, double current_limit_a);
  double gripper_opening_m() const;        // distance between the (undeformed) pad surfaces
  double gripper_velocity() const;         // opening rate, m/s
  double gripper_current_a() const;        // motor current now, > 0 closing
  double gripper_force_n() const;          // actuator grip force per jaw = k_f * current
  double gripper_contact_force_n() const;  // normal force on the pads from contact (diagnostic)

  // --- Hand (tool == kHand), joint 4 f + j ---
  static constexpr int kHandJoints = allegro::kJoints;
  void set_hand_joint_torque(int i, double tau_n_m);
  void set_hand_joint_servo(int i, const JointServo& servo);
  double hand_joint_position(int i) const;
  double hand_joint_velocity(int i) const;
  double hand_joint_torque(int i) const;
  double hand_gravity_torque(int i) const;
  JointServo suggest_hand_joint_servo(int i, double bandwidth_hz = 8.0, double damping_ratio = 1.0) const;
  TactileReading fingertip_tactile(int finger) const;
  Eigen::Isometry3d fingertip_pose(int finger) const;  // fingertip frame: origin at the tip sphere centre

  // --- Objects ---
  int object_count() const;
  // Index of a named object, or -1.
  int find_object(std::string_view name) const;
  const std::string& object_name(int index) const;
  Expected<Eigen::Isometry3d> object_pose(std::string_view name) const;
  Eigen::Isometry3d object_pose(int index) const;
  Twist object_velocity(int index) const;  // angular, then linear velocity of the frame origin, world
  // Holds the object where it is (true) or releases it (false). kInvalid for an unknown name.
  Status set_object_fixed(std::string_view name, bool fixed);
  bool object_fixed(int index) const;
  // Teleports a free or fixed object (zero velocity). kInvalid for an unknown name.
  Status set_object_pose(std::string_view name, const Eigen::Isometry3d& pose);
  // The object's closed surface in the object frame (for point clouds and rendering).
  const SurfaceMesh& object_surface(int index) const;
  double object_mass(int index) const;
  // Every contact between the robot (pads, fingertips, hand links and palm) and object `index` now: one
  // entry per touching probe (a pad sample point or a sphere), for labels and diagnostics.
  std::vector<RobotContact> robot_contacts(int index) const;
  // The same for the robot against the table.
  std::vector<RobotContact> robot_table_contacts() const;

  // --- Environment ---
  // The gravity vector acting on every body (m/s^2, world). Changing it is the same as accelerating and
  // tilting the whole cell (the shake test of a grasp trial); the emulated drives keep feeding forward
  // the configured gravity, as a real drive knows nothing of the change.
  void set_gravity(const Eigen::Vector3d& gravity_m_s2);
  Eigen::Vector3d gravity() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gk::sim
