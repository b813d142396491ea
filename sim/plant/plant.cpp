// Plant: initial state, stepping and the sensor/actuator API over the Simbody model.
#include "sim/plant/plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/plant/detail/model.hpp"

namespace gk::sim {

using detail::to_transform;
using SimTK::MobilizedBody;
using SimTK::SpatialVec;
using SimTK::Stage;
using SimTK::State;
using SimTK::Transform;
using SimTK::Vec3;

namespace {

Eigen::Isometry3d to_isometry(const Transform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = X.R()[i][j];
    out.translation()(i) = X.p()[i];
  }
  return out;
}

Eigen::Vector3d to_eigen(const Vec3& v) {
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

std::string one_line(std::string s) {
  std::string out;
  bool space = false;
  for (char c : s) {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

std::unique_ptr<SimTK::Integrator> make_integrator(const SimTK::MultibodySystem& system,
                                                   IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kRungeKutta3:
      return std::make_unique<SimTK::RungeKutta3Integrator>(system);
    case IntegratorKind::kRungeKuttaMerson:
      return std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
    case IntegratorKind::kSemiExplicitEuler2:
      return std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
    case IntegratorKind::kCPodes:
      return std::make_unique<SimTK::CPodesIntegrator>(system, SimTK::CPodes::BDF);
    case IntegratorKind::kVerlet:
      return std::make_unique<SimTK::VerletIntegrator>(system);
  }
  return std::make_unique<SimTK::RungeKutta3Integrator>(system);
}

}  // namespace

const char* to_string(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kRungeKutta3:
      return "RungeKutta3";
    case IntegratorKind::kRungeKuttaMerson:
      return "RungeKuttaMerson";
    case IntegratorKind::kSemiExplicitEuler2:
      return "SemiExplicitEuler2";
    case IntegratorKind::kCPodes:
      return "CPodes";
    case IntegratorKind::kVerlet:
      return "Verlet";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------------
// Impl: initial state and helpers

void Plant::Impl::initialize_state() {
  system.realizeTopology();
  State s = system.getDefaultState();
  const PlantConfig& c = config;
  for (int i = 0; i < ur5::kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    body(arm_links[k]).setOneQ(s, 0, c.arm.initial_q[k] + c.arm.calibration.joint_offset_rad[k]);
  }
  if (hand_joint_base >= 0)
    for (int i = 0; i < allegro::kJoints; ++i)
      body(actuators->joints()[static_cast<std::size_t>(hand_joint_base + i)].mobod)
          .setOneQ(s, 0, c.hand.initial_q[static_cast<std::size_t>(i)]);
  const detail::GripperInfo& g = actuators->gripper();
  if (g.present) {
    const double w = std::clamp(c.gripper.initial_opening_m, 0.0, c.gripper.max_opening_m);
    body(g.jaw[0]).setOneQ(s, 0, w / 2);
    body(g.jaw[1]).setOneQ(s, 0, w / 2);
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const MobilizedBody& mb = body(objects[i].mobod);
    mb.setQToFitTransform(s, to_transform(c.objects[i].pose));
    if (c.objects[i].fixed) mb.lock(s, SimTK::Motion::Position);
  }
  system.realize(s, Stage::Position);
  actuators->bind(s);

  // Until commanded, the drives hold the initial pose (as a robot with brakes would) and the gripper holds
  // its opening.
  detail::Commands& cmd = actuators->upd_commands(s);
  for (std::size_t j = 0; j < cmd.joints.size(); ++j) {
    const JointServo servo = suggest_servo(s, actuators->joints()[j], 5.0, 1.0);
    cmd.joints[j].mode = detail::JointMode::kServo;
    cmd.joints[j].servo = servo;
    cmd.joints[j].servo.q_target = actuators->encoder(s, static_cast<int>(j));
  }
  if (g.present) {
    cmd.gripper.mode = detail::GripperMode::kPosition;
    cmd.gripper.target = cmd.gripper.ref0 = actuators->gripper_opening(s);
    cmd.gripper.rate = g.max_rate;
    cmd.gripper.current_limit = g.max_current;
    cmd.gripper.t0 = 0;
  }

  integrator = make_integrator(system, c.integrator.kind);
  integrator->setAccuracy(c.integrator.accuracy);
  integrator->setConstraintTolerance(c.integrator.constraint_tolerance);
  integrator->setMaximumStepSize(c.integrator.max_step_s);
  integrator->setAllowInterpolation(false);
  integrator->setReturnEveryInternalStep(false);
  integrator->initialize(s);
}

void Plant::Impl::reinitialize_integrator() {
  const State s = integrator->getState();
  integrator->initialize(s);
}

const State& Plant::Impl::realized(Stage stage) const {
  system.realize(integrator->getState(), stage);
  return integrator->getState();
}

double Plant::Impl::gravity_generalized_force(const State& s, const MobilizedBody& mobod) const {
  // tau = -J^T F_gravity over the robot's own bodies.
  const Vec3 g = SimTK::Vec3(config.gravity.x(), config.gravity.y(), config.gravity.z());
  SimTK::Vector_<SpatialVec> F(matter.getNumBodies(), SpatialVec(Vec3(0), Vec3(0)));
  for (SimTK::MobilizedBodyIndex b : robot_bodies) {
    const MobilizedBody& mb = body(b);
    const double m = mb.getBodyMass(s);
    const Vec3 r = mb.findMassCenterLocationInGround(s) - mb.getBodyOriginLocation(s);
    F[b] = SpatialVec(r % (m * g), m * g);
  }
  SimTK::Vector f;
  matter.multiplyBySystemJacobianTranspose(s, F, f);
  return -f[mobod.getFirstUIndex(s)];
}

JointServo Plant::Impl::suggest_servo(const State& s, const detail::JointInfo& joint, double bandwidth_hz,
                                      double damping_ratio) const {
  const MobilizedBody& mb = body(joint.mobod);
  const int u = mb.getFirstUIndex(s);
  SimTK::Vector e(s.getNU(), 0.0), Me;
  e[u] = 1;
  matter.multiplyByM(s, e, Me);
  const double inertia = Me[u];
  const double w = 2 * units::kPi * bandwidth_hz;
  JointServo servo;
  servo.kp = inertia * w * w;
  servo.kd = 2 * damping_ratio * inertia * w;
  servo.tau_ff = gravity_generalized_force(s, mb);
  return servo;
}

// ---------------------------------------------------------------------------------------------------
// Plant

Plant::Plant(const PlantConfig& config) {
  try {
    impl_ = std::make_unique<Impl>(config);
  } catch (const PlantError&) {
    throw;
  } catch (const std::exception& e) {
    throw PlantError("plant: " + one_line(e.what()));
  }
}

Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

const PlantConfig& Plant::config() const {
  return impl_->config;
}

Status Plant::step(double dt) noexcept {
  Impl& m = *impl_;
  if (!(dt > 0) || !std::isfinite(dt)) return Status::kInvalid;
  if (!m.fault.empty()) return Status::kFault;
  const auto wall0 = std::chrono::steady_clock::now();
  try {
    const double t_end = m.integrator->getTime() + dt;
    const long long before = m.integrator->getNumStepsTaken();
    const long long realized_before = m.integrator->getNumRealizations();
    while (m.integrator->getTime() < t_end) {
      const SimTK::Integrator::SuccessfulStepStatus status = m.integrator->stepTo(t_end);
      if (status == SimTK::Integrator::EndOfSimulation)
        throw std::runtime_error(
            SimTK::Integrator::getTerminationReasonString(m.integrator->getTerminationReason()));
    }
    m.stats.integrator_steps += m.integrator->getNumStepsTaken() - before;
    m.stats.realizations += m.integrator->getNumRealizations() - realized_before;
    State& s = m.upd_state();
    m.actuators->post_step(s);
    m.contact_probes->post_step(s);
  } catch (const std::exception& e) {
    m.fault = one_line(e.what());
    const std::string cause = one_line(m.contact_probes->first_error());
    if (!cause.empty() && m.fault.find(cause) == std::string::npos)
      m.fault += " (contact force evaluation failed: " + cause + ")";
    return Status::kFault;
  } catch (...) {
    m.fault = "unknown exception in the integrator";
    return Status::kFault;
  }
  m.stats.steps += 1;
  m.stats.sim_s += dt;
  m.stats.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return Status::kOk;
}

double Plant::time() const {
  return impl_->state().getTime();
}
const StepStats& Plant::stats() const {
  return impl_->stats;
}
const std::string& Plant::fault_reason() const {
  return impl_->fault;
}

double Plant::mechanical_energy() const {
  const State& s = impl_->realized(Stage::Dynamics);
  return impl_->system.calcEnergy(s);
}

// --- joints (arm j = i, hand j = hand_joint_base + i) ---

namespace {
int arm_joint(int i) {
  if (i < 0 || i >= ur5::kJoints)
    throw std::out_of_range("plant: arm joint " + std::to_string(i) + " out of range");
  return i;
}
}  // namespace

static int hand_joint(const Plant::Impl& m, int i) {
  if (m.hand_joint_base < 0) throw std::logic_error("plant: no hand configured");
  if (i < 0 || i >= allegro::kJoints)
    throw std::out_of_range("plant: hand joint " + std::to_string(i) + " out of range");
  return m.hand_joint_base + i;
}

static void set_torque(Plant::Impl& m, int j, double tau) {
  detail::JointCommand& c = m.actuators->upd_commands(m.upd_state()).joints[static_cast<std::size_t>(j)];
  const double limit = m.actuators->joints()[static_cast<std::size_t>(j)].torque_limit;
  c.mode = detail::JointMode::kTorque;
  c.torque = std::isfinite(tau) ? std::clamp(tau, -limit, limit) : 0.0;
}

static void set_servo(Plant::Impl& m, int j, const JointServo& servo) {
  detail::JointCommand& c = m.actuators->upd_commands(m.upd_state()).joints[static_cast<std::size_t>(j)];
  c.mode = detail::JointMode::kServo;
  c.servo = servo;
}

void Plant::set_joint_torque(int i, double tau_n_m) {
  set_torque(*impl_, arm_joint(i), tau_n_m);
}
void Plant::set_joint_servo(int i, const JointServo& servo) {
  set_servo(*impl_, arm_joint(i), servo);
}
double Plant::joint_position(int i) const {
  return impl_->actuators->encoder(impl_->state(), arm_joint(i));
}
double Plant::joint_velocity(int i) const {
  return impl_->actuators->joint_rate(impl_->state(), arm_joint(i));
}
double Plant::joint_torque(int i) const {
  return impl_->actuators->joint_torque(impl_->realized(Stage::Velocity), arm_joint(i));
}
double Plant::joint_torque_limit(int i) const {
  return impl_->actuators->joints()[static_cast<std::size_t>(arm_joint(i))].torque_limit;
}
double Plant::gravity_torque(int i) const {
  const auto& info = impl_->actuators->joints()[static_cast<std::size_t>(arm_joint(i))];
  return impl_->gravity_generalized_force(impl_->realized(Stage::Position), impl_->body(info.mobod));
}
JointServo Plant::suggest_joint_servo(int i, double bandwidth_hz, double damping_ratio) const {
  const auto& info = impl_->actuators->joints()[static_cast<std::size_t>(arm_joint(i))];
  JointServo s = impl_->suggest_servo(impl_->realized(Stage::Position), info, bandwidth_hz, damping_ratio);
  s.q_target = joint_position(i);
  return s;
}

void Plant::set_hand_joint_torque(int i, double tau_n_m) {
  set_torque(*impl_, hand_joint(*impl_, i), tau_n_m);
}
void Plant::set_hand_joint_servo(int i, const JointServo& servo) {
  set_servo(*impl_, hand_joint(*impl_, i), servo);
}
double Plant::hand_joint_position(int i) const {
  return impl_->actuators->encoder(impl_->state(), hand_joint(*impl_, i));
}
double Plant::hand_joint_velocity(int i) const {
  return impl_->actuators->joint_rate(impl_->state(), hand_joint(*impl_, i));
}
double Plant::hand_joint_torque(int i) const {
  return impl_->actuators->joint_torque(impl_->realized(Stage::Velocity), hand_joint(*impl_, i));
}
double Plant::hand_gravity_torque(int i) const {
  const auto& info = impl_->actuators->joints()[static_cast<std::size_t>(hand_joint(*impl_, i))];
  return impl_->gravity_generalized_force(impl_->realized(Stage::Position), impl_->body(info.mobod));
}
JointServo Plant::suggest_hand_joint_servo(int i, double bandwidth_hz, double damping_ratio) const {
  const auto& info = impl_->actuators->joints()[static_cast<std::size_t>(hand_joint(*impl_, i))];
  JointServo s = impl_->suggest_servo(impl_->realized(Stage::Position), info, bandwidth_hz, damping_ratio);
  s.q_target = hand_joint_position(i);
  return s;
}

TactileReading Plant::fingertip_tactile(int finger) const {
  const Impl& m = *impl_;
  if (finger < 0 || finger >= static_cast<int>(m.tool.tip_body.size()))
    throw std::out_of_range("plant: fingertip " + std::to_string(finger) +
                            " out of range (is a hand configured?)");
  const State& s = m.realized(Stage::Velocity);
  const auto f = static_cast<std::size_t>(finger);
  const Transform X_G_tip = m.body(m.tool.tip_body[f]).getBodyTransform(s) * Transform(m.tool.tip_centre[f]);
  return m.contact_probes->tactile(s, finger, X_G_tip);
}

Eigen::Isometry3d Plant::fingertip_pose(int finger) const {
  const Impl& m = *impl_;
  if (finger < 0 || finger >= static_cast<int>(m.tool.tip_body.size()))
    throw std::out_of_range("plant: fingertip " + std::to_string(finger) +
                            " out of range (is a hand configured?)");
  const auto f = static_cast<std::size_t>(finger);
  return to_isometry(m.body(m.tool.tip_body[f]).getBodyTransform(m.realized(Stage::Position)) *
                     Transform(m.tool.tip_centre[f]));
}

// --- poses and the F/T sensor ---

Eigen::Isometry3d Plant::end_effector_pose() const {
  return to_isometry(impl_->body(impl_->arm_links.back()).getBodyTransform(impl_->realized(Stage::Position)));
}

Eigen::Isometry3d Plant::ft_sensor_pose() const {
  const Impl& m = *impl_;
  const State& s = m.realized(Stage::Position);
  const MobilizedBody& tool = m.body(m.tool.tool_body);
  return to_isometry(tool.getBodyTransform(s) * tool.getOutboardFrame(s));
}

Eigen::Isometry3d Plant::tcp_pose() const {
  const Impl& m = *impl_;
  return to_isometry(m.body(m.tool.tool_body).getBodyTransform(m.realized(Stage::Position)) *
                     m.tool.X_tool_tcp);
}

Eigen::Vector3d Plant::wrist_marker_center() const {
  const Impl& m = *impl_;
  const Eigen::Vector3d& o = m.config.marker.offset_in_flange;
  return to_eigen(m.body(m.arm_links.back()).getBodyTransform(m.realized(Stage::Position)) *
                  Vec3(o.x(), o.y(), o.z()));
}

Wrench Plant::ft_wrench() const {
  const Impl& m = *impl_;
  const State& s = m.realized(Stage::Acceleration);
  const MobilizedBody& tool = m.body(m.tool.tool_body);
  // Reaction of the sensor on the tool at the weld frame M; the tool loads the sensor with the opposite.
  const SpatialVec reaction = tool.findMobilizerReactionOnBodyAtMInGround(s);
  const SimTK::Rotation R_GM = tool.getBodyRotation(s) * tool.getOutboardFrame(s).R();
  const Vec3 force = ~R_GM * -reaction[1];
  const Vec3 torque = ~R_GM * -reaction[0];
  Wrench w;
  w << force[0], force[1], force[2], torque[0], torque[1], torque[2];
  return w;
}

// --- gripper ---

static const detail::GripperInfo& gripper_info(const Plant::Impl& m) {
  if (!m.actuators->gripper().present) throw std::logic_error("plant: no gripper configured");
  return m.actuators->gripper();
}

// Keeps the servo reference continuous when a servo command follows another one, so re-sending the same
// command every tick does not drop the built-up grip force.
static double servo_reference_now(const Plant::Impl& m, const detail::GripperCommand& g) {
  const State& s = m.state();
  const double opening = m.actuators->gripper_opening(s);
  if (g.mode == detail::GripperMode::kCurrent) return opening;
  const double dt = std::max(0.0, s.getTime() - g.t0);
  if (g.mode == detail::GripperMode::kVelocity) return g.ref0 + g.rate * dt;
  const double distance = g.target - g.ref0, travel = g.rate * dt;
  return travel >= std::abs(distance) ? g.target : g.ref0 + std::copysign(travel, distance);
}

void Plant::set_gripper_current(double current_a) {
  const detail::GripperInfo& g = gripper_info(*impl_);
  detail::GripperCommand& c = impl_->actuators->upd_commands(impl_->upd_state()).gripper;
  c.mode = detail::GripperMode::kCurrent;
  c.current = std::isfinite(current_a) ? std::clamp(current_a, -g.max_current, g.max_current) : 0.0;
}

void Plant::command_gripper_velocity(double opening_rate_m_s, double current_limit_a) {
  const detail::GripperInfo& g = gripper_info(*impl_);
  const double ref = servo_reference_now(*impl_, impl_->actuators->commands(impl_->state()).gripper);
  detail::GripperCommand& c = impl_->actuators->upd_commands(impl_->upd_state()).gripper;
  c.mode = detail::GripperMode::kVelocity;
  c.rate = std::isfinite(opening_rate_m_s) ? std::clamp(opening_rate_m_s, -g.max_rate, g.max_rate) : 0.0;
  c.current_limit =
      std::isfinite(current_limit_a) ? std::clamp(std::abs(current_limit_a), 0.0, g.max_current) : 0.0;
  c.ref0 = ref;
  c.t0 = impl_->state().getTime();
}

void Plant::command_gripper_position(double opening_m, double max_rate_m_s, double current_limit_a) {
  const detail::GripperInfo& g = gripper_info(*impl_);
  const double ref = servo_reference_now(*impl_, impl_->actuators->commands(impl_->state()).gripper);
  detail::GripperCommand& c = impl_->actuators->upd_commands(impl_->upd_state()).gripper;
  c.mode = detail::GripperMode::kPosition;
  c.target = std::isfinite(opening_m) ? std::clamp(opening_m, 0.0, g.max_opening) : ref;
  c.rate = std::isfinite(max_rate_m_s) ? std::clamp(std::abs(max_rate_m_s), 0.0, g.max_rate) : 0.0;
  c.current_limit =
      std::isfinite(current_limit_a) ? std::clamp(std::abs(current_limit_a), 0.0, g.max_current) : 0.0;
  c.ref0 = ref;
  c.t0 = impl_->state().getTime();
}

double Plant::gripper_opening_m() const {
  gripper_info(*impl_);
  return impl_->actuators->gripper_opening(impl_->state());
}
double Plant::gripper_velocity() const {
  gripper_info(*impl_);
  return impl_->actuators->gripper_rate(impl_->state());
}
double Plant::gripper_force_n() const {
  gripper_info(*impl_);
  return -impl_->actuators->gripper_motor_force(impl_->realized(Stage::Velocity));
}
double Plant::gripper_current_a() const {
  return gripper_force_n() / gripper_info(*impl_).force_constant;
}
double Plant::gripper_contact_force_n() const {
  gripper_info(*impl_);
  return impl_->contact_probes->pad_normal_force(impl_->realized(Stage::Velocity));
}

// --- objects ---

int Plant::object_count() const {
  return static_cast<int>(impl_->objects.size());
}

int Plant::find_object(std::string_view name) const {
  for (std::size_t i = 0; i < impl_->objects.size(); ++i)
    if (impl_->objects[i].name == name) return static_cast<int>(i);
  return -1;
}

static const detail::ObjectInfo& object_info(const Plant::Impl& m, int index) {
  if (index < 0 || index >= static_cast<int>(m.objects.size()))
    throw std::out_of_range("plant: object index " + std::to_string(index) + " out of range");
  return m.objects[static_cast<std::size_t>(index)];
}

const std::string& Plant::object_name(int index) const {
  return object_info(*impl_, index).name;
}

Expected<Eigen::Isometry3d> Plant::object_pose(std::string_view name) const {
  const int i = find_object(name);
  if (i < 0) return Status::kInvalid;
  return object_pose(i);
}

Eigen::Isometry3d Plant::object_pose(int index) const {
  const detail::ObjectInfo& o = object_info(*impl_, index);
  return to_isometry(impl_->body(o.mobod).getBodyTransform(impl_->realized(Stage::Position)));
}

Twist Plant::object_velocity(int index) const {
  const detail::ObjectInfo& o = object_info(*impl_, index);
  const SpatialVec V = impl_->body(o.mobod).getBodyVelocity(impl_->realized(Stage::Velocity));
  Twist t;
  t << V[0][0], V[0][1], V[0][2], V[1][0], V[1][1], V[1][2];
  return t;
}

Status Plant::set_object_fixed(std::string_view name, bool fixed) {
  const int i = find_object(name);
  if (i < 0) return Status::kInvalid;
  Impl& m = *impl_;
  State& s = m.upd_state();
  const MobilizedBody& mb = m.body(m.objects[static_cast<std::size_t>(i)].mobod);
  if (mb.isLocked(s) == fixed) return Status::kOk;
  if (fixed)
    mb.lock(s, SimTK::Motion::Position);
  else
    mb.unlock(s);
  m.reinitialize_integrator();
  return Status::kOk;
}

bool Plant::object_fixed(int index) const {
  return impl_->body(object_info(*impl_, index).mobod).isLocked(impl_->state());
}

Status Plant::set_object_pose(std::string_view name, const Eigen::Isometry3d& pose) {
  const int i = find_object(name);
  if (i < 0 || !pose.matrix().allFinite()) return Status::kInvalid;
  Impl& m = *impl_;
  State& s = m.upd_state();
  const MobilizedBody& mb = m.body(m.objects[static_cast<std::size_t>(i)].mobod);
  const bool locked = mb.isLocked(s);
  if (locked) mb.unlock(s);
  mb.setQToFitTransform(s, to_transform(pose));
  mb.setUToFitVelocity(s, SpatialVec(Vec3(0), Vec3(0)));
  if (locked) mb.lock(s, SimTK::Motion::Position);
  m.reinitialize_integrator();
  return Status::kOk;
}

const SurfaceMesh& Plant::object_surface(int index) const {
  return object_info(*impl_, index).surface;
}
double Plant::object_mass(int index) const {
  return object_info(*impl_, index).mass;
}

namespace {
// Robot probe contacts with target object `object` (-1: the table).
std::vector<RobotContact> probe_contacts(const Plant::Impl& m, int object) {
  std::vector<RobotContact> out;
  for (const detail::RobotProbeContact& c :
       m.contact_probes->robot_contacts(m.realized(Stage::Velocity), object)) {
    RobotContact r;
    r.point = Eigen::Vector3d(c.point_G[0], c.point_G[1], c.point_G[2]);
    r.normal = Eigen::Vector3d(c.normal_G[0], c.normal_G[1], c.normal_G[2]);
    r.force_n = -Eigen::Vector3d(c.force_on_probe_G[0], c.force_on_probe_G[1], c.force_on_probe_G[2]);
    r.jaw = c.pad;
    r.fingertip = c.tactile;
    out.push_back(r);
  }
  return out;
}
}  // namespace

std::vector<RobotContact> Plant::robot_contacts(int index) const {
  (void)object_info(*impl_, index);  // range check
  return probe_contacts(*impl_, index);
}

std::vector<RobotContact> Plant::robot_table_contacts() const {
  return probe_contacts(*impl_, -1);
}

void Plant::set_gravity(const Eigen::Vector3d& gravity_m_s2) {
  if (!gravity_m_s2.allFinite()) throw std::invalid_argument("plant: gravity must be finite");
  Impl& m = *impl_;
  m.gravity.setGravityVector(m.upd_state(), Vec3(gravity_m_s2.x(), gravity_m_s2.y(), gravity_m_s2.z()));
  m.reinitialize_integrator();
}

Eigen::Vector3d Plant::gravity() const {
  const Vec3 g = impl_->gravity.getGravityVector(impl_->state());
  return Eigen::Vector3d(g[0], g[1], g[2]);
}

}  // namespace gk::sim
