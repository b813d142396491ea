#pragma once
// Virtual model control of arm + hand for the potential-field explorer, and the
// whole explorer tick (PotentialFieldController: FK -> field -> VMC -> joint PD).
//
// Stacked task (18 rows) over the 22 joints (arm 6, then hand 16 in hand order):
//   rows  0..11  linear velocity of fingertip sphere centres 0..3, base frame
//                [Jv_tcp - [p_tip - p_tcp]x Jw_tcp | R_base_palm J_finger]
//   rows 12..14  linear velocity of the TCP  [Jv_tcp | 0]
//   rows 15..17  orientation_weight * angular velocity of the palm  [Jw_tcp | 0] (desired: omega, default 0
//                = hold the orientation; weight 0 leaves it free)
// Damped least squares with joint weights W: qdot = W J^T (J W J^T + lambda^2 I)^-1 v. A joint whose step
// q + qdot dt would leave its limits (or that sits inside limit_margin_rad of a limit moving outwards) is
// locked (weight 0) and the solve repeats: at most kVmcMaxPasses passes. Then each block of qdot (the
// arm; each finger) is scaled uniformly so that its joints respect their velocity limits: a finger whose
// demand saturates slows only itself (its direction kept), not the arm and the other fingers.
// Hand torques (Allegro torque frames): a joint PD on a reference q_ref that integrates the commanded
// hand qdot and stays within max_tracking_error_rad of the measured q (anti wind-up) and within the
// joint limits:  tau = kp (q_ref - q) + kd (qdot_cmd - qdot), |tau| <= torque_limit_n_m.
// Arm: CSP target q_arm + qdot_arm dt.
//
// Units: m, rad, s, N m. Ownership: value types (the controller holds a PotentialField: ~300 kB, give it
// static or member storage). Real-time: @rt_safe, fixed-size Eigen only (an 18x22 Jacobian and an 18x18
// LDLT per pass), no heap, no clock, bounded by kVmcMaxPasses.

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "firmware/control/arm_kinematics.hpp"
#include "firmware/control/hand_kinematics.hpp"
#include "firmware/control/math_types.hpp"
#include "firmware/control/potential_field.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

inline constexpr int kVmcJoints = kNumJoints + kHandJoints;  // 22
inline constexpr int kVmcRows = 3 * kRcpCount + 3;           // 18
inline constexpr int kVmcMaxPasses = 3;

using VmcJointVec = Eigen::Matrix<double, kVmcJoints, 1>;
using VmcTaskVec = Eigen::Matrix<double, kVmcRows, 1>;
using VmcJacobian = Eigen::Matrix<double, kVmcRows, kVmcJoints>;

struct VmcConfig {
  ArmKinematicsConfig arm = default_arm();
  HandKinematicsConfig hand = HandKinematicsConfig::allegro_right();
  JointVec arm_q_min = JointVec::Constant(-2.0 * 3.14159265358979323846);
  JointVec arm_q_max = JointVec::Constant(2.0 * 3.14159265358979323846);
  JointVec arm_velocity_limit_rad_s = JointVec::Constant(1.0);
  double hand_velocity_limit_rad_s = 3.0;
  double damping = 5e-4;            // lambda (m/rad): lambda^2 added to J W J^T
  double arm_weight = 1.0;          // W diagonal for arm joints
  double hand_weight = 1.0;         // W diagonal for hand joints
  double orientation_weight = 1.0;  // rows 15..17; 0 frees the palm orientation
  double limit_margin_rad = 0.02;
  // Hand joint PD.
  HandJointVec kp_n_m_per_rad = HandJointVec::Constant(1.2);
  HandJointVec kd_n_m_s_per_rad = HandJointVec::Constant(0.04);
  double torque_limit_n_m = 0.7;  // Allegro v4 motors
  double max_tracking_error_rad = 0.2;

  // UR5 with the Allegro on the default F/T sensor (allegro_flange_to_tcp()).
  static ArmKinematicsConfig default_arm();
};

// Kinematics of the five RCPs at one configuration (shared by the field and the solve).
struct RcpKinematics {
  Mat4 tcp = Mat4::Identity();                                            // base -> TCP
  Mat4 palm = Mat4::Identity();                                           // base -> palm
  std::array<Mat4, kHandFingers> tip = zero_array<Mat4, kHandFingers>();  // base -> fingertip centre frames
  std::array<Vec3, kRcpCount> position = zero_array<Vec3, kRcpCount>();   // fingertips 0..3, TCP 4 (base)
  VmcJacobian jacobian = VmcJacobian::Zero();  // unweighted (orientation rows included)
};

struct VmcCommand {
  std::array<Vec3, kRcpCount> rcp_velocity_m_s = zero_array<Vec3, kRcpCount>();
  Vec3 palm_angular_velocity_rad_s = Vec3::Zero();
  bool arm_locked = false;  // true: arm joints get weight 0 (hand-only solve, arm_qdot = 0)
};

struct VmcSolution {
  Status status = Status::kInvalid;  // kOk; kInvalid for non-finite input (qdot = 0)
  JointVec arm_qdot = JointVec::Zero();
  HandJointVec hand_qdot = HandJointVec::Zero();
  std::array<Vec3, kRcpCount> achieved_m_s = zero_array<Vec3, kRcpCount>();  // J qdot, per RCP
  double residual_m_s = 0.0;                                                 // |J qdot - v| over the RCP rows
  double velocity_scale = 1.0;  // smallest block scale (<= 1 when a velocity limit scaled a block)
  std::uint8_t passes = 0;
  std::uint8_t locked_joints = 0;
};

class Vmc {
 public:
  Vmc();
  explicit Vmc(const VmcConfig& config);

  // kInvalid (old config kept) for bad kinematics, limits, gains or weights.
  Status configure(const VmcConfig& config);
  const VmcConfig& config() const { return config_; }
  const ArmKinematics& arm() const { return arm_; }
  const HandKinematics& hand() const { return hand_; }

  // FK of the TCP, palm and fingertips and the stacked Jacobian.
  void kinematics(const JointVec& q_arm, const HandJointVec& q_hand, RcpKinematics* out) const;

  // DLS solve of the command at the configuration of `k` (dt: the limit look-ahead, s).
  VmcSolution solve(const RcpKinematics& k, const JointVec& q_arm, const HandJointVec& q_hand,
                    const VmcCommand& command, double dt_s) const;

 private:
  VmcConfig config_{};
  ArmKinematics arm_{};
  HandKinematics hand_{};
};

// Joint PD of the hand on an integrated reference (see header comment). State: q_ref.
class HandJointPd {
 public:
  void reset() { initialised_ = false; }
  // Returns the torques; `q_ref` out is the reference used.
  HandJointVec step(const VmcConfig& c, const HandKinematics& hand, const HandJointVec& q,
                    const HandJointVec& qdot, const HandJointVec& qdot_cmd, double dt_s);
  const HandJointVec& reference() const { return q_ref_; }

 private:
  bool initialised_ = false;
  HandJointVec q_ref_ = HandJointVec::Zero();
};

// ---- The explorer tick --------------------------------------------------------------------------------

struct FingertipTactile {
  bool usable = true;  // false: stale or faulty pad (no contact information)
  bool contact = false;
  double u_m = 0.0;  // pad coordinates (hal/protocol/tactile.hpp)
  double v_m = 0.0;
  double normal_force_n = 0.0;
};

struct PotentialFieldControllerConfig {
  PotentialFieldConfig field{};
  VmcConfig vmc{};
  double min_contact_force_n = 0.05;  // a pad contact below this force is ignored
};

struct PotentialFieldControllerInputs {
  JointVec arm_q = JointVec::Zero();
  HandJointVec hand_q = HandJointVec::Zero();
  HandJointVec hand_qdot = HandJointVec::Zero();
  std::array<FingertipTactile, kHandFingers> tactile{};
};

// A fingertip contact in the base frame, for the ContactStream to the host.
struct ContactEstimate {
  bool valid = false;
  Vec3 point_m = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // object's outward normal from the fingertip orientation
  double normal_force_n = 0.0;
};

struct PotentialFieldControllerOutputs {
  Status status = Status::kInvalid;
  JointVec arm_q_target = JointVec::Zero();  // CSP target
  JointVec arm_qdot = JointVec::Zero();
  HandJointVec hand_qdot = HandJointVec::Zero();
  HandJointVec hand_q_ref = HandJointVec::Zero();
  HandJointVec hand_torque_n_m = HandJointVec::Zero();
  std::array<Vec3, kRcpCount> rcp_position_m = zero_array<Vec3, kRcpCount>();
  Mat4 palm = Mat4::Identity();  // base -> palm at the step's configuration
  std::array<ContactEstimate, kHandFingers> contacts{};
  PotentialFieldOutputs field{};
  VmcSolution vmc{};
};

// Per-step choices of the caller (the hand module): which RCP velocities come from the field.
struct ControllerStepOptions {
  bool run_field = true;                            // false: the field is not stepped (no contact insertion)
  std::array<bool, kRcpCount> override_velocity{};  // true: velocity_m_s[k] replaces the field's for RCP k
  std::array<Vec3, kRcpCount> velocity_m_s = zero_array<Vec3, kRcpCount>();
  bool arm_locked = false;                          // hand-only solve
  Vec3 palm_angular_velocity_rad_s = Vec3::Zero();  // desired palm angular velocity, base frame (0: hold)
  bool override_hand_qdot = false;                  // true: hand_qdot (rad/s) replaces the solve's hand part
  HandJointVec hand_qdot = HandJointVec::Zero();    // (joint-space moves, e.g. execution's reshape stage)
};

class PotentialFieldController {
 public:
  PotentialFieldController() = default;
  PotentialFieldController(const PotentialFieldController&) = delete;
  PotentialFieldController& operator=(const PotentialFieldController&) = delete;

  Status configure(const PotentialFieldControllerConfig& config);
  const PotentialFieldControllerConfig& config() const { return config_; }
  // Lays the initial field (see PotentialField::init_from_box) and resets the PD reference.
  FieldInitResult start(const ExplorationBox& box);
  // ExploreCommand attractors (replace the previous host attractors).
  Status set_host_attractors(const Vec3* points, std::size_t count) {
    return field_.set_host_attractors(points, count);
  }

  PotentialFieldControllerOutputs step(const Tick& tick, const PotentialFieldControllerInputs& in);
  // The same tick with the caller's choices (field on/off, velocity overrides, arm locked).
  PotentialFieldControllerOutputs step(const Tick& tick, const PotentialFieldControllerInputs& in,
                                       const ControllerStepOptions& options);
  // Drops the PD reference: the next step starts it at the measured hand position.
  void reset_pd() { pd_.reset(); }

  const PotentialField& field() const { return field_; }
  PotentialField& field() { return field_; }
  const Vmc& vmc() const { return vmc_; }

 private:
  PotentialFieldControllerConfig config_{};
  PotentialField field_{};
  Vmc vmc_{};
  HandJointPd pd_{};
  RcpKinematics kin_{};
};

}  // namespace gk::fw
