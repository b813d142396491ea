#pragma once
// A gtest fixture that runs every test body of firmware/control under the allocation guard: a heap allocation
// anywhere in a test (construction, configure, step, checks) fails that test. Link gk_test_support.
// (A failing EXPECT allocates its message, so a failing test also reports allocations; fix the first
// failure.)

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>

#include "tests/support/alloc_guard.hpp"

namespace gk::fw::testing {

class GuardedTest : public ::testing::Test {
 protected:
  void SetUp() override { guard_.emplace(); }
  void TearDown() override {
    const std::uint64_t n = guard_->allocations();
    guard_.reset();
    EXPECT_EQ(n, 0u) << "heap allocations during the test";
  }

 private:
  std::optional<gk::test::AllocGuard> guard_;
};

}  // namespace gk::fw::testing
