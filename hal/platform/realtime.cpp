#include "hal/platform/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

// ASan, TSan and MSan reserve terabytes of shadow memory; mlockall would try to fault all of it in.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GK_SANITIZER_SHADOW 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define GK_SANITIZER_SHADOW 1
#endif
#endif

namespace gk::hal {
namespace {

void append(RealtimeReport& r, const char* what) {
  const std::size_t used = std::strlen(r.warning.data());
  std::snprintf(r.warning.data() + used, r.warning.size() - used, "%s%s", used ? "; " : "", what);
}

}  // namespace

void lock_process_memory(RealtimeReport& report) {
#ifdef GK_SANITIZER_SHADOW
  append(report, "memory not locked: sanitizer build (its shadow memory cannot be locked)");
  return;
#endif
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.memory_locked = true;
    return;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "mlockall failed (%s): memory not locked, page faults may add latency",
                std::strerror(errno));
  append(report, buf);
}

void make_current_thread_realtime(const RealtimeRequest& request, RealtimeReport& report) {
  if (request.fifo) {
    sched_param sp{};
    sp.sched_priority = request.priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (e == 0) {
      report.fifo = true;
      report.priority = request.priority;
    } else {
      char buf[160];
      std::snprintf(buf, sizeof buf, "SCHED_FIFO %d not permitted (%s): running SCHED_OTHER",
                    request.priority, std::strerror(e));
      append(report, buf);
    }
  }
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(request.cpu), &set);
    const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (e == 0) {
      report.pinned = true;
    } else {
      char buf[120];
      std::snprintf(buf, sizeof buf, "cannot pin to CPU %d (%s)", request.cpu, std::strerror(e));
      append(report, buf);
    }
  }
}

}  // namespace gk::hal
