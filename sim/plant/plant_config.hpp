#pragma once
// Configuration of the simulated plant: plain data in SI units (m, kg, s, rad, N, Nm, A). Scenario
// loaders fill it; every field has a sane default. docs/plant.md lists sources and the reasons for the
// defaults. The default plant is a UR5 on a table with an F/T sensor and a PG70-class gripper, no objects.
//
// World frame: z up, table top at z = table.top_z, arm base on the table top.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "hal/base/units.hpp"
#include "sim/plant/allegro_data.hpp"
#include "sim/plant/surface_mesh.hpp"
#include "sim/plant/ur5_data.hpp"

namespace gk::sim {

// Integration method of the whole plant. step(dt) always ends exactly at t + dt.
enum class IntegratorKind {
  kRungeKutta3,         // error-controlled 3rd order (default, see docs/plant.md for the measurements)
  kRungeKuttaMerson,    // error-controlled 4th order, most accurate, about 2x the cost of RK3
  kSemiExplicitEuler2,  // error-controlled 1st/2nd order (drifts in energy; measured, not recommended)
  kCPodes,              // implicit BDF (variable order), for very stiff contact
  kVerlet,              // error-controlled explicit Verlet
};
const char* to_string(IntegratorKind kind);

struct IntegratorConfig {
  IntegratorKind kind = IntegratorKind::kRungeKutta3;
  double accuracy = 1e-4;              // relative local error per step
  double constraint_tolerance = 1e-6;  // gripper jaw coupling
  double max_step_s = 1e-3;            // internal step bound (steps never cross a step() boundary)
};

// Compliant contact material of objects and the table (Simbody's CompliantContactSubsystem). Each
// contact model reads its own stiffness; the table is much stiffer, so the object's values dominate.
struct ContactMaterialConfig {
  double hertz_modulus_pa = 1e7;          // spheres, ellipsoids (Hertz, F = 4/3 E sqrt(R) x^1.5)
  double foundation_pa_per_m = 2e7;       // meshes, cylinders (elastic foundation: pressure per depth)
  double corner_stiffness_n_per_m = 5e4;  // boxes on the table (penalty spring per contacting corner)
  double dissipation_s_per_m = 1.0;       // Hunt-Crossley c: F = F_elastic (1 + 1.5 c v)
  double mu_static = 0.5;                 // Coulomb friction; mu_static >= mu_dynamic
  double mu_dynamic = 0.5;
  double mu_viscous = 0.0;  // s/m, mu = mu_dynamic + mu_viscous * slip speed
};

struct ContactConfig {
  ContactMaterialConfig objects;  // default material of object parts
  // Simbody's regularised Stribeck friction (object-table, object-object): slip speed at which static
  // friction is fully developed.
  double transition_velocity_m_s = 0.01;
  // Robot pads and fingertips use an elasto-plastic friction model (true sticking, no creep): the
  // tangential spring reaches mu N at this pre-sliding displacement.
  double stick_displacement_m = 5e-4;
  double stick_damping_time_s = 1e-3;  // tangential damper = spring stiffness * this
};

// Material of a robot-side contact probe (pads, fingertips). Soft rubber against rigid objects.
struct ProbeMaterialConfig {
  double hertz_modulus_pa = 2e6;       // for spherical probes (fingertips, jaw tips)
  double foundation_pa_per_m = 2.7e8;  // for pad sample points (pressure per depth)
  double dissipation_s_per_m = 1.0;
  double mu_static = 0.5;
  double mu_dynamic = 0.5;
  double mu_viscous = 0.0;
};

// Calibration errors of the *real* (simulated) arm relative to the nominal UR5 the firmware uses.
struct ArmCalibrationError {
  // Encoder zero errors: true joint angle = reported joint_position + joint_offset.
  std::array<double, ur5::kJoints> joint_offset_rad{};
  // Scale of DH d_i and a_i (and the link's centre of mass) of joint i: real = nominal * scale.
  std::array<double, ur5::kJoints> link_length_scale = {1, 1, 1, 1, 1, 1};
};

struct ArmConfig {
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();  // DH frame 0 in world
  // Initial encoder readings (rad). Default: upper arm up, forearm horizontal, tool pointing down.
  std::array<double, ur5::kJoints> initial_q = {
      0.0, -units::kPi / 2, units::kPi / 2, -units::kPi / 2, -units::kPi / 2, 0.0};
  // Viscous joint friction (Nm s/rad). Assumed values; docs/plant.md.
  std::array<double, ur5::kJoints> joint_damping = {2.0, 2.0, 2.0, 0.5, 0.5, 0.5};
  // Reflected rotor inertia about each joint axis (kg m^2), lumped into the link moved by the joint.
  std::array<double, ur5::kJoints> armature = {0.3, 0.3, 0.3, 0.05, 0.05, 0.05};
  ArmCalibrationError calibration;
};

// Wrist force/torque sensor between the flange and the tool (ATI Gamma / Schunk FTN class).
struct FtSensorConfig {
  double mass_kg = 0.255;
  double thickness_m = 0.0333;  // flange to tool mounting face; the measurement frame is on that face
};

// PG70-class parallel gripper: two coupled prismatic jaws driven by one current-controlled motor.
struct GripperConfig {
  double housing_mass_kg = 1.4;
  Eigen::Vector3d housing_size = Eigen::Vector3d(0.092, 0.070, 0.095);  // x, y (jaw axis), z (tool axis)
  double jaw_mass_kg = 0.15;      // each, including the reflected drive inertia
  double finger_length_m = 0.07;  // jaw finger length beyond the housing, along tool z
  double max_opening_m = 0.069;   // 0 = closed
  double max_opening_rate_m_s = 0.082;
  double max_current_a = 3.5;
  double force_constant_n_per_a = 200.0 / 3.5;  // grip force per jaw per ampere (200 N at 3.5 A)
  double drive_damping_n_s_per_m = 5.0;         // viscous drive friction per jaw
  // Servo of the velocity and position commands (per jaw force on the opening error).
  double servo_kp_n_per_m = 1e4;
  double servo_kd_n_s_per_m = 40.0;
  double initial_opening_m = 0.069;
  // Pads on the inner finger faces: a grid of sample points (elastic foundation).
  double pad_width_m = 0.025;   // along x
  double pad_height_m = 0.030;  // along tool z
  int pad_rows = 6;             // along z
  int pad_cols = 5;             // along x
  ProbeMaterialConfig pad;
};

// Allegro-class four-finger hand.
struct HandConfig {
  std::array<double, allegro::kJoints> initial_q{};    // rad
  std::array<double, allegro::kJoints> joint_damping;  // Nm s/rad
  std::array<double, allegro::kJoints> armature;       // kg m^2, reflected motor inertia
  double fingertip_radius_m = allegro::kFingertipRadius;
  double torque_limit_n_m = allegro::kTorqueLimit;
  double joint_stop_stiffness_n_m_per_rad = 5.0;
  bool link_contact = true;  // spheres on the proximal and middle links, a pad grid on the palm
  ProbeMaterialConfig tip;
  HandConfig() {
    joint_damping.fill(0.003);
    armature.fill(1e-4);
    // Slightly flexed fingers, thumb opposed.
    for (int f = 0; f < 3; ++f) initial_q[4 * f + 1] = initial_q[4 * f + 2] = initial_q[4 * f + 3] = 0.2;
    initial_q[12] = 0.8;
    initial_q[13] = 0.3;
    initial_q[14] = 0.2;
    initial_q[15] = 0.2;
  }
};

enum class ToolKind { kGripper, kHand, kNone };

// A red ball on the wrist for the stereo camera.
struct WristMarkerConfig {
  Eigen::Vector3d offset_in_flange = Eigen::Vector3d(0.028, -0.106, 0.02);  // m, in DH frame 6
  double radius_m = 0.02;
};

enum class ShapeKind { kBox, kSphere, kEllipsoid, kCylinder, kMesh };

// One rigid part of an object, posed in the object frame.
struct ShapeConfig {
  ShapeKind kind = ShapeKind::kBox;
  // kBox: full extents; kSphere: radius in x(); kEllipsoid: semi-axes; kCylinder: radius x(), length z()
  // (axis along the part's z).
  Eigen::Vector3d size = Eigen::Vector3d(0.05, 0.05, 0.05);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // kMesh: a file read with assimp (scaled by mesh_scale), or, if mesh_file is empty, `mesh` itself.
  std::string mesh_file;
  double mesh_scale = 1.0;
  SurfaceMesh mesh;
};

struct ObjectConfig {
  std::string name;
  std::vector<ShapeConfig> parts;
  double mass_kg = 0.1;  // spread over the parts by volume (uniform density)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // object frame in world
  bool fixed = false;  // held in place (e.g. during exploration); set_object_fixed() changes it
  ContactMaterialConfig material;
};

struct TableConfig {
  double top_z = 0.0;                                // m; the table is a half-space below this plane
  Eigen::Vector2d size = Eigen::Vector2d(1.6, 1.0);  // for rendering only; contact is unbounded
  Eigen::Vector2d center = Eigen::Vector2d(0.3, 0.0);
};

struct PlantConfig {
  ToolKind tool = ToolKind::kGripper;
  ArmConfig arm;
  FtSensorConfig ft_sensor;
  GripperConfig gripper;
  HandConfig hand;
  WristMarkerConfig marker;
  TableConfig table;
  std::vector<ObjectConfig> objects;
  ContactConfig contact;
  IntegratorConfig integrator;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -units::kGravity);  // m/s^2
};

}  // namespace gk::sim
