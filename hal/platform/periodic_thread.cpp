#include "hal/platform/periodic_thread.hpp"

#include <time.h>

#include <cerrno>

#include "hal/platform/clock.hpp"

namespace gk::hal {

PeriodicThread::~PeriodicThread() {
  request_stop();
  join();
}

Status PeriodicThread::start(const PeriodicConfig& config, Body body, void* context) {
  if (thread_.joinable()) return Status::kFull;
  if (config.period_ns <= 0 || body == nullptr) return Status::kInvalid;
  config_ = config;
  body_ = body;
  context_ = context;
  stop_.store(false);
  ready_.store(false);
  realtime_ = RealtimeReport{};
  thread_ = std::thread([this] { loop(); });
  while (!ready_.load(std::memory_order_acquire)) {
    timespec t{0, 200'000};
    nanosleep(&t, nullptr);
  }
  return Status::kOk;
}

void PeriodicThread::join() {
  if (thread_.joinable()) thread_.join();
}

PeriodicStats PeriodicThread::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

void PeriodicThread::publish(const PeriodicStats& s) {
  if (snapshot_mutex_.try_lock()) {  // never wait for a reader
    snapshot_ = s;
    snapshot_mutex_.unlock();
  }
}

void PeriodicThread::loop() {
  make_current_thread_realtime(config_.realtime, realtime_);
  ready_.store(true, std::memory_order_release);

  const DurationNs period = config_.period_ns;
  PeriodicStats s;
  TimeNs deadline = monotonic_ns() + period;
  s.first_deadline_ns = deadline;
  TimeNs next_publish = deadline + config_.stats_snapshot_ns;
  std::uint64_t index = 0;
  while (!stop_.load(std::memory_order_relaxed)) {
    const timespec ts = ns_to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      if (stop_.load(std::memory_order_relaxed)) break;
    }
    if (stop_.load(std::memory_order_relaxed)) break;
    const TimeNs woke = monotonic_ns();
    wake_ns_ = woke;
    s.wake_latency.record(woke - deadline);
    body_(context_, Tick{deadline, period, index++});
    const TimeNs end = monotonic_ns();
    s.cost.record(end - woke);
    ++s.ticks;
    s.last_deadline_ns = deadline;
    deadline += period;
    if (end > deadline) {
      ++s.overruns;
      const DurationNs behind = end - deadline;
      if (behind > static_cast<DurationNs>(config_.max_catch_up_periods) * period) {
        const DurationNs skip = behind / period + 1;
        deadline += skip * period;
        s.skipped += static_cast<std::uint64_t>(skip);
      }
    }
    if (end >= next_publish) {
      publish(s);
      next_publish = end + config_.stats_snapshot_ns;
    }
  }
  std::lock_guard<std::mutex> lock(snapshot_mutex_);  // the final figures, always
  snapshot_ = s;
}

}  // namespace gk::hal
