#pragma once
// Internal to gk_sim_plant: the Simbody model behind Plant. Only the plant's Simbody translation units
// include this (plant.cpp, plant_build.cpp, plant_forces.cpp). They compile as C++17: Simbody 3.7's
// headers do not compile as C++20 (ambiguous reversed operator== on its index types).

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "Simbody.h"
#include "sim/plant/plant.hpp"

namespace gk::sim::detail {

// Eigen <-> Simbody at the boundary.
inline SimTK::Vec3 to_vec3(const Eigen::Vector3d& v) {
  return SimTK::Vec3(v.x(), v.y(), v.z());
}
inline SimTK::Transform to_transform(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& L = X.linear();
  const SimTK::Mat33 R(L(0, 0), L(0, 1), L(0, 2), L(1, 0), L(1, 1), L(1, 2), L(2, 0), L(2, 1), L(2, 2));
  return SimTK::Transform(SimTK::Rotation(R),
                          to_vec3(X.translation()));  // Rotation(Mat33) re-orthonormalises
}

// ---------------------------------------------------------------------------------------------------
// Actuators: arm and hand joint motors, gripper motor. Commands live in one discrete state variable so
// that changing them invalidates the cached dynamics (the integrator then re-evaluates).

enum class JointMode { kTorque, kServo };
struct JointCommand {
  JointMode mode = JointMode::kTorque;
  double torque = 0;
  JointServo servo;
};

enum class GripperMode { kCurrent, kVelocity, kPosition };
struct GripperCommand {
  GripperMode mode = GripperMode::kCurrent;
  double current = 0;        // A, > 0 closes (current mode)
  double rate = 0;           // m/s opening rate (velocity) or max rate (position)
  double target = 0;         // m (position)
  double current_limit = 0;  // A (servo modes)
  double ref0 = 0;           // m, servo reference opening at time t0
  double t0 = 0;             // s
};

struct Commands {
  std::vector<JointCommand> joints;  // arm 0..5, then hand 0..15
  GripperCommand gripper;
};

struct JointInfo {
  SimTK::MobilizedBodyIndex mobod;
  int q = -1, u = -1;       // system coordinate and speed index (set by ActuatorForce::bind)
  double offset = 0;        // true angle = encoder + offset
  double torque_limit = 0;  // Nm
  double damping = 0;       // Nm s/rad
};

struct GripperInfo {
  bool present = false;
  SimTK::MobilizedBodyIndex jaw[2];
  int q[2] = {-1, -1}, u[2] = {-1, -1};
  double force_constant = 0;  // N/A
  double max_current = 0;     // A
  double max_rate = 0;        // m/s opening
  double max_opening = 0;     // m
  double kp = 0, kd = 0;      // servo
  double damping = 0;         // N s/m per jaw
};

class ActuatorForce : public SimTK::Force::Custom::Implementation {
 public:
  ActuatorForce(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::GeneralForceSubsystem& forces,
                std::vector<JointInfo> joints, GripperInfo gripper)
      : matter_(matter), forces_(forces), joints_(std::move(joints)), gripper_(gripper) {}

  // Looks up the state indices of the actuated coordinates (after Stage::Model). Call once before use.
  void bind(const SimTK::State& s);
  const Commands& commands(const SimTK::State& s) const;
  Commands& upd_commands(SimTK::State& s) const;  // invalidates Stage::Dynamics

  const std::vector<JointInfo>& joints() const { return joints_; }
  const GripperInfo& gripper() const { return gripper_; }
  double encoder(const SimTK::State& s, int j) const;
  double joint_rate(const SimTK::State& s, int j) const;
  double joint_torque(const SimTK::State& s, int j) const;  // actuator torque after clamping
  double gripper_opening(const SimTK::State& s) const;
  double gripper_rate(const SimTK::State& s) const;
  double gripper_motor_force(const SimTK::State& s) const;  // per jaw, > 0 opens
  // Re-bases the gripper servo reference after a step (anti-windup). Writes only if needed.
  void post_step(SimTK::State& s) const;

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces, SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  void realizeTopology(SimTK::State& s) const override;

 private:
  struct Reference {
    double opening, rate;
  };
  Reference gripper_reference(const SimTK::State& s, const GripperCommand& g) const;
  double torque_of(const SimTK::State& s, const JointCommand& c, const JointInfo& info) const;
  double gripper_force_of(const SimTK::State& s, const GripperCommand& g) const;
  double gripper_servo_error_limit(const GripperCommand& g) const;

  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::GeneralForceSubsystem& forces_;
  std::vector<JointInfo> joints_;
  GripperInfo gripper_;
  mutable SimTK::DiscreteVariableIndex commands_ix_;
};

// ---------------------------------------------------------------------------------------------------
// Probe contact: robot pads and fingertips against object parts and the table. Simbody 3.7 has no
// contact tracker for sphere-brick, sphere-cylinder or brick-brick, and its regularised friction lets a
// held object creep, so robot contact is this force element: probes are spheres (Hertz) or area-weighted
// pad points (elastic foundation), targets are analytic shapes or Simbody geometry (nearest-point
// queries), normal force Hunt-Crossley, friction elasto-plastic with anchors updated after each step.
// Mesh and cylinder object parts touch the table and other objects the same way, through support points
// at their support-mesh face centroids (Simbody's elastic foundation does the same physics but cost 2-4x
// the rest of the plant per evaluation); box parts use support points for other objects only (Simbody
// has no brick-brick or brick-sphere tracker) and Simbody's corner springs for the table. An object's
// sphere part meets supported parts of other objects as a Hertz sphere probe.

enum class ProbeKind { kSphere, kPoint };

struct ProbeMaterial {
  double stiffness = 0;    // Hertz modulus (Pa) for spheres; pressure per depth (Pa/m) for points
  double dissipation = 0;  // s/m
  double mu_s = 0, mu_d = 0, mu_v = 0;
};

struct Probe {
  ProbeKind kind = ProbeKind::kSphere;
  SimTK::Vec3 p_B = SimTK::Vec3(0);  // sphere centre or pad point, in the probe body frame
  double radius = 0;                 // spheres
  double area = 0;                   // points: pad area this point represents (m^2)
  int material = 0;
  int tactile = -1;  // fingertip index, or -1
  int pad = -1;      // gripper jaw index, or -1
};

struct ProbeGroup {
  SimTK::MobilizedBodyIndex body;
  int slot = 0;               // index into the force element's body list
  int object = -1;            // owning object for an object's support points, -1 for robot probes
  bool touches_table = true;  // boxes meet the table through Simbody (corner springs), not these points
  bool sphere_part = false;   // an object's sphere part as a Hertz probe (only against supported parts)
  SimTK::Vec3 centre_B = SimTK::Vec3(0);
  double radius = 0;  // bounding sphere of the group's probes (including sphere radii)
  int begin = 0, end = 0;
};

enum class TargetKind { kPlane, kBox, kSphere, kCylinder, kEllipsoid, kMesh };

struct Target {
  TargetKind kind = TargetKind::kPlane;
  SimTK::MobilizedBodyIndex body;
  int slot = 0;                       // index into the force element's body list
  SimTK::Transform X_BS;              // shape frame in the body frame
  SimTK::Vec3 size = SimTK::Vec3(0);  // half extents (box), radius (sphere, x), (radius, radius, half length)
                                      // (cylinder), semi-axes (ellipsoid)
  std::shared_ptr<const SimTK::ContactGeometry> geometry;  // mesh queries
  SimTK::Vec3 bound_centre_S = SimTK::Vec3(0);             // bounding sphere (not used for the plane)
  double bound_radius = 0;
  double mu_s = 0, mu_d = 0, mu_v = 0;
  int object = -1;         // object index, or -1 for the table
  bool supported = false;  // the part has support points of its own
};

struct ContactSample {
  int probe = 0, target = 0;
  SimTK::MobilizedBodyIndex probe_body;
  int probe_slot = 0;
  SimTK::Transform X_GS;     // target shape frame
  SimTK::Vec3 point_G;       // contact point (middle of the overlap)
  SimTK::UnitVec3 normal_G;  // from the target towards the probe
  double depth = 0;
  double elastic = 0;       // elastic normal force, N
  double normal_force = 0;  // with Hunt-Crossley dissipation, N (> 0)
  SimTK::Vec3 velocity_G;   // probe material point minus target material point, at point_G
  int probe_object = -1;    // object owning the probe (its support points), -1 for the robot
};

// A robot probe touching an object (ProbeContactForce::robot_contacts).
struct RobotProbeContact {
  SimTK::Vec3 point_G, normal_G;  // normal from the object towards the probe
  SimTK::Vec3 force_on_probe_G;   // normal + friction, N
  int pad = -1, tactile = -1;
};

struct Anchors {
  // Sticking points (in the target shape frame), sorted by key = probe * n_targets + target.
  std::vector<std::pair<int, SimTK::Vec3>> points;
};

class ProbeContactForce : public SimTK::Force::Custom::Implementation {
 public:
  ProbeContactForce(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::GeneralForceSubsystem& forces,
                    std::vector<Probe> probes, std::vector<ProbeGroup> groups,
                    std::vector<ProbeMaterial> materials, std::vector<Target> targets,
                    double stick_displacement, double stick_damping_time, double transition_velocity);

  // Calls visit(const ContactSample&) for every touching probe-target pair. State realized to Velocity.
  template <class Visit>
  void for_each_contact(const SimTK::State& s, Visit&& visit) const;
  // Tangential (friction) force on the probe for a sample.
  SimTK::Vec3 friction(const Anchors& anchors, const ContactSample& c) const;
  // Places, slides or drops friction anchors after a step. Writes the state only if something changed.
  void post_step(SimTK::State& s) const;

  TactileReading tactile(const SimTK::State& s, int finger, const SimTK::Transform& X_G_tip) const;
  double pad_normal_force(const SimTK::State& s) const;  // mean over the two jaws
  // Robot probes touching object `object` (Target::object). State realized to Velocity.
  std::vector<RobotProbeContact> robot_contacts(const SimTK::State& s, int object) const;
  // What the first failed force evaluation threw (empty if none), for the plant's fault reason.
  const std::string& first_error() const { return first_error_; }
  const std::vector<Probe>& probes() const { return probes_; }
  const std::vector<Target>& targets() const { return targets_; }

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces, SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override;
  void realizeTopology(SimTK::State& s) const override;

 private:
  const Anchors& anchors(const SimTK::State& s) const;
  void add_forces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces) const;
  // Pose and velocity of every body that carries probes or targets, fetched once per pass.
  struct Kinematics {
    SimTK::Transform X_GB;
    SimTK::Vec3 w, v;  // angular velocity, velocity of the body origin (ground)
    SimTK::Vec3 station_velocity(const SimTK::Vec3& p_G) const { return v + w % (p_G - X_GB.p()); }
  };
  void fetch_kinematics(const SimTK::State& s) const;
  int key(int probe, int target) const { return probe * static_cast<int>(targets_.size()) + target; }
  // Nearest point on the target surface to p (target shape frame). Sets inside and the outward normal.
  SimTK::Vec3 nearest(const Target& t, const SimTK::Vec3& p, bool& inside, SimTK::UnitVec3& normal) const;
  struct Friction {
    double mu_s = 0, mu_d = 0, mu_v = 0;  // combined coefficients of a probe material and a target
  };
  const Friction& friction_of(int material, int target) const {
    return friction_table_[static_cast<std::size_t>(material) * targets_.size() +
                           static_cast<std::size_t>(target)];
  }
  double mu_cap(const Friction& f, double slip_speed) const;

  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::GeneralForceSubsystem& forces_;
  std::vector<Probe> probes_;
  std::vector<ProbeGroup> groups_;
  std::vector<ProbeMaterial> materials_;
  std::vector<Target> targets_;
  std::vector<Friction> friction_table_;  // materials x targets
  double stick_displacement_;
  double stick_damping_time_;
  double transition_velocity_;
  std::vector<SimTK::MobilizedBodyIndex> bodies_;
  mutable std::vector<Kinematics> kinematics_;  // scratch, one per entry of bodies_
  mutable SimTK::DiscreteVariableIndex anchors_ix_;
  mutable std::string first_error_;
};

// ---------------------------------------------------------------------------------------------------

struct ObjectInfo {
  std::string name;
  SimTK::MobilizedBodyIndex mobod;
  SurfaceMesh surface;
  double mass = 0;
};

struct ToolInfo {
  SimTK::MobilizedBodyIndex sensor_body;
  SimTK::MobilizedBodyIndex tool_body;  // welded to the sensor; its M frame is the measurement frame
  SimTK::Transform X_tool_tcp;
  std::vector<SimTK::MobilizedBodyIndex> tip_body;  // hand: last link of each finger
  std::vector<SimTK::Vec3> tip_centre;              // in the tip body frame
};

}  // namespace gk::sim::detail

namespace gk::sim {

struct Plant::Impl {
  explicit Impl(const PlantConfig& cfg);

  PlantConfig config;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::ContactTrackerSubsystem tracker;
  SimTK::CompliantContactSubsystem contact;

  std::vector<SimTK::MobilizedBodyIndex> arm_links;     // DH frames 1..6
  std::vector<SimTK::MobilizedBodyIndex> robot_bodies;  // everything but the objects (for gravity torques)
  detail::ToolInfo tool;
  std::vector<detail::ObjectInfo> objects;
  detail::ActuatorForce* actuators = nullptr;           // owned by the force subsystem
  detail::ProbeContactForce* contact_probes = nullptr;  // owned by the force subsystem
  int hand_joint_base = -1;                             // index of hand joint 0 in the actuator joint list

  SimTK::Force::Gravity gravity;  // handle; the element is owned by the force subsystem
  std::unique_ptr<SimTK::Integrator> integrator;
  StepStats stats;
  std::string fault;

  // Building (plant_build.cpp).
  void build();
  void build_arm(SimTK::MobilizedBody& flange, std::vector<detail::JointInfo>& joints);
  void build_gripper(SimTK::MobilizedBody& tool, detail::GripperInfo& gripper,
                     std::vector<detail::Probe>& probes, std::vector<detail::ProbeGroup>& groups,
                     std::vector<detail::ProbeMaterial>& materials);
  void build_hand(SimTK::MobilizedBody& tool, std::vector<detail::JointInfo>& joints,
                  std::vector<detail::Probe>& probes, std::vector<detail::ProbeGroup>& groups,
                  std::vector<detail::ProbeMaterial>& materials);
  void build_objects(std::vector<detail::Target>& targets, std::vector<detail::Probe>& probes,
                     std::vector<detail::ProbeGroup>& groups, std::vector<detail::ProbeMaterial>& materials);
  void initialize_state();

  // Access.
  const SimTK::State& state() const { return integrator->getState(); }
  SimTK::State& upd_state() { return integrator->updAdvancedState(); }
  const SimTK::State& realized(SimTK::Stage stage) const;
  const SimTK::MobilizedBody& body(SimTK::MobilizedBodyIndex i) const { return matter.getMobilizedBody(i); }
  double gravity_generalized_force(const SimTK::State& s, const SimTK::MobilizedBody& mobod) const;
  JointServo suggest_servo(const SimTK::State& s, const detail::JointInfo& joint, double bandwidth_hz,
                           double damping_ratio) const;
  void reinitialize_integrator();
};

}  // namespace gk::sim
