#pragma once
// POSIX helpers shared by the socket backends (udp, socketcan). Header only; backend code, never firmware.
//   realtime_now_ns()     CLOCK_REALTIME in ns: the receive timestamp when the kernel gave none (python-can
//                         stamps frames with wall time too).
//   format_os_error(...)  "what: strerror(err)" (or "what" when err is 0) into a fixed buffer, truncated.
// Real-time: no allocation; strerror is not thread safe on every libc, so call it from the bus's thread.

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "hal/base/time.hpp"

namespace gk::hal::os {

inline TimeNs realtime_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

template <std::size_t N>
void format_os_error(char (&out)[N], const char* what, int err) {
  if (err != 0) {
    std::snprintf(out, N, "%s: %s", what, std::strerror(err));
  } else {
    std::snprintf(out, N, "%s", what);
  }
}

}  // namespace gk::hal::os
