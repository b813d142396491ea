#pragma once
// Contact/collision detection on the wrist force/torque sensor: bias removal (tare) plus a threshold with a
// debounce of N consecutive samples.
//
// Tare: a new tare_request_id starts averaging the next tare_samples valid samples into the bias (keep the
// arm still meanwhile). Detection is paused during a tare; the output says tared once a bias exists.
// Detection (while armed and tared): |F - F_bias| > force_threshold_n or |T - T_bias| > torque_threshold_n_m
// for debounce_samples consecutive valid samples. The detection latches (collision = true, with the time and
// magnitude of the first detecting sample) until `clear` or a new tare. Latency from a force step to
// detection is (debounce_samples - 1) sample periods: 1 ms with the default of 2 at 1 kHz. Invalid samples
// (valid = false or non-finite) reset the debounce run and are counted; more than max_invalid_run consecutive
// ones set `sensor_fault` (the supervisor's staleness watch is the primary guard).
//
// Units: N, Nm, sensor frame. Ownership: the runtime owns one per F/T sensor. Not thread-safe.
// Real-time: step() is @rt_safe, O(1), no heap. Call rate: every F/T sample (1 kHz).

#include <cstdint>

#include "firmware/control/math_types.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/param_defaults.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::fw {

inline constexpr int kMaxDebounceSamples = 64;
inline constexpr int kMaxTareSamples = 10000;

// Defaults of fields that are firmware parameters are the parameters' (collision.*).
struct CollisionDetectorConfig {
  double force_threshold_n = param_defaults::collision::force_threshold_n;
  double torque_threshold_n_m = param_defaults::collision::torque_threshold_n_m;
  int debounce_samples = param_defaults::collision::debounce_samples;  // 1..kMaxDebounceSamples
  int tare_samples = param_defaults::collision::tare_samples;          // 1..kMaxTareSamples
  int max_invalid_run = 20;  // consecutive invalid samples before sensor_fault
};

struct CollisionInput {
  Vec3 force_n = Vec3::Zero();
  Vec3 torque_n_m = Vec3::Zero();
  bool valid = false;
  bool armed = false;                 // level: detect only while set
  std::uint32_t tare_request_id = 0;  // a new non-zero id starts a tare
  bool clear = false;                 // level: clears a latched detection
};

struct CollisionOutput {
  bool collision = false;  // latched detection
  bool armed = false;
  bool tared = false;  // a bias is available and no tare is running
  bool taring = false;
  bool sensor_fault = false;
  std::uint32_t tare_id = 0;    // last completed tare request
  Vec3 force_n = Vec3::Zero();  // bias-compensated, last valid sample
  Vec3 torque_n_m = Vec3::Zero();
  double force_magnitude_n = 0.0;
  double torque_magnitude_n_m = 0.0;
  TimeNs detected_at_ns = 0;  // first detecting sample (valid when collision)
  double detected_force_n = 0.0;
};

struct CollisionCounters {
  Counter invalid_samples;
  Counter detections;
  Counter tares;
};

class CollisionDetector {
 public:
  struct State {
    Vec3 force_bias = Vec3::Zero();
    Vec3 torque_bias = Vec3::Zero();
    Vec3 force_sum = Vec3::Zero();
    Vec3 torque_sum = Vec3::Zero();
    int tare_count = 0;
    bool taring = false;
    bool tared = false;
    std::uint32_t last_tare_request = 0;
    std::uint32_t tare_id = 0;
    int above_run = 0;
    int invalid_run = 0;
    bool collision = false;
    TimeNs detected_at_ns = 0;
    double detected_force_n = 0.0;
    Vec3 force = Vec3::Zero();
    Vec3 torque = Vec3::Zero();
  };

  CollisionDetector();
  explicit CollisionDetector(const CollisionDetectorConfig& config);
  Status configure(const CollisionDetectorConfig& config);  // kInvalid keeps the old one
  const CollisionDetectorConfig& config() const { return config_; }
  const State& state() const { return state_; }
  const CollisionCounters& counters() const { return counters_; }

  CollisionOutput step(const Tick& tick, const CollisionInput& in);  // @rt_safe, O(1)

 private:
  CollisionDetectorConfig config_;
  State state_;
  CollisionCounters counters_;
};

}  // namespace gk::fw
