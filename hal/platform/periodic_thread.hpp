#pragma once
// A periodic real-time thread for executables (gripkit-fw runs the firmware's base tick on it).
//
//   PeriodicThread t;
//   t.start(config, [](void* ctx, const Tick& tick) { static_cast<Firmware*>(ctx)->tick(tick); }, &fw);
//   ... t.snapshot() ...            // any thread, any time: the stats published at most stats_snapshot_ns
//   ago t.request_stop(); t.join();     // request_stop() is async-signal-safe
//
// The thread makes itself SCHED_FIFO (when permitted; RealtimeReport says what it could not do) and then
// sleeps with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to each deadline d_k = d_0 + k * period.
// The body gets Tick{now_ns = d_k (CLOCK_MONOTONIC ns), period, k}: the firmware sees exact period spacing
// whatever the wake-up jitter. Per tick it records the wake-up latency (wake - d_k) and the body's cost
// (end - wake); a body that ends after d_{k+1} is an overrun; when it falls behind by more than
// max_catch_up_periods the missed deadlines are skipped (counted) instead of being run back to back.
// Stats are published as a copy under a mutex the thread only try_locks (it never waits for a reader).
// The loop itself is allocation-free; start() and join() are not real-time code.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>

#include "hal/base/status.hpp"
#include "hal/base/time.hpp"
#include "hal/platform/latency_histogram.hpp"
#include "hal/platform/realtime.hpp"

namespace gk::hal {

struct PeriodicConfig {
  DurationNs period_ns = ms(1);
  RealtimeRequest realtime{};
  DurationNs stats_snapshot_ns = ms(500);
  int max_catch_up_periods = 10;
};

struct PeriodicStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;  // the body ended after the next deadline
  std::uint64_t skipped = 0;   // deadlines dropped after falling behind
  LatencyHistogram wake_latency;
  LatencyHistogram cost;
  TimeNs first_deadline_ns = 0;
  TimeNs last_deadline_ns = 0;
};

class PeriodicThread {
 public:
  using Body = void (*)(void* context, const Tick& tick);

  PeriodicThread() = default;
  ~PeriodicThread();
  PeriodicThread(const PeriodicThread&) = delete;
  PeriodicThread& operator=(const PeriodicThread&) = delete;

  // Starts the thread and waits until it applied its real-time setup. kInvalid for a bad period or a null
  // body, kFull when already running.
  Status start(const PeriodicConfig& config, Body body, void* context);
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  void join();
  bool running() const { return thread_.joinable(); }

  const RealtimeReport& realtime() const { return realtime_; }
  PeriodicStats snapshot() const;
  // CLOCK_MONOTONIC ns read right after this tick's clock_nanosleep returned (the time its wake-up
  // latency is measured at). Only from inside the body (the loop thread); real-time safe.
  TimeNs wake_ns() const { return wake_ns_; }

 private:
  void loop();
  void publish(const PeriodicStats& s);

  PeriodicConfig config_{};
  Body body_ = nullptr;
  void* context_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> ready_{false};
  RealtimeReport realtime_{};
  TimeNs wake_ns_ = 0;  // written and read by the loop thread only
  mutable std::mutex snapshot_mutex_;
  PeriodicStats snapshot_{};
};

}  // namespace gk::hal
