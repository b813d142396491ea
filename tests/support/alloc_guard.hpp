#pragma once
// The allocation guard of the tests: support/alloc_counter's counter under the test namespace. Link
// gk_test_support into the test executable.
//
//   gk::test::AllocGuard guard;        // arms
//   run_ticks(10'000);
//   EXPECT_EQ(guard.allocations(), 0u);

#include "support/alloc_counter/alloc_counter.hpp"

namespace gk::test {

using gk::AllocGuard;
using gk::armed_allocations;
using gk::counting_method;
using gk::malloc_is_counted;

}  // namespace gk::test
