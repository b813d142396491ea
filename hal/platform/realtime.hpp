#pragma once
// Real-time setup of a process and a thread: mlockall(MCL_CURRENT | MCL_FUTURE) and SCHED_FIFO, each when
// permitted. Without the privilege (no CAP_SYS_NICE / CAP_IPC_LOCK, RLIMIT_RTPRIO or RLIMIT_MEMLOCK too
// low, a container) the call does not fail: it reports what it could not do in `warning` (one line, for the
// caller to print) and the thread runs SCHED_OTHER. Configure-time code (before the loop starts).

#include <array>
#include <cstdint>

namespace gk::hal {

struct RealtimeRequest {
  bool lock_memory = true;
  bool fifo = true;
  int priority = 80;  // SCHED_FIFO priority 1..99
  int cpu = -1;       // pin the thread to this CPU (-1: no pinning)
};

struct RealtimeReport {
  bool memory_locked = false;
  bool fifo = false;
  int priority = 0;
  bool pinned = false;
  std::array<char, 320> warning{};  // "" when everything requested was done
  bool ok() const { return warning[0] == '\0'; }
};

// Locks the process's memory (all threads). Call once, early. Sanitizer builds (ASan, TSan, MSan) skip it
// and say so in `report`: mlockall would fault in the sanitizer's whole shadow reservation.
void lock_process_memory(RealtimeReport& report);
// Makes the calling thread SCHED_FIFO at `priority` and pins it. Fills `report`.
void make_current_thread_realtime(const RealtimeRequest& request, RealtimeReport& report);

}  // namespace gk::hal
