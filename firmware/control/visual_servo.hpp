#pragma once
// Position-based visual servoing (PBVS) of the end effector to the grasp pose.
//
// Features: the hand-to-target error measured by the vision side, both poses in the same (camera-derived)
// frame: t = p_target - p_hand (m) and theta-u = rotvec(R_target * R_hand^T) (rad). Because the arm's own
// model never enters the error, arm calibration errors (joint offsets, link lengths) cancel: the loop only
// needs the commanded motion to point roughly the right way.
//
// Law: twist = lambda(|e|) * [t; theta-u], with the adaptive gain
//   lambda(x) = (l0 - linf) * exp(-slope0 * x / |l0 - linf|) + linf,   x = sqrt(|t|^2 + (L |theta-u|)^2),
// lambda(0) = gain_at_goal (l0), lambda(inf) = gain_far (linf), slope at 0 = slope0 * sign(linf - l0).
// Default: high far away, gentle near the goal. The linear and the angular parts are saturated independently
// (direction kept) to max_linear_m_s / max_angular_rad_s.
//
// Latency: measurements (30 Hz) carry their capture time. Every tick the servo integrates its own commanded
// twist into a cumulative "commanded odometry" kept in a fixed ring (one entry per tick, kServoHistory deep).
// The error at `now` is the captured error moved by the commanded motion since capture:
//   t_now = t_cap - (P_now - P_cap),   R_err_now = R_err_cap * (Q_now Q_cap^-1)^T.
// A measurement is rejected when: non-finite or non-unit quaternions, quality < min_quality, captured in the
// future (beyond future_tolerance_s), older than max_measurement_age_s (or older than the ring reaches), or
// not newer than the last accepted one.
// Staleness: when the latest accepted measurement is older than hold_age_s the servo holds (zero twist,
// state kHolding); after vision_timeout_s without an accepted measurement it latches kFault (zero twist).
// Before the first measurement the same clocks run from start().
// Convergence: |t| <= converge_position_m and |theta-u| <= converge_angle_rad for converge_ticks consecutive
// ticks latches kConverged. The servo keeps regulating (gentle gain) while converged, so the pose does not
// drift while the gripper closes; staleness still holds (zero twist) and the timeout still faults.
//
// Output: the TCP twist (base frame, m/s and rad/s) and an incremental pose target: the current nominal TCP
// pose moved by twist * dt (what the arm's Cartesian interface takes).
//
// Units: SI (m, rad, s), TimeNs for clocks. Ownership: the runtime owns one instance. Not thread-safe.
// Real-time: step() is @rt_safe, O(1): no heap, no clock (time comes in the Tick), fixed-size Eigen.
// configure() checks the config (cheap). Call rate: the arm rate group (e.g. 500 Hz .. 1 kHz).

#include <array>
#include <cstdint>

#include "firmware/control/math_types.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

inline constexpr int kServoHistory = 512;  // ticks of commanded odometry kept (0.5 s at 1 kHz)

// Defaults are the firmware parameters' (servo.*).
struct VisualServoConfig {
  double gain_at_goal = param_defaults::servo::gain_at_goal;  // l0, 1/s
  double gain_far = param_defaults::servo::gain_far;          // linf, 1/s
  double gain_slope = param_defaults::servo::gain_slope;      // l0', 1/(s m) of the combined error norm
  double rotation_length_m =
      param_defaults::servo::rotation_length_m;  // L: metres per radian in the combined error norm
  double max_linear_m_s = param_defaults::servo::max_linear_m_s;
  double max_angular_rad_s = param_defaults::servo::max_angular_rad_s;
  double min_quality = param_defaults::servo::min_quality;  // measurements below are ignored
  double max_measurement_age_s =
      param_defaults::servo::max_measurement_age_s;  // older captures are ignored (at arrival)
  double future_tolerance_s =
      param_defaults::servo::future_tolerance_s;  // a capture at most this far in the future is taken as now
  double hold_age_s = param_defaults::servo::hold_age_s;  // no fresh measurement for this long: hold
  double vision_timeout_s =
      param_defaults::servo::vision_timeout_s;  // no fresh measurement for this long: fault
  double converge_position_m = 0.003;  // own default (unit tests); firmware: servo.converge_position_m
  double converge_angle_rad = 2.0 * 3.14159265358979323846 / 180.0;
  int converge_ticks = 50;
};

// One vision result (hal VisionMeasurement, copied field by field by the shell).
struct ServoMeasurement {
  TimeNs capture_time_ns = 0;  // firmware clock
  Pose hand{};                 // measured hand (marker/TCP) pose
  Pose target{};               // measured target pose for the same point of the hand
  double quality = 0.0;        // 0..1
};

struct VisualServoInput {
  bool has_measurement = false;  // `measurement` arrived since the last step
  ServoMeasurement measurement{};
  Pose tcp_nominal{};  // the arm's present TCP pose from its nominal model (base for the pose target)
};

enum class ServoState : std::uint8_t { kIdle = 0, kRunning, kHolding, kConverged, kFault };
enum class ServoFault : std::uint8_t { kNone = 0, kVisionTimeout, kInvalidInput };
const char* to_string(ServoState s);
const char* to_string(ServoFault f);

struct VisualServoOutput {
  ServoState state = ServoState::kIdle;
  ServoFault fault = ServoFault::kNone;
  Vec3 linear_m_s = Vec3::Zero();          // commanded TCP velocity, base frame
  Vec3 angular_rad_s = Vec3::Zero();       // commanded TCP angular velocity, base frame
  Pose tcp_target{};                       // tcp_nominal moved by the twist over one period
  Vec3 error_position_m = Vec3::Zero();    // latency-compensated t
  Vec3 error_rotation_rad = Vec3::Zero();  // latency-compensated theta-u
  double error_m = 0.0;
  double error_rad = 0.0;
  double gain = 0.0;               // lambda used this tick (1/s)
  double measurement_age_s = 0.0;  // of the latest accepted measurement (since start() before the first)
  bool have_measurement = false;
  std::uint32_t accepted = 0;
  std::uint32_t rejected = 0;
  std::uint32_t converged_ticks = 0;  // consecutive ticks inside the tolerance
};

// lambda(x) of the header (exposed for tests and tuning).
double adaptive_gain(const VisualServoConfig& c, double error_norm);

class VisualServo {
 public:
  VisualServo() = default;
  explicit VisualServo(const VisualServoConfig& config) { (void)configure(config); }

  // kInvalid (old config kept) on non-finite or non-positive gains, limits or times, hold_age_s >=
  // vision_timeout_s, or converge_ticks < 1.
  Status configure(const VisualServoConfig& config);
  const VisualServoConfig& config() const { return config_; }

  // Begins servoing (state kRunning): clears measurements, odometry, convergence and faults.
  void start(TimeNs now_ns);
  // Back to kIdle (zero twist).
  void stop();

  const VisualServoOutput& step(const Tick& tick, const VisualServoInput& in);
  const VisualServoOutput& output() const { return out_; }

 private:
  struct OdoSample {
    TimeNs t_ns = 0;
    Vec3 position = Vec3::Zero();
    Quat orientation = Quat::Identity();
  };
  bool accept(const Tick& tick, const ServoMeasurement& m);
  // Commanded odometry at t (nearest stored sample at or before t); false when the ring does not reach back.
  bool odometry_at(TimeNs t_ns, OdoSample* s) const;
  void push_odometry(TimeNs t_ns);
  void zero_twist(const VisualServoInput& in);

  VisualServoConfig config_{};
  VisualServoOutput out_{};
  TimeNs start_ns_ = 0;
  // Latest accepted measurement, reduced to the error at capture and the odometry there.
  bool have_ = false;
  bool converged_ = false;
  TimeNs capture_ns_ = 0;
  Vec3 t_cap_ = Vec3::Zero();
  Quat r_err_cap_ = Quat::Identity();
  OdoSample odo_cap_{};
  // Commanded odometry: cumulative integral of the twist since start().
  OdoSample odo_{};
  std::array<OdoSample, kServoHistory> ring_{};
  int ring_head_ = 0;  // next write
  int ring_count_ = 0;
};

}  // namespace gk::fw
