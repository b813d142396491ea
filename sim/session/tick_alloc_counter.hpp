#pragma once
// The allocation guard of a lockstep run: FirmwareTickHooks that arm an AllocGuard around every
// Firmware::tick (the plant and the host tasks allocate and are not firmware) and sum what it counts.
// An optional inner hook runs outside the guard (before it is armed, after it is read).
// Header only (links gk_alloc_counter). Not thread-safe: the loop calls it from its one thread.

#include <cstdint>
#include <optional>

#include "sim/lockstep/firmware_in_loop.hpp"
#include "support/alloc_counter/alloc_counter.hpp"

namespace gk::sim {

class TickAllocationCounter final : public FirmwareTickHooks {
 public:
  explicit TickAllocationCounter(FirmwareTickHooks* inner = nullptr) : inner_(inner) {}

  void before_firmware_tick(const Tick& tick) override {
    if (inner_) inner_->before_firmware_tick(tick);
    guard_.emplace();
  }
  void after_firmware_tick(const Tick& tick) override {
    allocations_ += guard_->allocations();
    guard_.reset();
    ++ticks_;
    if (inner_) inner_->after_firmware_tick(tick);
  }

  std::uint64_t allocations() const { return allocations_; }  // in firmware ticks so far
  std::uint64_t ticks() const { return ticks_; }              // firmware ticks counted

 private:
  FirmwareTickHooks* inner_;
  std::optional<AllocGuard> guard_;
  std::uint64_t allocations_ = 0;
  std::uint64_t ticks_ = 0;
};

}  // namespace gk::sim
