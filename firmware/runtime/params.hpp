#pragma once
// Firmware parameters: one plain struct (defaults are the member initialisers) and a static table
// describing every field by dotted name, type, unit, range and help text (PX4's params.yaml, as data).
//
// Life cycle: configure-time only. A loader (firmware/runtime/config: JSON) sets fields by name with
// set_param(), then validate() checks every range and the cross-field rules; Firmware::configure()
// validates again and refuses a bad set. The tick path only reads the struct.
// Everything here is allocation-free (the table is constexpr data), so tools and tests may also use it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hal/api/devices/arm.hpp"
#include "hal/base/status.hpp"

namespace gk::fw {

struct ExecutiveParams {
  std::int32_t base_rate_hz = 1000;
};

struct ArmParams {
  bool enabled = true;
  std::int32_t first_node = 3;               // nodes first..first+5 (joints 0..5)
  double sync_rate_hz = 250.0;               // SYNC producer and CSP rate
  std::int32_t boot_timeout_ms = 5000;       // wait for every boot-up / heartbeat after power-on
  std::int32_t sdo_timeout_ms = 50;          // per SDO request
  std::int32_t sdo_retries = 3;              // retries after a timeout (an abort is not retried)
  std::int32_t heartbeat_producer_ms = 100;  // written to each drive's 0x1017
  std::int32_t heartbeat_timeout_ms = 350;   // consumer: a drive is stale after this silence
  std::int32_t master_heartbeat_ms = 100;    // >0: master produces a heartbeat and drives watch it (0x1016)
  std::int32_t master_node = 127;
  std::int32_t tpdo_timeout_ms = 20;      // a drive's position feedback is stale after this
  std::int32_t enable_timeout_ms = 1000;  // state machine walk (0x06 -> 0x07 -> 0x0F)
  double max_target_step_rad = 0.05;      // per SYNC: CSP targets are clamped to this step
  hal::ArmJoints joint_min_rad{-3.1, -3.1, -3.1, -3.1, -3.1, -3.1};
  hal::ArmJoints joint_max_rad{3.1, 3.1, 3.1, 3.1, 3.1, 3.1};
};

struct GripperParams {
  bool enabled = true;
  std::int32_t module_id = 12;        // SMP ids 0x500|id, 0x700|id, 0x300|id
  double rate_hz = 100.0;             // driver and force-stop module rate
  std::int32_t state_period_ms = 10;  // GET_STATE subscription period
  std::int32_t stale_timeout_ms = 60;
  std::int32_t command_timeout_ms = 100;  // per command acknowledgement
  std::int32_t command_retries = 2;
  double force_constant_n_per_a = 50.0;  // grip force per motor ampere
  double max_current_a = 4.0;            // MOVE_GRIP current clamp
  double max_opening_m = 0.069;          // PG70: 0..69 mm
  double max_speed_m_s = 0.082;          // PG70: 82 mm/s
  bool auto_reference = true;            // reference once at start-up
  // Force-stop logic (firmware/control/force_stop.hpp).
  double closing_speed_m_s = 0.05;
  double opening_speed_m_s = 0.08;
  double force_limit_max_n = 200.0;
  double closed_width_m = 0.001;  // at/below: fully closed (empty grasp)
  double contact_force_n = 3.0;
  double close_timeout_s = 2.5;
};

struct HandParams {
  bool enabled = false;
  std::int32_t device_id = 0;          // Allegro device 0..3
  std::int32_t period_ms = 3;          // SET_PERIOD position broadcast
  std::int32_t stale_timeout_ms = 20;  // no complete set of positions for this long
  std::int32_t tactile_stale_timeout_ms = 50;
  std::int32_t init_timeout_ms = 500;  // INFO reply during bring-up
  double torque_limit = 0.6;           // |torque| clamp, nominal units (PWM / scale, about N*m)
};

struct FtParams {
  bool enabled = true;
  std::int32_t base_id = 1;  // ids base << 4 | opcode
  double rate_hz = 1000.0;   // read-gauges request rate
  std::int32_t stale_timeout_ms = 10;
  std::int32_t tare_samples = 32;
  bool read_calibration = true;  // read matrix, counts per unit and units from the sensor
  std::int32_t calibration_timeout_ms = 200;
  // Used when read_calibration is false: rows Fx..Tz, gauge columns, and counts per unit (N, N*m).
  std::array<double, 36> matrix{1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0,
                                0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1};
  double counts_per_force = 100.0;
  double counts_per_torque = 1000.0;
};

struct HostParams {
  bool enabled = true;
  std::int32_t rx_id = 0x7E0;      // host -> firmware ISO-TP id
  std::int32_t tx_id = 0x7E8;      // firmware -> host
  double status_rate_hz = 30.0;    // Status + Telemetry
  std::int32_t watchdog_ms = 500;  // >0: fault when no authenticated host message (the host's
                                   // 100 ms Heartbeats included) arrives this long; 0 = off
  std::array<std::uint8_t, 16> key{0x67, 0x72, 0x69, 0x70, 0x6b, 0x69, 0x74, 0x2d,   // 128-bit link key; the
                                   0x64, 0x65, 0x76, 0x2d, 0x6b, 0x65, 0x79, 0x21};  // default is public
  std::int32_t boot_nonce = 0;  // this boot's session (host_link_auth.hpp): must differ per boot
                                // (gripkit-fw draws it at start, lockstep derives it from the seed)
};

struct SafetyParams {
  bool require_reset_at_start = true;  // nothing moves before a first host Reset
  std::int32_t arm_timeout_ms = 250;   // device staleness watched by the supervisor; the arm's age
                                       // includes the heartbeat age (up to one period normally)
  std::int32_t gripper_timeout_ms = 100;
  std::int32_t ft_timeout_ms = 20;
  std::int32_t hand_timeout_ms = 50;
  hal::ArmJoints qd_max_rad_s{3.3, 3.3, 3.3, 3.3, 3.3, 3.3};
  std::int32_t limit_debounce_samples = 3;
  double ft_force_limit_n = 120.0;  // hard collision limit (above the approach watch)
  double ft_torque_limit_nm = 10.0;
  std::int32_t ft_debounce_samples = 2;
  bool bus_passive_is_fault = true;
  double max_stop_time_s = 2.0;
  std::int32_t reset_settle_ms = 500;  // wait for device latches to clear before the supervisor reset
};

struct MotionParams {
  hal::ArmJoints joint_speed_max_rad_s{3.14159, 3.14159, 3.14159, 3.14159, 3.14159, 3.14159};
  hal::ArmJoints joint_accel_max_rad_s2{3.0, 3.0, 3.0, 3.0, 3.0, 3.0};
  double linear_speed_max_m_s = 0.25;
  double linear_accel_max_m_s2 = 1.0;
  double angular_speed_max_rad_s = 1.0;
  double angular_accel_max_rad_s2 = 2.0;
};

struct CollisionParams {
  double force_threshold_n = 8.0;  // approach contact watch (bias removed)
  double torque_threshold_nm = 1.0;
  std::int32_t debounce_samples = 2;
  std::int32_t tare_samples = 50;
};

struct SequencerParams {
  hal::ArmJoints home_joints_rad{0.0, -1.2, 1.5, -1.9, -1.5708, 0.0};
  double lift_height_m = 0.10;
  double approach_speed_scale = 0.3;
  double power_overtravel_m = 0.03;
  double power_backoff_m = 0.005;
  double pre_grasp_timeout_s = 15.0;
  double approach_timeout_s = 15.0;
  double close_timeout_s = 5.0;
};

// Visual-servo refinement (firmware/control/visual_servo.hpp, ServoModule). Off by default: the grasp
// then closes right after the approach.
struct ServoParams {
  bool enabled = false;             // refine with the visual servo between approach and close
  double refine_timeout_s = 5.0;    // sequencer: refine step timeout
  double refine_standoff_m = 0.06;  // pinch: the approach stops this short; refine aligns there, then goes in
  double gain_at_goal = 1.5;        // 1/s
  double gain_far = 4.0;            // 1/s
  double gain_slope = 30.0;         // 1/(s m)
  double rotation_length_m = 0.1;   // m per rad in the combined error norm
  double max_linear_m_s = 0.10;
  double max_angular_rad_s = 0.5;
  double min_quality = 0.2;
  double max_measurement_age_s = 0.25;  // older captures are ignored at arrival
  double future_tolerance_s = 0.005;
  double hold_age_s = 0.2;        // no fresh measurement: hold
  double vision_timeout_s = 1.0;  // no fresh measurement: fault (vision lost)
  double converge_position_m = 0.002;
  double converge_angle_rad = 0.0175;
  std::int32_t converge_ticks = 25;  // arm-rate ticks inside the tolerance
  double jacobian_damping = 0.01;    // DLS damping of twist -> joint velocity
};

// Tactile exploration and affordance execution with the hand (HandModule, docs/tactile-exploration.md).
struct ExploreParams {
  std::array<double, 3> workspace_min_m{-1.0, -1.0,
                                        -0.02};  // base frame: boxes, attractors and targets inside
  std::array<double, 3> workspace_max_m{1.0, 1.0, 1.0};
  double grid_spacing_m = 0.012;  // initial attractor grid over the box
  std::int32_t max_grid_attractors = 2048;
  double softening_m = 0.01;
  double fingertip_gain = 2e-3;  // v = -gain grad(Phi), m/s per (charge/m^2)
  double fingertip_max_speed_m_s = 0.05;
  double contact_charge = 0.002;
  double min_contact_force_n = 0.05;     // a pad contact below this is ignored
  bool arm_enabled = true;               // stream the arm part of the VMC solution (Topics::arm_stream)
  double arm_weight = 0.01;              // VMC joint weight of the arm (hand joints 1): the fingers do the
                                         // fingertip motion, the arm mainly carries the TCP
  double joint_kp_nm_per_rad = 0.5;      // hand joint PD on the VMC reference
  double joint_kd_nm_s_per_rad = 0.005;  // (the velocity is a finite difference at the hand rate: keep small)
  double tcp_field_gain = 5e-4;  // exploring: TCP v = -gain grad(Phi) (+ follow), m/s per (charge/m^2)
  double tcp_follow = 1.0;       // exploring: the TCP also moves with this x the tips' mean field velocity
  double tcp_floor_height_m = 0.155;  // exploring: TCP floor above the box bottom (fingers ~0.13 m long)
  double tip_floor_height_m = 0.025;  // exploring: fingertip-centre floor above the box bottom (tip r 14 mm)
  double tcp_gain_per_s = 2.0;        // P gain of the TCP towards its station / approach pose
  double tcp_max_speed_m_s = 0.05;
  double arm_windup_gain_per_s =
      10.0;                        // exploring: the arm stream pulls the trajectory's target back to the
                                   // measured joints (a blocked arm must not press the hand with the lead)
  double stall_speed_m_s = 0.008;  // stall: windowed TCP and mean fingertip speeds both below this
  double stall_time_s = 0.4;       // reconfiguration observer (firmware/control/reconfiguration.hpp)
  double small_duration_s = 0.5;
  double stall_window_s = 0.25;  // RCP speeds for the stall test: displacement over this window
  std::int32_t max_small_failures = 3;
  std::int32_t batch_period_ms =
      100;  // a ContactStream batch goes out when full or this long after its first contact
  double stream_spacing_m =
      0.002;  // a contact this close to the fingertip's last streamed one is not streamed
  std::int32_t status_period_ms = 100;  // ExploreStatus period (also sent on every change)
  // Execution of an affordance.
  double approach_clearance_m = 0.02;  // approach pose: the fingertips' centroid this far back along the
                                       // approach from the targets' centroid (the hand keeps its shape)
  double preshape_offset_m =
      0.03;  // fingertips first go this far outside their targets (away from the centre)
  double approach_tolerance_m = 0.01;
  double approach_timeout_s = 10.0;
  double close_speed_m_s = 0.02;
  double squeeze_depth_m = 0.01;  // close towards a point this far inside the target
  double close_timeout_s = 5.0;
  std::int32_t contact_debounce_ticks = 5;  // hand ticks a fingertip must touch to count as in contact
  double lift_speed_m_s = 0.03;
  double lift_timeout_s = 10.0;
  double hold_time_s = 2.0;   // lifted and every assigned tip in contact this long: held
  double grip_force_n = 5.0;  // squeeze of the thumb (the fingers share it) once in contact; holds
                              // 0.35 kg at mu 0.5 with margin (J^T F feed-forward)
  double approach_standoff_m =
      0.06;                      // the descent starts this far back along the approach from the grasp pose
  double reshape_rise_m = 0.04;  // execution first lifts the TCP this much (clear of the object) ...
  double reshape_speed_rad_s = 1.0;  // ... then moves the hand joints' reference to their shape at kStart at
                                     // this rate (0: no rise/reshape, plan from the shape at kExecute)
  double reshape_tolerance_rad =
      0.1;  // reshape done when every hand joint is within this of the kStart shape
};

struct Params {
  ExecutiveParams executive;
  ArmParams arm;
  GripperParams gripper;
  HandParams hand;
  FtParams ft;
  HostParams host;
  SafetyParams safety;
  MotionParams motion;
  CollisionParams collision;
  SequencerParams sequencer;
  ServoParams servo;
  ExploreParams explore;
};

// kHex: bytes (std::uint8_t elements), written in JSON as one string of 2 x count hex digits.
enum class ParamType : std::uint8_t { kFloat, kInt, kBool, kHex };
const char* to_string(ParamType t);

struct ParamDesc {
  const char* name;  // dotted JSON path, "arm.sync_rate_hz"
  const char* unit;  // "Hz", "ms", "rad", "" for counts/flags
  const char* help;
  ParamType type;
  std::uint8_t count;  // 1 = scalar, > 1 = fixed-length array
  double min;
  double max;
  std::size_t offset;  // of the first element in Params
};

std::span<const ParamDesc> param_table();
const ParamDesc* find_param(std::string_view name);

// Why a parameter set was refused. ok() when reason is empty.
struct ParamError {
  const char* field = "";   // table name (or the cross-field rule's main field)
  int index = -1;           // array element, -1 for scalars
  const char* reason = "";  // static text: "above maximum", "not an integer", ...
  double value = 0.0;       // the offending value
  constexpr bool ok() const { return reason[0] == '\0'; }
};

// Sets element `index` of `desc` to `value` (ints must be integral, bools 0 or 1, all finite).
// Range is not checked here (validate() does). kInvalid with `err` filled on a type mismatch.
Status set_param(Params& params, const ParamDesc& desc, std::size_t index, double value, ParamError* err);
double get_param(const Params& params, const ParamDesc& desc, std::size_t index);

// Every range in the table, then the cross-field rules. The first problem found.
ParamError validate(const Params& params);

// Rate-group divider of `rate_hz` on a base of `base_rate_hz`: round(base / rate), >= 1.
// kOutOfRange when the achieved rate is more than 2% off the requested one.
Expected<std::uint32_t> rate_divider(std::int32_t base_rate_hz, double rate_hz);

}  // namespace gk::fw
