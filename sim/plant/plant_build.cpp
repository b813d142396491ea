// Building the Simbody model of the plant from a PlantConfig.
#include <algorithm>
#include <cmath>
#include <set>

#include "sim/plant/detail/model.hpp"
#include "sim/plant/mesh_file.hpp"

namespace gk::sim {

using namespace SimTK;  // NOLINT: this file is Simbody model building throughout

using detail::to_transform;
using detail::to_vec3;

namespace {

Rotation rpy(const std::array<double, 3>& a) {
  return Rotation(a[2], ZAxis) * Rotation(a[1], YAxis) * Rotation(a[0], XAxis);
}

// A rotation taking z to the given unit axis (for Pin mobilizers, which turn about z).
Rotation z_to(const std::array<double, 3>& axis) {
  return Rotation(UnitVec3(axis[0], axis[1], axis[2]), ZAxis);
}

Inertia cylinder_inertia(double m, double r, double length, int axis) {
  const double ia = m * r * r / 2, ip = m * (3 * r * r + length * length) / 12;
  Vec3 d(ip, ip, ip);
  d[axis] = ia;
  return Inertia(d);
}

Inertia box_inertia(double m, const Vec3& size) {
  return Inertia(m / 12 *
                 Vec3(size[1] * size[1] + size[2] * size[2], size[0] * size[0] + size[2] * size[2],
                      size[0] * size[0] + size[1] * size[1]));
}

// Mass properties about the body origin from mass, centre of mass and inertia about the centre of mass,
// plus a massless rotor (reflected motor inertia) of `armature` about `axis_B`.
MassProperties mass_properties(double m, const Vec3& com, const Inertia& I_com, double armature = 0,
                               const UnitVec3& axis_B = UnitVec3(ZAxis)) {
  Inertia I = I_com.shiftFromMassCenter(com, m);
  if (armature > 0) {
    const Rotation R_BA(axis_B, ZAxis);  // rotor frame: z along the axis
    I += Inertia(Vec3(armature / 2, armature / 2, armature)).reexpress(~R_BA);
  }
  return MassProperties(m, com, I);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw PlantError("plant config: " + what);
}

void check_material(const ContactMaterialConfig& m, const std::string& where) {
  require(m.hertz_modulus_pa > 0 && m.foundation_pa_per_m > 0 && m.corner_stiffness_n_per_m > 0,
          where + ": stiffnesses must be > 0");
  require(m.dissipation_s_per_m >= 0, where + ": dissipation must be >= 0");
  require(m.mu_dynamic >= 0 && m.mu_static >= m.mu_dynamic && m.mu_viscous >= 0,
          where + ": friction needs mu_static >= mu_dynamic >= 0 and mu_viscous >= 0");
}

void check_material(const ProbeMaterialConfig& m, const std::string& where) {
  require(m.hertz_modulus_pa > 0 && m.foundation_pa_per_m > 0, where + ": stiffnesses must be > 0");
  require(m.dissipation_s_per_m >= 0, where + ": dissipation must be >= 0");
  require(m.mu_dynamic >= 0 && m.mu_static >= m.mu_dynamic && m.mu_viscous >= 0,
          where + ": friction needs mu_static >= mu_dynamic >= 0 and mu_viscous >= 0");
}

detail::ProbeMaterial probe_material(const ProbeMaterialConfig& m, bool sphere) {
  detail::ProbeMaterial p;
  p.stiffness = sphere ? m.hertz_modulus_pa : m.foundation_pa_per_m;
  p.dissipation = m.dissipation_s_per_m;
  p.mu_s = m.mu_static;
  p.mu_d = m.mu_dynamic;
  p.mu_v = m.mu_viscous;
  return p;
}

// Largest face edge of support meshes (one foundation spring per face): enough springs for a stable
// support polygon, few enough to stay cheap.
constexpr double kFoundationMaxEdge = 0.02;
// The table is this much stiffer than any object, so composite stiffness is the object's.
constexpr double kTableStiffness = 1e12;

void add_group(std::vector<detail::ProbeGroup>& groups, const std::vector<detail::Probe>& probes, int begin,
               MobilizedBodyIndex body) {
  detail::ProbeGroup g;
  g.body = body;
  g.begin = begin;
  g.end = static_cast<int>(probes.size());
  Vec3 lo(Infinity), hi(-Infinity);
  for (int i = g.begin; i < g.end; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], probes[static_cast<std::size_t>(i)].p_B[k]);
      hi[k] = std::max(hi[k], probes[static_cast<std::size_t>(i)].p_B[k]);
    }
  g.centre_B = (lo + hi) / 2;
  for (int i = g.begin; i < g.end; ++i) {
    const auto& p = probes[static_cast<std::size_t>(i)];
    g.radius = std::max(g.radius, (p.p_B - g.centre_B).norm() + p.radius);
  }
  groups.push_back(g);
}

}  // namespace

Plant::Impl::Impl(const PlantConfig& cfg)
    : config(cfg), matter(system), forces(system), tracker(system), contact(system, tracker) {
  build();
  initialize_state();
}

void Plant::Impl::build() {
  const PlantConfig& c = config;
  require(c.integrator.accuracy > 0 && c.integrator.accuracy < 1, "integrator.accuracy must be in (0, 1)");
  require(c.integrator.max_step_s > 0, "integrator.max_step_s must be > 0");
  require(c.integrator.constraint_tolerance > 0, "integrator.constraint_tolerance must be > 0");
  require(c.gravity.allFinite(), "gravity must be finite");
  require(c.contact.transition_velocity_m_s > 0, "contact.transition_velocity_m_s must be > 0");
  require(c.contact.stick_displacement_m > 0, "contact.stick_displacement_m must be > 0");
  require(c.contact.stick_damping_time_s >= 0, "contact.stick_damping_time_s must be >= 0");
  check_material(c.contact.objects, "contact.objects");
  for (int i = 0; i < ur5::kJoints; ++i)
    require(c.arm.calibration.link_length_scale[static_cast<std::size_t>(i)] > 0,
            "arm.calibration.link_length_scale must be > 0");

  const double g = c.gravity.norm();
  gravity = Force::Gravity(forces, matter, g > 0 ? UnitVec3(to_vec3(c.gravity)) : UnitVec3(-ZAxis), g);
  contact.setTransitionVelocity(c.contact.transition_velocity_m_s);

  // Table: a half-space (Simbody's occupies x > 0; turn it so its surface normal is +z).
  const ContactMaterialConfig& tm = c.contact.objects;
  matter.Ground().updBody().addContactSurface(
      Transform(Rotation(Pi / 2, YAxis), Vec3(0, 0, c.table.top_z)),
      ContactSurface(ContactGeometry::HalfSpace(),
                     ContactMaterial(kTableStiffness, tm.dissipation_s_per_m, tm.mu_static, tm.mu_dynamic,
                                     tm.mu_viscous)));

  std::vector<detail::JointInfo> joints;
  std::vector<detail::Probe> probes;
  std::vector<detail::ProbeGroup> groups;
  std::vector<detail::ProbeMaterial> materials;
  std::vector<detail::Target> targets;
  detail::GripperInfo gripper;

  MobilizedBody flange;
  build_arm(flange, joints);

  // F/T sensor: a rigid ring on the flange; the tool is welded to its far face, and the weld's reaction is
  // the measured wrench.
  const double t = c.ft_sensor.thickness_m;
  require(t > 0 && c.ft_sensor.mass_kg > 0, "ft_sensor mass and thickness must be > 0");
  Body::Rigid sensor_body(mass_properties(c.ft_sensor.mass_kg, Vec3(0, 0, t / 2),
                                          cylinder_inertia(c.ft_sensor.mass_kg, 0.045, t, 2)));
  MobilizedBody::Weld sensor(flange, Transform(), sensor_body, Transform());
  tool.sensor_body = sensor.getMobilizedBodyIndex();
  robot_bodies.push_back(tool.sensor_body);

  if (c.tool == ToolKind::kGripper) {
    const GripperConfig& gc = c.gripper;
    require(gc.housing_mass_kg > 0 && gc.jaw_mass_kg > 0 && gc.finger_length_m > gc.pad_height_m,
            "gripper masses must be > 0 and finger_length_m > pad_height_m");
    Body::Rigid housing(mass_properties(gc.housing_mass_kg, Vec3(0, 0, gc.housing_size.z() / 2),
                                        box_inertia(gc.housing_mass_kg, to_vec3(gc.housing_size))));
    MobilizedBody::Weld tool_mobod(sensor, Transform(Vec3(0, 0, t)), housing, Transform());
    tool.tool_body = tool_mobod.getMobilizedBodyIndex();
    build_gripper(tool_mobod, gripper, probes, groups, materials);
  } else if (c.tool == ToolKind::kHand) {
    const Vec3 box(allegro::kPalmBoxSize[0], allegro::kPalmBoxSize[1], allegro::kPalmBoxSize[2]);
    const Vec3 centre(allegro::kPalmBoxCenter[0], allegro::kPalmBoxCenter[1], allegro::kPalmBoxCenter[2]);
    Body::Rigid palm(mass_properties(allegro::kPalmMass, centre, box_inertia(allegro::kPalmMass, box)));
    MobilizedBody::Weld tool_mobod(sensor, Transform(Vec3(0, 0, t)), palm,
                                   Transform(Vec3(0, 0, -allegro::kPalmHeight)));
    tool.tool_body = tool_mobod.getMobilizedBodyIndex();
    hand_joint_base = static_cast<int>(joints.size());
    build_hand(tool_mobod, joints, probes, groups, materials);
  } else {
    Body::Rigid plate(mass_properties(0.05, Vec3(0, 0, 0.005), cylinder_inertia(0.05, 0.03, 0.01, 2)));
    MobilizedBody::Weld tool_mobod(sensor, Transform(Vec3(0, 0, t)), plate, Transform());
    tool.tool_body = tool_mobod.getMobilizedBodyIndex();
    robot_bodies.push_back(tool.tool_body);
    tool.X_tool_tcp = Transform();
  }

  // Targets of robot contact: the table, then every object part.
  detail::Target table;
  table.kind = detail::TargetKind::kPlane;
  table.body = GroundIndex;
  table.X_BS = Transform(Vec3(0, 0, c.table.top_z));
  table.mu_s = tm.mu_static;
  table.mu_d = tm.mu_dynamic;
  table.mu_v = tm.mu_viscous;
  targets.push_back(table);
  build_objects(targets, probes, groups, materials);

  auto* act = new detail::ActuatorForce(matter, forces, joints, gripper);
  Force::Custom actuator_force(forces, act);  // the subsystem adopts the implementation
  actuators = act;
  auto* probe_force = new detail::ProbeContactForce(
      matter, forces, probes, groups, materials, targets, c.contact.stick_displacement_m,
      c.contact.stick_damping_time_s, c.contact.transition_velocity_m_s);
  Force::Custom probe_handle(forces, probe_force);
  contact_probes = probe_force;
}

void Plant::Impl::build_arm(MobilizedBody& flange, std::vector<detail::JointInfo>& joints) {
  const ArmConfig& a = config.arm;
  // Cylinder approximations of the link inertias about their centres of mass: radius, length and the
  // axis (in DH frame i) along which the link extends. Masses and centres of mass are UR's.
  struct Shape {
    double r, len;
    int axis;
  };
  static constexpr std::array<Shape, 6> kShapes = {{{0.06, 0.15, 1},
                                                    {0.06, 0.425, 0},
                                                    {0.05, 0.392, 0},
                                                    {0.045, 0.12, 1},
                                                    {0.045, 0.12, 1},
                                                    {0.0375, 0.0345, 2}}};
  MobilizedBody parent = matter.Ground();
  for (int i = 0; i < ur5::kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double s = a.calibration.link_length_scale[k];
    const ur5::DhRow& dh = ur5::kDh[k];
    // Pin turns about the common z of F (DH frame i-1 on the parent) and M; the child frame is DH frame i.
    const Transform X_MB =
        Transform(Vec3(0, 0, dh.d * s)) * Transform(Rotation(dh.alpha, XAxis), Vec3(dh.a * s, 0, 0));
    const Transform X_BM = ~X_MB;
    const Vec3 com = s * Vec3(ur5::kLinkCom[k][0], ur5::kLinkCom[k][1], ur5::kLinkCom[k][2]);
    const double m = ur5::kLinkMass[k];
    Body::Rigid link(mass_properties(m, com,
                                     cylinder_inertia(m, kShapes[k].r, kShapes[k].len * s, kShapes[k].axis),
                                     a.armature[k], X_BM.z()));
    const Transform X_PF = i == 0 ? to_transform(a.base_pose) : Transform();
    MobilizedBody::Pin pin(parent, X_PF, link, X_BM);
    arm_links.push_back(pin.getMobilizedBodyIndex());
    robot_bodies.push_back(pin.getMobilizedBodyIndex());
    detail::JointInfo j;
    j.mobod = pin.getMobilizedBodyIndex();
    j.offset = a.calibration.joint_offset_rad[k];
    j.torque_limit = ur5::kTorqueLimit[k];
    j.damping = a.joint_damping[k];
    require(j.damping >= 0 && a.armature[k] >= 0, "arm joint damping and armature must be >= 0");
    joints.push_back(j);
    parent = pin;
  }
  flange = parent;
}

void Plant::Impl::build_gripper(MobilizedBody& housing, detail::GripperInfo& gripper,
                                std::vector<detail::Probe>& probes, std::vector<detail::ProbeGroup>& groups,
                                std::vector<detail::ProbeMaterial>& materials) {
  const GripperConfig& gc = config.gripper;
  check_material(gc.pad, "gripper.pad");
  require(gc.max_opening_m > 0 && gc.max_opening_rate_m_s > 0 && gc.max_current_a > 0 &&
              gc.force_constant_n_per_a > 0 && gc.servo_kp_n_per_m > 0 && gc.servo_kd_n_s_per_m >= 0 &&
              gc.drive_damping_n_s_per_m >= 0,
          "gripper stroke, rate, current, force constant and servo gains must be > 0");
  require(gc.pad_rows > 0 && gc.pad_cols > 0 && gc.pad_width_m > 0 && gc.pad_height_m > 0,
          "gripper pad grid must be non-empty");
  robot_bodies.push_back(housing.getMobilizedBodyIndex());
  const double z_pad = gc.housing_size.z() + gc.finger_length_m - gc.pad_height_m / 2;
  tool.X_tool_tcp = Transform(Vec3(0, 0, z_pad));

  // Jaw frame J: origin at the pad surface centre, +y away from the gripper centre, z along the tool.
  // The finger (20 mm wide, 15 mm thick) lies behind the pad surface (y > 0).
  const double thickness = 0.015, width = 0.02;
  const double z_root = -(gc.finger_length_m - gc.pad_height_m / 2), z_tip = gc.pad_height_m / 2;
  const Vec3 finger_size(width, thickness, gc.finger_length_m);
  const Vec3 finger_com(0, thickness / 2, (z_root + z_tip) / 2);
  Body::Rigid jaw_body(mass_properties(gc.jaw_mass_kg, finger_com, box_inertia(gc.jaw_mass_kg, finger_size)));

  materials.push_back(probe_material(gc.pad, false));
  const int pad_material = static_cast<int>(materials.size()) - 1;
  materials.push_back(probe_material(gc.pad, true));
  const int tip_material = static_cast<int>(materials.size()) - 1;

  for (int side = 0; side < 2; ++side) {
    // Sliders translate along x of F and M; F's x is the jaw's outward direction (+y or -y of the tool).
    const Rotation R_HF(side == 0 ? Pi / 2 : -Pi / 2, ZAxis);
    MobilizedBody::Slider jaw(housing, Transform(R_HF, Vec3(0, 0, z_pad)), jaw_body,
                              Transform(Rotation(Pi / 2, ZAxis)));
    gripper.jaw[side] = jaw.getMobilizedBodyIndex();
    robot_bodies.push_back(jaw.getMobilizedBodyIndex());

    const int begin = static_cast<int>(probes.size());
    const double area = gc.pad_width_m * gc.pad_height_m / (gc.pad_rows * gc.pad_cols);
    for (int r = 0; r < gc.pad_rows; ++r)
      for (int k = 0; k < gc.pad_cols; ++k) {
        detail::Probe p;
        p.kind = detail::ProbeKind::kPoint;
        p.p_B = Vec3(gc.pad_width_m * ((k + 0.5) / gc.pad_cols - 0.5), 0,
                     gc.pad_height_m * ((r + 0.5) / gc.pad_rows - 0.5));
        p.area = area;
        p.material = pad_material;
        p.pad = side;
        probes.push_back(p);
      }
    // Two spheres at the finger tip, so the fingers feel the table and object tops.
    for (double x : {-0.006, 0.006}) {
      detail::Probe p;
      p.kind = detail::ProbeKind::kSphere;
      p.radius = 0.005;
      p.p_B = Vec3(x, thickness / 2, z_tip - 0.004);
      p.material = tip_material;
      probes.push_back(p);
    }
    add_group(groups, probes, begin, jaw.getMobilizedBodyIndex());
  }
  // One motor drives both jaws: keep their coordinates equal.
  Constraint::CoordinateCoupler coupler(matter, new Function::Linear(Vector(Vec3(1, -1, 0))),
                                        std::vector<MobilizedBodyIndex>{gripper.jaw[0], gripper.jaw[1]},
                                        std::vector<MobilizerQIndex>{MobilizerQIndex(0), MobilizerQIndex(0)});
  (void)coupler;
  // End stops of the stroke, one per jaw (the coupler alone would load one jaw's stop with both forces).
  for (const MobilizedBodyIndex jaw : gripper.jaw) {
    Force::MobilityLinearStop stop(forces, matter.getMobilizedBody(jaw), MobilizerQIndex(0), 1e6, 1.0, 0.0,
                                   gc.max_opening_m / 2);
    (void)stop;
  }

  gripper.present = true;
  gripper.force_constant = gc.force_constant_n_per_a;
  gripper.max_current = gc.max_current_a;
  gripper.max_rate = gc.max_opening_rate_m_s;
  gripper.max_opening = gc.max_opening_m;
  gripper.kp = gc.servo_kp_n_per_m;
  gripper.kd = gc.servo_kd_n_s_per_m;
  gripper.damping = gc.drive_damping_n_s_per_m;
}

void Plant::Impl::build_hand(MobilizedBody& palm, std::vector<detail::JointInfo>& joints,
                             std::vector<detail::Probe>& probes, std::vector<detail::ProbeGroup>& groups,
                             std::vector<detail::ProbeMaterial>& materials) {
  const HandConfig& hc = config.hand;
  check_material(hc.tip, "hand.tip");
  require(hc.fingertip_radius_m > 0 && hc.torque_limit_n_m > 0 && hc.joint_stop_stiffness_n_m_per_rad >= 0,
          "hand fingertip radius and torque limit must be > 0");
  robot_bodies.push_back(palm.getMobilizedBodyIndex());
  // TCP: on the palm's inner face at the finger base height.
  tool.X_tool_tcp = Transform(Vec3(allegro::kPalmBoxCenter[0] + allegro::kPalmBoxSize[0] / 2, 0, 0));

  materials.push_back(probe_material(hc.tip, true));
  const int sphere_material = static_cast<int>(materials.size()) - 1;
  materials.push_back(probe_material(hc.tip, false));
  const int point_material = static_cast<int>(materials.size()) - 1;

  const Vec3 link_box(0.0196, 0.0275, 0);
  for (int f = 0; f < allegro::kFingers; ++f) {
    MobilizedBody parent = palm;
    for (int j = 0; j < allegro::kJointsPerFinger; ++j) {
      const auto& row = allegro::kFingerJoints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)];
      const auto hj = static_cast<std::size_t>(allegro::kJointsPerFinger * f + j);
      const bool last = j == allegro::kJointsPerFinger - 1;
      const Rotation R_axis = z_to(row.axis);
      const Transform X_PJ(rpy(row.origin_rpy),
                           Vec3(row.origin_xyz[0], row.origin_xyz[1], row.origin_xyz[2]));
      // Link frame = URDF child frame = joint frame at q = 0; the link extends along its z.
      double m = row.child_mass;
      Vec3 com(0, 0, row.child_length / 2);
      Inertia I = box_inertia(m, Vec3(link_box[0], link_box[1], row.child_length));
      const double tip_z = allegro::kTipOffset[static_cast<std::size_t>(f)];
      if (last) {  // lump the tip into the last link
        const Vec3 tip(0, 0, tip_z);
        const double mt = allegro::kTipMass, mtot = m + mt;
        const Vec3 c = (m * com + mt * tip) / mtot;
        I = I.shiftFromMassCenter(c - com, m) +
            Inertia(Vec3(0.4 * mt * hc.fingertip_radius_m * hc.fingertip_radius_m))
                .shiftFromMassCenter(c - tip, mt);
        m = mtot;
        com = c;
      }
      require(hc.armature[hj] >= 0 && hc.joint_damping[hj] >= 0,
              "hand joint damping and armature must be >= 0");
      Body::Rigid link(mass_properties(m, com, I, hc.armature[hj], UnitVec3(R_axis.z())));
      MobilizedBody::Pin pin(parent, X_PJ * Transform(R_axis), link, Transform(R_axis));
      robot_bodies.push_back(pin.getMobilizedBodyIndex());
      detail::JointInfo info;
      info.mobod = pin.getMobilizedBodyIndex();
      info.torque_limit = hc.torque_limit_n_m;
      info.damping = hc.joint_damping[hj];
      joints.push_back(info);
      if (hc.joint_stop_stiffness_n_m_per_rad > 0) {
        Force::MobilityLinearStop stop(forces, pin, MobilizerQIndex(0), hc.joint_stop_stiffness_n_m_per_rad,
                                       0.5, row.lower, row.upper);
        (void)stop;
      }

      const int begin = static_cast<int>(probes.size());
      if (last) {
        detail::Probe p;
        p.kind = detail::ProbeKind::kSphere;
        p.p_B = Vec3(0, 0, tip_z);
        p.radius = hc.fingertip_radius_m;
        p.material = sphere_material;
        p.tactile = f;
        probes.push_back(p);
        tool.tip_body.push_back(pin.getMobilizedBodyIndex());
        tool.tip_centre.push_back(p.p_B);
      } else if (hc.link_contact && row.child_length >= 0.03) {
        detail::Probe p;
        p.kind = detail::ProbeKind::kSphere;
        p.p_B = Vec3(0, 0, row.child_length / 2);
        p.radius = 0.011;
        p.material = sphere_material;
        probes.push_back(p);
      }
      if (static_cast<int>(probes.size()) > begin)
        add_group(groups, probes, begin, pin.getMobilizedBodyIndex());
      parent = pin;
    }
  }
  if (hc.link_contact) {  // palm inner face (+x), a 4 x 6 grid of pad points
    const int begin = static_cast<int>(probes.size());
    const double x = allegro::kPalmBoxCenter[0] + allegro::kPalmBoxSize[0] / 2;
    const double w = 0.09, h = 0.08, z0 = -0.088;
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 4; ++k) {
        detail::Probe p;
        p.kind = detail::ProbeKind::kPoint;
        p.p_B = Vec3(x, w * ((k + 0.5) / 4 - 0.5), z0 + h * (r + 0.5) / 6);
        p.area = w * h / 24;
        p.material = point_material;
        probes.push_back(p);
      }
    add_group(groups, probes, begin, palm.getMobilizedBodyIndex());
  }
}

void Plant::Impl::build_objects(std::vector<detail::Target>& targets, std::vector<detail::Probe>& probes,
                                std::vector<detail::ProbeGroup>& groups,
                                std::vector<detail::ProbeMaterial>& materials) {
  std::set<std::string> names;
  for (std::size_t oi = 0; oi < config.objects.size(); ++oi) {
    const ObjectConfig& oc = config.objects[oi];
    const std::string where = "object '" + oc.name + "'";
    require(!oc.name.empty(), "object " + std::to_string(oi) + " has no name");
    require(names.insert(oc.name).second, where + " is defined twice");
    require(!oc.parts.empty(), where + " has no parts");
    require(oc.mass_kg > 0, where + ": mass_kg must be > 0");
    check_material(oc.material, where);

    struct Part {
      double volume;
      Eigen::Vector3d centroid;      // object frame
      Eigen::Matrix3d unit_inertia;  // about its centroid, object axes
      ContactGeometry geometry;      // Simbody contact (boxes, spheres, ellipsoids) and mesh queries
      double stiffness = 0;          // of the Simbody contact surface
      detail::Target target;
      SurfaceMesh mesh;          // part frame
      SurfaceMesh support_mesh;  // refined; its face centroids touch the table and other objects
      bool simbody_contact = true;
    };
    std::vector<Part> parts;
    for (std::size_t pi = 0; pi < oc.parts.size(); ++pi) {
      const ShapeConfig& sc = oc.parts[pi];
      const std::string pwhere = where + " part " + std::to_string(pi);
      Part part;
      detail::Target& t = part.target;
      Eigen::Matrix3d I_local = Eigen::Matrix3d::Zero();  // unit inertia about the part centroid, part axes
      Eigen::Vector3d centroid_local = Eigen::Vector3d::Zero();
      const Eigen::Vector3d& s = sc.size;
      switch (sc.kind) {
        case ShapeKind::kBox: {
          require(s.minCoeff() > 0, pwhere + ": box size must be > 0");
          part.volume = s.prod();
          I_local.diagonal() = Eigen::Vector3d(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(),
                                               s.x() * s.x() + s.y() * s.y()) /
                               12;
          part.geometry = ContactGeometry::Brick(to_vec3(s / 2));
          part.stiffness = oc.material.corner_stiffness_n_per_m;
          part.mesh = make_box_mesh(s);
          t.kind = detail::TargetKind::kBox;
          t.size = to_vec3(s / 2);
          t.bound_radius = (s / 2).norm();
          part.support_mesh = make_box_mesh(s, kFoundationMaxEdge);  // for other objects
          break;
        }
        case ShapeKind::kSphere: {
          const double r = s.x();
          require(r > 0, pwhere + ": sphere radius must be > 0");
          part.volume = 4.0 / 3.0 * Pi * r * r * r;
          I_local.diagonal().setConstant(0.4 * r * r);
          part.geometry = ContactGeometry::Sphere(r);
          part.stiffness = oc.material.hertz_modulus_pa;
          part.mesh = make_ellipsoid_mesh(Eigen::Vector3d::Constant(r));
          t.kind = detail::TargetKind::kSphere;
          t.size = Vec3(r);
          t.bound_radius = r;
          break;
        }
        case ShapeKind::kEllipsoid: {
          require(s.minCoeff() > 0, pwhere + ": ellipsoid semi-axes must be > 0");
          part.volume = 4.0 / 3.0 * Pi * s.prod();
          I_local.diagonal() = Eigen::Vector3d(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(),
                                               s.x() * s.x() + s.y() * s.y()) /
                               5;
          part.geometry = ContactGeometry::Ellipsoid(to_vec3(s));
          part.stiffness = oc.material.hertz_modulus_pa;
          part.mesh = make_ellipsoid_mesh(s);
          t.kind = detail::TargetKind::kEllipsoid;
          t.size = to_vec3(s);
          t.bound_radius = s.maxCoeff();
          break;
        }
        case ShapeKind::kCylinder: {
          const double r = s.x(), len = s.z();
          require(r > 0 && len > 0, pwhere + ": cylinder radius and length must be > 0");
          part.volume = Pi * r * r * len;
          I_local.diagonal() =
              Eigen::Vector3d((3 * r * r + len * len) / 12, (3 * r * r + len * len) / 12, r * r / 2);
          part.mesh = make_cylinder_mesh(r, len);
          t.kind = detail::TargetKind::kCylinder;
          t.size = Vec3(r, r, len / 2);
          t.bound_radius = std::sqrt(r * r + len * len / 4);
          break;
        }
        case ShapeKind::kMesh: {
          if (!sc.mesh_file.empty()) {
            MeshLoadResult loaded = load_mesh_file(sc.mesh_file, sc.mesh_scale);
            if (!loaded.ok()) throw PlantError(loaded.error);
            part.mesh = std::move(loaded.mesh);
          } else {
            part.mesh = sc.mesh;
            if (compute_mass_properties(part.mesh).volume < 0) flip_faces(part.mesh);
            const std::string problem = check_closed_mesh(part.mesh);
            require(problem.empty(), pwhere + ": mesh " + problem);
          }
          const MeshMassProperties mp = compute_mass_properties(part.mesh);
          require(mp.volume > 1e-12, pwhere + ": mesh encloses no volume");
          part.volume = mp.volume;
          centroid_local = mp.centroid;
          I_local = mp.unit_inertia;
          t.kind = detail::TargetKind::kMesh;
          break;
        }
      }
      if (sc.kind == ShapeKind::kCylinder || sc.kind == ShapeKind::kMesh) {
        // Elastic foundation on the table and other objects through support points (see ProbeContactForce).
        part.support_mesh = sc.kind == ShapeKind::kCylinder
                                ? make_cylinder_mesh(s.x(), s.z(), kFoundationMaxEdge)
                                : refine_mesh(part.mesh, kFoundationMaxEdge);
        part.simbody_contact = false;
        if (sc.kind == ShapeKind::kMesh) {
          Array_<Vec3> vertices;
          Array_<int> faces;
          for (const auto& v : part.mesh.vertices) vertices.push_back(to_vec3(v));
          for (const auto& f : part.mesh.faces)
            for (int i : f) faces.push_back(i);
          part.geometry = ContactGeometry::TriangleMesh(vertices, faces);  // nearest-point queries
          t.geometry = std::make_shared<ContactGeometry>(part.geometry);
          Eigen::Vector3d lo = part.mesh.vertices.front(), hi = lo;
          for (const auto& v : part.mesh.vertices) {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
          }
          const Eigen::Vector3d c = (lo + hi) / 2;
          double r = 0;
          for (const auto& v : part.mesh.vertices) r = std::max(r, (v - c).norm());
          t.bound_centre_S = to_vec3(c);
          t.bound_radius = r;
        }
      }
      const Eigen::Matrix3d R = sc.pose.linear();
      part.centroid = sc.pose * centroid_local;
      part.unit_inertia = R * I_local * R.transpose();
      t.X_BS = to_transform(sc.pose);
      t.mu_s = oc.material.mu_static;
      t.mu_d = oc.material.mu_dynamic;
      t.mu_v = oc.material.mu_viscous;
      t.object = static_cast<int>(oi);
      parts.push_back(std::move(part));
    }

    // Uniform density over the parts (overlaps counted twice; parts are meant to touch, not overlap much).
    double volume = 0;
    for (const Part& p : parts) volume += p.volume;
    const double density = oc.mass_kg / volume;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (const Part& p : parts) com += density * p.volume * p.centroid;
    com /= oc.mass_kg;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (const Part& p : parts) {
      const double m = density * p.volume;
      const Eigen::Vector3d d = p.centroid - com;
      I += m * p.unit_inertia + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    const Eigen::Matrix3d Is = (I + I.transpose()) / 2;
    const Mat33 I_com(Is(0, 0), Is(0, 1), Is(0, 2), Is(1, 0), Is(1, 1), Is(1, 2), Is(2, 0), Is(2, 1),
                      Is(2, 2));
    Body::Rigid body(mass_properties(oc.mass_kg, to_vec3(com), Inertia(I_com)));

    detail::ObjectInfo info;
    info.name = oc.name;
    info.mass = oc.mass_kg;
    const ContactMaterialConfig& m = oc.material;
    for (std::size_t pi = 0; pi < parts.size(); ++pi) {
      Part& p = parts[pi];
      if (p.simbody_contact)
        body.addContactSurface(
            to_transform(oc.parts[pi].pose),
            ContactSurface(p.geometry, ContactMaterial(p.stiffness, m.dissipation_s_per_m, m.mu_static,
                                                       m.mu_dynamic, m.mu_viscous)));
      info.surface.append(p.mesh, oc.parts[pi].pose);
    }
    MobilizedBody::Free free(matter.Ground(), Transform(), body, Transform());
    info.mobod = free.getMobilizedBodyIndex();
    for (Part& p : parts) {
      p.target.body = info.mobod;
      p.target.supported = !p.support_mesh.faces.empty();
      targets.push_back(p.target);
    }
    // Sphere parts meet supported parts of other objects as Hertz probes.
    for (std::size_t pi = 0; pi < parts.size(); ++pi) {
      if (oc.parts[pi].kind != ShapeKind::kSphere) continue;
      detail::ProbeMaterial hertz;
      hertz.stiffness = m.hertz_modulus_pa;
      hertz.dissipation = m.dissipation_s_per_m;
      hertz.mu_s = m.mu_static;
      hertz.mu_d = m.mu_dynamic;
      hertz.mu_v = m.mu_viscous;
      materials.push_back(hertz);
      const int begin = static_cast<int>(probes.size());
      detail::Probe pr;
      pr.kind = detail::ProbeKind::kSphere;
      pr.p_B = to_vec3(oc.parts[pi].pose.translation());
      pr.radius = oc.parts[pi].size.x();
      pr.material = static_cast<int>(materials.size()) - 1;
      probes.push_back(pr);
      add_group(groups, probes, begin, info.mobod);
      groups.back().object = static_cast<int>(oi);
      groups.back().touches_table = false;
      groups.back().sphere_part = true;
    }
    // Support points of box, mesh and cylinder parts: one per support-mesh face, in the object frame.
    detail::ProbeMaterial support;
    support.stiffness = m.foundation_pa_per_m;
    support.dissipation = m.dissipation_s_per_m;
    support.mu_s = m.mu_static;
    support.mu_d = m.mu_dynamic;
    support.mu_v = m.mu_viscous;
    for (std::size_t pi = 0; pi < parts.size(); ++pi) {
      const SurfaceMesh& sm = parts[pi].support_mesh;
      if (sm.faces.empty()) continue;
      if (materials.empty() ||
          !(materials.back().stiffness == support.stiffness &&
            materials.back().dissipation == support.dissipation && materials.back().mu_s == support.mu_s &&
            materials.back().mu_d == support.mu_d && materials.back().mu_v == support.mu_v))
        materials.push_back(support);
      const int material = static_cast<int>(materials.size()) - 1;
      const int begin = static_cast<int>(probes.size());
      for (const auto& f : sm.faces) {
        const Eigen::Vector3d a = sm.vertices[f[0]], b = sm.vertices[f[1]], c = sm.vertices[f[2]];
        detail::Probe pr;
        pr.kind = detail::ProbeKind::kPoint;
        pr.p_B = to_vec3(oc.parts[pi].pose * ((a + b + c) / 3));
        pr.area = (b - a).cross(c - a).norm() / 2;
        pr.material = material;
        probes.push_back(pr);
      }
      add_group(groups, probes, begin, info.mobod);
      groups.back().object = static_cast<int>(oi);
      groups.back().touches_table = oc.parts[pi].kind != ShapeKind::kBox;
    }
    objects.push_back(std::move(info));
  }
}

}  // namespace gk::sim
