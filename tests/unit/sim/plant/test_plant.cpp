#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "sim/plant/objects.hpp"
#include "sim/plant/plant.hpp"
#include "tests/unit/sim/plant/plant_test_support.hpp"

namespace gk::sim {
namespace {

constexpr double kG = 9.80665;
const test::Joints kHome = {0.0, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0.0};

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

void run(Plant& plant, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  for (int k = 0; k < n; ++k) ASSERT_EQ(plant.step(1e-3), Status::kOk) << plant.fault_reason();
}

// Flange offset of the gripper TCP along the tool axis: sensor + housing + finger - half pad.
double gripper_tcp_offset(const PlantConfig& c) {
  return c.ft_sensor.thickness_m + c.gripper.housing_size.z() + c.gripper.finger_length_m -
         c.gripper.pad_height_m / 2;
}

// A plant whose gripper TCP starts at `tcp` with the tool pointing down and a 40 x 50 x 80 mm box on the
// table between the open jaws (its 50 mm side along the jaw axis).
struct GraspScene {
  PlantConfig config;
  test::Joints q;
  Eigen::Vector3d tcp;
  double box_mass = 0.3;
};

GraspScene make_grasp_scene(double box_mass = 0.3) {
  GraspScene s;
  s.tcp = Eigen::Vector3d(-0.45, -0.11, 0.045);
  s.box_mass = box_mass;
  s.q = test::dh_inverse(test::tool_down(s.tcp + Eigen::Vector3d(0, 0, gripper_tcp_offset(s.config))), kHome);
  s.config.arm.initial_q = s.q;
  const Eigen::Vector3d jaw_axis = test::dh_forward(s.q).linear().col(1);
  const double yaw = std::atan2(jaw_axis.y(), jaw_axis.x()) - M_PI / 2;  // box y along the jaw axis
  s.config.objects.push_back(make_box_object("box", Eigen::Vector3d(0.04, 0.05, 0.08), box_mass,
                                             at(s.tcp.x(), s.tcp.y(), 0.0, yaw)));
  return s;
}

// ---------------------------------------------------------------------------------------------------

TEST(Plant, DefaultPlantHoldsItsPoseAndReadsTheToolWeight) {
  Plant plant{PlantConfig{}};
  const Wrench w0 = plant.ft_wrench();
  run(plant, 0.5);
  for (int i = 0; i < Plant::kArmJoints; ++i)
    EXPECT_NEAR(plant.joint_position(i), kHome[static_cast<std::size_t>(i)], 2e-3) << "joint " << i;
  EXPECT_NEAR(plant.gripper_opening_m(), 0.069, 1e-4);
  // Tool pointing down, sensor z down: the tool's weight (housing + jaws) reads as +z.
  const double tool_mass = plant.config().gripper.housing_mass_kg + 2 * plant.config().gripper.jaw_mass_kg;
  EXPECT_NEAR(w0[2], tool_mass * kG, 1e-6);
  EXPECT_NEAR(plant.ft_wrench()[2], tool_mass * kG, 0.02);
  EXPECT_NEAR(plant.time(), 0.5, 1e-12);
  EXPECT_EQ(plant.step(0.0), Status::kInvalid);
  EXPECT_EQ(plant.step(-1e-3), Status::kInvalid);
}

TEST(Plant, ObjectAtRestOnTheTableStaysWithinAMillimetreOverTenSeconds) {
  PlantConfig c;
  c.objects.push_back(make_builtin_object(BuiltinObject::kZwiebackBox, at(0.4, 0.2, 0.0, 0.3)));
  Plant plant(c);
  run(plant, 0.2);  // settle onto the contact
  const Eigen::Vector3d p0 = plant.object_pose(0).translation();
  EXPECT_NEAR(p0.z(), 0.0, 1e-4);  // rests on its bottom face (tens of micrometres of compliance)
  run(plant, 10.0);
  const Eigen::Vector3d p1 = plant.object_pose(0).translation();
  EXPECT_LT((p1 - p0).norm(), 1e-3);
  EXPECT_LT(plant.object_velocity(0).norm(), 1e-3);
}

TEST(Plant, EveryBuiltinObjectRestsOnTheTable) {
  PlantConfig c;
  const auto& names = builtin_object_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    c.objects.push_back(make_builtin_object(static_cast<BuiltinObject>(i),
                                            at(0.25 + 0.2 * double(i % 3), -0.3 + 0.3 * double(i / 3), 0.0)));
  // A user mesh: a closed box surface given as data.
  ObjectConfig mesh_object;
  mesh_object.name = "mesh_box";
  ShapeConfig part;
  part.kind = ShapeKind::kMesh;
  part.mesh = make_box_mesh(Eigen::Vector3d(0.06, 0.06, 0.04), 0.01);
  part.pose = at(0, 0, 0.02);
  mesh_object.parts = {part};
  mesh_object.mass_kg = 0.2;
  mesh_object.pose = at(0.85, 0.3, 0.0);
  c.objects.push_back(mesh_object);
  Plant plant(c);
  run(plant, 0.3);  // settle onto the contacts
  std::vector<Eigen::Vector3d> p0;
  for (int i = 0; i < plant.object_count(); ++i) p0.push_back(plant.object_pose(i).translation());
  run(plant, 1.0);
  for (int i = 0; i < plant.object_count(); ++i) {
    EXPECT_LT((plant.object_pose(i).translation() - p0[static_cast<std::size_t>(i)]).norm(), 1e-3)
        << plant.object_name(i);
    EXPECT_NEAR(p0[static_cast<std::size_t>(i)].z(), 0.0, 2e-4) << plant.object_name(i);
    EXPECT_FALSE(plant.object_surface(i).empty());
  }
}

TEST(Plant, ObjectsStackOnEachOther) {
  // A flat tray with a ball, the salt cylinder and a small box on top (sphere-box, cylinder-box and
  // box-box contact between objects).
  PlantConfig c;
  c.objects.push_back(make_box_object("tray", Eigen::Vector3d(0.3, 0.3, 0.04), 0.5, at(0.45, 0.0, 0.0)));
  c.objects.push_back(make_builtin_object(BuiltinObject::kBall, at(0.37, -0.08, 0.04)));
  c.objects.push_back(make_builtin_object(BuiltinObject::kSaltCylinder, at(0.53, -0.08, 0.04)));
  c.objects.push_back(
      make_box_object("cube", Eigen::Vector3d(0.05, 0.05, 0.05), 0.1, at(0.45, 0.08, 0.04, 0.4)));
  Plant plant(c);
  run(plant, 0.3);
  std::vector<Eigen::Vector3d> p0;
  for (int i = 0; i < plant.object_count(); ++i) p0.push_back(plant.object_pose(i).translation());
  run(plant, 1.0);
  for (int i = 1; i < plant.object_count(); ++i) {
    EXPECT_NEAR(p0[static_cast<std::size_t>(i)].z(), 0.04, 2e-4) << plant.object_name(i);  // on the tray
    // The ball rolls freely: the loaded tray tilts by micro-radians on its corner springs.
    const double allowed = plant.object_name(i) == "ball" ? 5e-3 : 1e-3;
    EXPECT_LT((plant.object_pose(i).translation() - p0[static_cast<std::size_t>(i)]).norm(), allowed)
        << plant.object_name(i);
    EXPECT_NEAR(plant.object_pose(i).translation().z(), 0.04, 2e-4) << plant.object_name(i);
  }
}

TEST(Plant, UserMeshFileObjectRestsOnTheTable) {
  PlantConfig c;
  ObjectConfig wedge;
  wedge.name = "wedge";
  ShapeConfig part;
  part.kind = ShapeKind::kMesh;
  part.mesh_file = std::string(GK_SOURCE_DIR) + "/config/objects/wedge.obj";
  part.mesh_scale = 0.001;  // the file is in millimetres
  wedge.parts = {part};
  wedge.mass_kg = 0.05;
  wedge.pose = at(0.4, 0.3, 0.0, 0.7);
  c.objects.push_back(wedge);
  Plant plant(c);
  const int w = plant.find_object("wedge");
  ASSERT_GE(w, 0);
  EXPECT_EQ(plant.object_surface(w).faces.size(), 8u);  // the surface as loaded (contact uses a refined copy)
  run(plant, 0.3);
  const Eigen::Isometry3d p0 = plant.object_pose(w);
  EXPECT_NEAR(p0.translation().z(), 0.0, 1e-4);
  run(plant, 1.0);
  EXPECT_LT((plant.object_pose(w).translation() - p0.translation()).norm(), 1e-3);
  EXPECT_GT(plant.object_pose(w).linear().col(2).z(), 0.9999);  // stands flat, does not rock
}

TEST(Plant, ReleasedObjectFallsAtG) {
  PlantConfig c;
  ObjectConfig ball = make_builtin_object(BuiltinObject::kBall, at(0.4, 0.3, 0.5));
  ball.fixed = true;
  c.objects.push_back(ball);
  Plant plant(c);
  run(plant, 0.1);
  EXPECT_TRUE(plant.object_fixed(0));
  EXPECT_NEAR(plant.object_pose(0).translation().z(), 0.5, 1e-12);  // held
  ASSERT_EQ(plant.set_object_fixed("ball", false), Status::kOk);
  EXPECT_EQ(plant.set_object_fixed("no_such_object", false), Status::kInvalid);
  const double t = 0.25;
  run(plant, t);
  const double drop = 0.5 - plant.object_pose(0).translation().z();
  EXPECT_NEAR(drop, 0.5 * kG * t * t, 0.02 * 0.5 * kG * t * t);
  EXPECT_NEAR(-plant.object_velocity(0)[5], kG * t, 0.02 * kG * t);
  // Caught again in mid-air.
  ASSERT_EQ(plant.set_object_fixed("ball", true), Status::kOk);
  const double z = plant.object_pose(0).translation().z();
  run(plant, 0.05);
  EXPECT_NEAR(plant.object_pose(0).translation().z(), z, 1e-12);
}

TEST(Plant, GripperClosesOnABoxStopsAtItsWidthAndBuildsForce) {
  GraspScene scene = make_grasp_scene();
  Plant plant(scene.config);
  run(plant, 0.1);
  const double current = 1.0;
  plant.command_gripper_velocity(-0.05, current);
  double last_force = 0;
  bool monotonic = true;
  double contact_time = -1;
  for (int k = 0; k < 900; ++k) {
    ASSERT_EQ(plant.step(), Status::kOk) << plant.fault_reason();
    const double f = plant.gripper_force_n();
    if (contact_time < 0 && plant.gripper_contact_force_n() > 1.0) contact_time = plant.time();
    if (contact_time > 0 && plant.time() > contact_time + 0.02) {  // after the touch-down transient
      monotonic = monotonic && f >= last_force - 1e-6;
      last_force = f;
    }
  }
  EXPECT_GT(contact_time, 0.3);  // 19 mm of travel at 50 mm/s before touching
  EXPECT_TRUE(monotonic);
  EXPECT_NEAR(plant.gripper_opening_m(), 0.050, 1e-3);
  EXPECT_NEAR(plant.gripper_velocity(), 0.0, 1e-4);
  const double kf = scene.config.gripper.force_constant_n_per_a;
  EXPECT_NEAR(plant.gripper_force_n(), kf * current, 0.01 * kf * current);  // blocked: at the current limit
  EXPECT_NEAR(plant.gripper_current_a(), current, 0.01);
  EXPECT_NEAR(plant.gripper_contact_force_n(), plant.gripper_force_n(), 0.02 * plant.gripper_force_n());
  // Re-sending the same command (as a device does every cycle) keeps the force.
  plant.command_gripper_velocity(-0.05, current);
  run(plant, 0.01);
  EXPECT_NEAR(plant.gripper_force_n(), kf * current, 0.01 * kf * current);
}

// The grasp scene's box as a triangle mesh (the probes' mesh path: pads that start 19 mm away and close at
// 50 mm/s touch when the analytic box's pads do, and stop at the same width).
TEST(Plant, GripperClosesOnAMeshBoxAsOnTheAnalyticBox) {
  auto close_on = [](bool mesh) {
    GraspScene scene = make_grasp_scene();
    if (mesh) {
      ShapeConfig& part = scene.config.objects.front().parts.front();
      const Eigen::Vector3d h = part.size / 2;
      part.kind = ShapeKind::kMesh;
      for (int i = 0; i < 8; ++i)
        part.mesh.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                        (i & 4) ? h.z() : -h.z());
      part.mesh.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                         {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    }
    Plant plant(scene.config);
    run(plant, 0.1);
    plant.command_gripper_velocity(-0.05, 1.0);
    double contact_time = -1;
    for (int k = 0; k < 700; ++k) {
      EXPECT_EQ(plant.step(), Status::kOk) << plant.fault_reason();
      if (contact_time < 0 && plant.gripper_contact_force_n() > 1.0) contact_time = plant.time();
    }
    return std::make_pair(contact_time, plant.gripper_opening_m());
  };
  const auto [t_box, w_box] = close_on(false);
  const auto [t_mesh, w_mesh] = close_on(true);
  EXPECT_GT(t_box, 0.3);
  EXPECT_NEAR(t_mesh, t_box, 0.003);
  EXPECT_NEAR(w_mesh, 0.050, 1e-3);
  EXPECT_NEAR(w_mesh, w_box, 2e-4);
}

TEST(Plant, EmptyGripperClosesFullyAtRatedSpeed) {
  PlantConfig c;
  Plant plant(c);
  plant.command_gripper_velocity(-1.0, 2.0);  // clamped to the rated 82 mm/s
  run(plant, 0.3);
  EXPECT_NEAR(plant.gripper_velocity(), -0.082, 1e-3);
  run(plant, 1.0);
  EXPECT_NEAR(plant.gripper_opening_m(), 0.0, 5e-4);  // against the end stops (stiff springs)
  EXPECT_NEAR(plant.gripper_force_n(), 2.0 * c.gripper.force_constant_n_per_a, 1.0);
  plant.command_gripper_position(0.03, 0.05, 2.0);
  run(plant, 1.0);
  EXPECT_NEAR(plant.gripper_opening_m(), 0.03, 2e-4);
}

TEST(Plant, HeldObjectIsLiftedByFrictionAndTheFtSensorReadsItsWeight) {
  GraspScene scene = make_grasp_scene(0.3);
  Plant plant(scene.config);
  run(plant, 0.1);
  // Tare in world axes: the gripper alone.
  const Eigen::Vector3d tare = plant.ft_sensor_pose().linear() * plant.ft_wrench().head<3>();
  plant.command_gripper_velocity(-0.05, 0.5);  // 28.6 N per jaw
  run(plant, 0.9);
  ASSERT_NEAR(plant.gripper_opening_m(), 0.050, 1e-3);
  const Eigen::Vector3d box0 = plant.object_pose(0).translation();
  const test::Joints lifted = test::dh_inverse(
      test::tool_down(scene.tcp + Eigen::Vector3d(0, 0, gripper_tcp_offset(scene.config) + 0.1)), scene.q);
  test::move_arm(plant, lifted, 1.0, 0.5);
  const Eigen::Vector3d box1 = plant.object_pose(0).translation();
  EXPECT_NEAR(box1.z() - box0.z(), 0.1, 2e-3);  // came along
  const Eigen::Isometry3d tcp_to_box = plant.tcp_pose().inverse() * plant.object_pose(0);
  run(plant, 1.0);
  const Eigen::Isometry3d tcp_to_box_later = plant.tcp_pose().inverse() * plant.object_pose(0);
  EXPECT_LT((tcp_to_box_later.translation() - tcp_to_box.translation()).norm(), 2e-4);  // sticks, no creep
  const Eigen::Vector3d f = plant.ft_sensor_pose().linear() * plant.ft_wrench().head<3>();
  const double weight = -(f.z() - tare.z());
  EXPECT_NEAR(weight, scene.box_mass * kG, 0.05 * scene.box_mass * kG);
  EXPECT_LT(std::hypot(f.x() - tare.x(), f.y() - tare.y()), 0.05);
}

// Coulomb friction at mu = 0.5 on two pads holds at most 2 mu F = F: a 0.3 kg box (2.94 N) slips at a
// 2.3 N grip and is held at 4.6 N.
TEST(Plant, GripFrictionHoldsOnlyAboveTheCoulombLimit) {
  for (const double current : {0.04, 0.08}) {
    GraspScene scene = make_grasp_scene(0.3);
    Plant plant(scene.config);
    run(plant, 0.1);
    plant.command_gripper_velocity(-0.05, current);
    run(plant, 0.9);
    const double grip = plant.gripper_force_n();
    ASSERT_NEAR(grip, current * scene.config.gripper.force_constant_n_per_a, 0.02 * grip);
    const test::Joints lifted = test::dh_inverse(
        test::tool_down(scene.tcp + Eigen::Vector3d(0, 0, gripper_tcp_offset(scene.config) + 0.05)), scene.q);
    test::move_arm(plant, lifted, 0.5, 0.5);
    const double slip = (plant.tcp_pose().inverse() * plant.object_pose(0)).translation().z() - 0.045;
    const bool holds = 2 * 0.5 * grip > scene.box_mass * kG;
    if (holds)
      EXPECT_LT(std::abs(slip), 1e-3) << "grip " << grip << " N";
    else
      EXPECT_GT(slip, 0.02) << "grip " << grip << " N";  // stayed behind on the table
  }
}

TEST(Plant, ArmServoTracksATarget) {
  Plant plant{PlantConfig{}};
  test::Joints goal = kHome;
  for (std::size_t i = 0; i < goal.size(); ++i) goal[i] += 0.2;
  test::move_arm(plant, goal, 1.0, 0.3);
  for (int i = 0; i < Plant::kArmJoints; ++i) {
    EXPECT_NEAR(plant.joint_position(i), goal[static_cast<std::size_t>(i)], 1e-3) << "joint " << i;
    EXPECT_NEAR(plant.joint_velocity(i), 0.0, 1e-2) << "joint " << i;
  }
  plant.set_joint_torque(0, 1e4);
  EXPECT_DOUBLE_EQ(plant.joint_torque(0), plant.joint_torque_limit(0));
  EXPECT_DOUBLE_EQ(plant.joint_torque_limit(0), 150.0);
  EXPECT_DOUBLE_EQ(plant.joint_torque_limit(5), 28.0);
}

TEST(Plant, DeviceSidePdAtOneKilohertzIsStableWithTheSuggestedGains) {
  // A drive computing tau = kp e - kd qd + gravity once per millisecond (zero-order hold in between).
  Plant plant{PlantConfig{}};
  test::Joints goal = kHome;
  goal[1] += 0.1;
  goal[3] -= 0.2;
  goal[5] += 0.3;
  std::array<JointServo, 6> gains;
  for (int i = 0; i < 6; ++i) gains[static_cast<std::size_t>(i)] = plant.suggest_joint_servo(i, 8.0, 1.0);
  for (int k = 0; k < 1500; ++k) {
    for (int i = 0; i < 6; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double e = goal[j] - plant.joint_position(i);
      plant.set_joint_torque(
          i, gains[j].kp * e - gains[j].kd * plant.joint_velocity(i) + plant.gravity_torque(i));
    }
    ASSERT_EQ(plant.step(), Status::kOk) << plant.fault_reason();
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(plant.joint_position(i), goal[static_cast<std::size_t>(i)], 2e-3) << "joint " << i;
    EXPECT_NEAR(plant.joint_velocity(i), 0.0, 1e-2) << "joint " << i;
  }
}

TEST(Plant, PassiveSwingingArmDoesNotGainEnergy) {
  PlantConfig c;
  c.tool = ToolKind::kNone;
  c.arm.joint_damping.fill(0.0);
  c.arm.initial_q = {0.3, -1.0, 1.2, -0.8, -1.2, 0.4};
  Plant plant(c);
  for (int i = 0; i < Plant::kArmJoints; ++i) plant.set_joint_torque(i, 0.0);
  const double e0 = plant.mechanical_energy();
  double e_max = e0, e_min = e0;
  for (int k = 0; k < 3000; ++k) {
    ASSERT_EQ(plant.step(), Status::kOk) << plant.fault_reason();
    const double e = plant.mechanical_energy();
    e_max = std::max(e_max, e);
    e_min = std::min(e_min, e);
  }
  double swing = 0;
  for (int i = 0; i < Plant::kArmJoints; ++i)
    swing += std::abs(plant.joint_position(i) - c.arm.initial_q[static_cast<std::size_t>(i)]);
  EXPECT_GT(swing, 0.5);         // it really swung
  EXPECT_LT(e_max - e0, 1e-3);   // J; never above the start
  EXPECT_GT(e_min - e0, -0.05);  // and loses little (RK3 at 1e-4 is slightly dissipative)
  RecordProperty("energy_drift_j", std::to_string(plant.mechanical_energy() - e0));
}

TEST(Plant, CalibrationErrorMovesTheRealEndEffectorAwayFromTheNominalModel) {
  PlantConfig c;
  c.arm.base_pose = at(0.1, -0.2, 0.0, 0.5);
  Plant exact(c);
  test::Joints q;
  for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(i)] = exact.joint_position(i);
  const Eigen::Isometry3d nominal = c.arm.base_pose * test::dh_forward(q);
  EXPECT_LT((exact.end_effector_pose().matrix() - nominal.matrix()).norm(), 1e-9);

  c.arm.calibration.joint_offset_rad = {0.0, 0.01, -0.008, 0.0, 0.005, 0.0};
  c.arm.calibration.link_length_scale = {1.0, 1.01, 0.995, 1.0, 1.0, 1.0};
  Plant real(c);
  for (int i = 0; i < 6; ++i)
    EXPECT_DOUBLE_EQ(real.joint_position(i), q[static_cast<std::size_t>(i)]);  // same readings
  const double error = (real.end_effector_pose().translation() - nominal.translation()).norm();
  EXPECT_GT(error, 2e-3);
  // It is exactly the nominal kinematics with the true (erroneous) parameters.
  const Eigen::Isometry3d truth = c.arm.base_pose * test::dh_forward(q, c.arm.calibration);
  EXPECT_LT((real.end_effector_pose().matrix() - truth.matrix()).norm(), 1e-9);
}

TEST(Plant, FingertipTactilePadReportsContactLocationAndNormalForce) {
  PlantConfig c;
  c.tool = ToolKind::kHand;
  Plant probe(c);
  const Eigen::Isometry3d tip = probe.fingertip_pose(1);  // middle finger
  const double r = c.hand.fingertip_radius_m;
  // A fixed block whose top is 1 mm into the (downward-pointing) middle fingertip.
  ObjectConfig block = make_box_object(
      "block", Eigen::Vector3d(0.02, 0.02, 0.02), 0.1,
      at(tip.translation().x(), tip.translation().y(), tip.translation().z() - r + 0.001 - 0.02));
  block.fixed = true;
  c.objects.push_back(block);
  Plant plant(c);
  run(probe, 0.5);
  run(plant, 0.5);
  const Eigen::Vector3d tare =
      probe.ft_sensor_pose().linear() * probe.ft_wrench().head<3>();  // same hand, no block
  EXPECT_FALSE(probe.fingertip_tactile(1).contact);
  const TactileReading t = plant.fingertip_tactile(1);
  ASSERT_TRUE(t.contact);
  EXPECT_GT(t.normal_force_n, 0.05);
  EXPECT_NEAR(t.location.norm(), r, 1e-9);  // on the pad surface
  // The contact is at the bottom of the tip: world -z seen in the fingertip frame.
  const Eigen::Vector3d down_in_tip =
      plant.fingertip_pose(1).linear().transpose() * Eigen::Vector3d(0, 0, -1);
  EXPECT_GT(t.location.normalized().dot(down_in_tip), 0.98);
  for (int f : {0, 2, 3}) EXPECT_FALSE(plant.fingertip_tactile(f).contact) << "finger " << f;
  // The pad reads the same push the wrist sensor feels (the block pushes the hand up).
  const Eigen::Vector3d f = plant.ft_sensor_pose().linear() * plant.ft_wrench().head<3>();
  EXPECT_NEAR(f.z() - tare.z(), t.normal_force_n, 0.05 * t.normal_force_n + 0.01);
}

TEST(Plant, HandJointServoTracksAndTorquesAreClamped) {
  PlantConfig c;
  c.tool = ToolKind::kHand;
  Plant plant(c);
  for (int k = 0; k < 600; ++k) {
    for (int i = 0; i < Plant::kHandJoints; ++i) {
      JointServo s = plant.suggest_hand_joint_servo(i, 8.0, 1.0);  // refreshes the gravity feed-forward
      s.q_target = c.hand.initial_q[static_cast<std::size_t>(i)] + (i % 4 == 0 ? 0.1 : 0.3);
      plant.set_hand_joint_servo(i, s);
    }
    ASSERT_EQ(plant.step(), Status::kOk) << plant.fault_reason();
  }
  for (int i = 0; i < Plant::kHandJoints; ++i)
    EXPECT_NEAR(plant.hand_joint_position(i),
                c.hand.initial_q[static_cast<std::size_t>(i)] + (i % 4 == 0 ? 0.1 : 0.3), 5e-3)
        << "hand joint " << i;
  plant.set_hand_joint_torque(3, -5.0);
  EXPECT_DOUBLE_EQ(plant.hand_joint_torque(3), -c.hand.torque_limit_n_m);
}

TEST(Plant, BadMeshFileIsAOneLineConfigurationError) {
  PlantConfig c;
  ObjectConfig o;
  o.name = "user";
  ShapeConfig part;
  part.kind = ShapeKind::kMesh;
  part.mesh_file = "/nonexistent/dir/cup.stl";
  o.parts = {part};
  c.objects.push_back(o);
  try {
    Plant plant(c);
    FAIL() << "expected PlantError";
  } catch (const PlantError& e) {
    EXPECT_STREQ(e.what(), "mesh '/nonexistent/dir/cup.stl': file not found");
  }
  c.objects[0].parts[0].mesh_file.clear();
  c.objects[0].parts[0].kind = ShapeKind::kBox;
  c.objects.push_back(c.objects[0]);  // duplicate name
  EXPECT_THROW(Plant{c}, PlantError);
}

TEST(Plant, SameInputsGiveBitIdenticalRuns) {
  auto run_once = [] {
    GraspScene scene = make_grasp_scene();
    Plant plant(scene.config);
    plant.command_gripper_velocity(-0.05, 0.8);
    for (int k = 0; k < 600; ++k) {
      plant.set_joint_torque(0, 5.0 * std::sin(k * 1e-2));
      plant.step();
    }
    std::array<double, 8> out{};
    for (int i = 0; i < 6; ++i) out[static_cast<std::size_t>(i)] = plant.joint_position(i);
    out[6] = plant.gripper_opening_m();
    out[7] = plant.object_pose(0).translation().x();
    return out;
  };
  const auto a = run_once(), b = run_once();
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(a)), 0);
}

TEST(Plant, ObjectQueriesByName) {
  PlantConfig c;
  c.objects.push_back(make_builtin_object(BuiltinObject::kMug, at(0.4, 0.0, 0.0)));
  Plant plant(c);
  EXPECT_EQ(plant.object_count(), 1);
  EXPECT_EQ(plant.find_object("mug"), 0);
  EXPECT_EQ(plant.find_object("cup"), -1);
  ASSERT_TRUE(plant.object_pose("mug").has_value());
  EXPECT_EQ(plant.object_pose("cup").status(), Status::kInvalid);
  EXPECT_NEAR(plant.object_mass(0), 0.35, 1e-12);
  ASSERT_EQ(plant.set_object_pose("mug", at(0.5, 0.1, 0.02)), Status::kOk);
  EXPECT_LT((plant.object_pose(0).translation() - Eigen::Vector3d(0.5, 0.1, 0.02)).norm(), 1e-12);
  run(plant, 1.0);  // drops back onto the table
  EXPECT_NEAR(plant.object_pose(0).translation().z(), 0.0, 1e-3);
}

}  // namespace
}  // namespace gk::sim
