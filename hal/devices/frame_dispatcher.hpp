#pragma once
// Routes received frames by identifier to the drivers that share one bus (the tool bus carries the
// SMP gripper and the F/T sensor). One dispatcher per bus; the executive pumps it every base tick.
//
// Routes are (id, mask, sink): a data frame goes to the first route with (frame.id & mask) ==
// (id & mask). Extended-id frames, and frames no route claims, are counted and dropped. Error frames
// are counted (drivers read the bus error state from CanBus::error_state()).
// Real-time: add_route() is configure-time; pump() is allocation-free and bounded by max_frames.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/can_frame.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

// Anything that consumes frames from a dispatcher.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Called from pump() with the firmware time of the pump. Must be real-time safe.
  virtual void on_frame(const CanFrame& frame, TimeNs now_ns) = 0;
};

struct DispatcherCounters {
  Counter routed;
  Counter unrouted;  // no route matched
  Counter extended;  // 29-bit frames (none of our protocols use them)
  Counter error_frames;
  Counter pump_limit;  // pumps that stopped at max_frames with frames still pending
};

class FrameDispatcher {
 public:
  static constexpr std::size_t kMaxRoutes = 16;
  static constexpr std::size_t kDefaultMaxFrames = 128;

  FrameDispatcher() = default;
  explicit FrameDispatcher(CanBus& bus) : bus_(&bus) {}
  void bind(CanBus& bus) { bus_ = &bus; }
  CanBus* bus() const { return bus_; }

  // kFull beyond kMaxRoutes.
  Status add_route(std::uint32_t id, std::uint32_t mask, FrameSink& sink);
  void clear_routes() { route_count_ = 0; }

  // Drains up to `max_frames` from the bus and routes them. Returns the frames taken.
  std::size_t pump(TimeNs now_ns, std::size_t max_frames = kDefaultMaxFrames);
  // Routes one frame as if received (tests, replays).
  void dispatch(const CanFrame& frame, TimeNs now_ns);

  const DispatcherCounters& counters() const { return counters_; }

 private:
  struct Route {
    std::uint32_t id = 0;
    std::uint32_t mask = 0;
    FrameSink* sink = nullptr;
  };
  CanBus* bus_ = nullptr;
  std::array<Route, kMaxRoutes> routes_{};
  std::size_t route_count_ = 0;
  DispatcherCounters counters_;
};

}  // namespace gk::hal
