#pragma once
// Reconfiguration observer of the potential-field explorer (small and large reconfigurations
// escape structural minima of the field).
//
// A structural minimum shows as the robot standing still while attractors remain: the TCP speed and the
// mean fingertip-RCP speed (measured, low-pass filtered with time constant speed_filter_tau_s) both stay
// below their thresholds for stall_time_s. Then:
//  - small reconfiguration (kSmall) for small_duration_s: the field inverts its attractors (they repel)
//    and adds a bounded dither, so the RCPs leave the minimum; afterwards the field is restored and a
//    settle time (settle_time_s) passes before the stall timer runs again;
//  - a small reconfiguration *fails* when the next stall comes without progress in between (progress =
//    a new contact or a consumed attractor). After max_small_failures consecutive failures the next stall
//    starts a large reconfiguration (kLarge): the RCPs return to the initial configuration; it ends when
//    the caller reports them back (large_done) or after large_timeout_s, and resets the failure count.
//
// Units: s, m/s. Ownership: value type. Real-time: @rt_safe, O(1), no heap, no clock (dt is given).

#include <cstdint>

#include "hal/base/status.hpp"

namespace gk::fw {

enum class ReconfigurationMode : std::uint8_t { kNone = 0, kSmall, kLarge };
const char* to_string(ReconfigurationMode m);

struct ReconfigurationConfig {
  double stall_tcp_speed_m_s = 0.002;
  double stall_rcp_speed_m_s = 0.002;  // mean over the fingertip RCPs
  double stall_time_s = 0.4;
  double speed_filter_tau_s = 0.05;
  double small_duration_s = 0.5;
  double settle_time_s = 0.3;
  int max_small_failures = 3;  // consecutive failed small reconfigurations before a large one, >= 0
  double large_timeout_s = 6.0;
};

struct ReconfigurationInputs {
  double tcp_speed_m_s = 0.0;       // measured
  double mean_rcp_speed_m_s = 0.0;  // measured, mean over fingertip RCPs
  bool progress = false;            // a contact was inserted or an attractor consumed this tick
  bool large_done = false;          // all RCPs back at the initial configuration
  bool enabled = true;              // false: never trigger (nothing to explore); a running one continues
};

// What happened on this step.
enum class ReconfigurationEvent : std::uint8_t {
  kNone = 0,
  kSmallStarted,
  kSmallEnded,
  kLargeStarted,
  kLargeEnded
};

class ReconfigurationObserver {
 public:
  ReconfigurationObserver() = default;
  explicit ReconfigurationObserver(const ReconfigurationConfig& c) { (void)configure(c); }

  // kInvalid (old config kept) for negative or non-finite times/speeds or max_small_failures < 0.
  Status configure(const ReconfigurationConfig& config);
  const ReconfigurationConfig& config() const { return config_; }
  // Back to kNone; filtered speeds start high so that a start from rest is not a stall.
  void reset();

  ReconfigurationEvent step(double dt_s, const ReconfigurationInputs& in);

  ReconfigurationMode mode() const { return mode_; }
  double filtered_tcp_speed() const { return tcp_speed_; }
  double filtered_rcp_speed() const { return rcp_speed_; }
  double stall_time() const { return stall_s_; }
  double phase_time() const { return phase_s_; }
  int consecutive_failures() const { return failures_; }
  std::uint32_t small_count() const { return small_count_; }
  std::uint32_t large_count() const { return large_count_; }
  // Index of the current (or last) small reconfiguration, counted from 0 (drives the dither pattern).
  std::uint32_t small_index() const { return small_count_ == 0 ? 0 : small_count_ - 1; }

 private:
  ReconfigurationConfig config_{};
  ReconfigurationMode mode_ = ReconfigurationMode::kNone;
  double tcp_speed_ = 1.0;
  double rcp_speed_ = 1.0;
  double stall_s_ = 0.0;  // negative during the settle time
  double phase_s_ = 0.0;
  int failures_ = 0;
  bool small_pending_ = false;  // a small reconfiguration ended and no progress has been seen since
  std::uint32_t small_count_ = 0;
  std::uint32_t large_count_ = 0;
};

}  // namespace gk::fw
