#pragma once
// Check macros for code without exceptions: a failed check returns a Status
// (and may bump a counter) instead of aborting.

#include "hal/base/status.hpp"

// Returns `status` from the enclosing function when `cond` is false.
#define GK_CHECK(cond, status)    \
  do {                            \
    if (!(cond)) return (status); \
  } while (0)

// Same, and increments `counter` (a gk::Counter) first.
#define GK_CHECK_COUNT(cond, status, counter) \
  do {                                        \
    if (!(cond)) {                            \
      (counter).inc();                        \
      return (status);                        \
    }                                         \
  } while (0)

// Propagates a non-ok Status.
#define GK_TRY(expr)                                      \
  do {                                                    \
    const ::gk::Status gk_try_s_ = (expr);                \
    if (gk_try_s_ != ::gk::Status::kOk) return gk_try_s_; \
  } while (0)
