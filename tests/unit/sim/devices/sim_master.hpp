#pragma once
// Test support for the emulated devices: scenarios built in code and a scripted bus master that steps
// the lockstep simulator and keeps every frame it receives. The master speaks hal/protocol only.

#include <gtest/gtest.h>

#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "hal/api/can_frame.hpp"
#include "hal/backends/inproc/inproc_bus.hpp"
#include "hal/base/units.hpp"
#include "sim/lockstep/scenario.hpp"
#include "sim/lockstep/simulator.hpp"

namespace gk::sim::test {

// The arm over the table with the tool pointing down (TCP at about (0.487, 0.109, 0.249)), no objects,
// no noise, no faults.
inline Scenario base_scenario(ToolKind tool) {
  Scenario s;
  s.name = "test";
  s.source = "<test>";
  s.plant.tool = tool;
  s.plant.arm.initial_q = {units::kPi,      -units::kPi / 2, units::kPi / 2,
                           -units::kPi / 2, -units::kPi / 2, 0.0};
  return s;
}

using FramePredicate = std::function<bool(const hal::CanFrame&)>;

inline FramePredicate id_is(std::uint32_t id) {
  return [id](const hal::CanFrame& f) { return f.id == id && !f.rtr; };
}

class Master {
 public:
  Master(Simulator& sim, std::string_view bus) : sim_(sim), ep_(sim.attach(bus, "master")) {}

  void send(const hal::CanFrame& f) { ASSERT_EQ(ep_.send(f, hal::kNoDeadline), Status::kOk); }
  void send(const Expected<hal::CanFrame>& f) {
    ASSERT_TRUE(f.has_value());
    send(*f);
  }
  // Steps `n` ticks, keeping what arrives.
  void step(int n = 1) {
    for (int i = 0; i < n; ++i) {
      sim_.step();
      drain();
    }
  }
  void drain() {
    hal::CanFrame f;
    while (ep_.receive(f) == Status::kOk) rx_.push_back(f);
  }
  // Steps until a frame received from now on matches (at most `max_ticks`).
  std::optional<hal::CanFrame> wait_for(const FramePredicate& match, int max_ticks) {
    std::size_t seen = rx_.size();
    for (int i = 0; i < max_ticks; ++i) {
      step();
      for (; seen < rx_.size(); ++seen) {
        if (match(rx_[seen])) return rx_[seen];
      }
    }
    return std::nullopt;
  }
  std::size_t count(const FramePredicate& match, std::size_t from = 0) const {
    std::size_t n = 0;
    for (std::size_t i = from; i < rx_.size(); ++i) n += match(rx_[i]) ? 1 : 0;
    return n;
  }
  std::vector<hal::CanFrame> matching(const FramePredicate& match, std::size_t from = 0) const {
    std::vector<hal::CanFrame> out;
    for (std::size_t i = from; i < rx_.size(); ++i) {
      if (match(rx_[i])) out.push_back(rx_[i]);
    }
    return out;
  }
  std::vector<hal::CanFrame>& rx() { return rx_; }
  std::size_t mark() const { return rx_.size(); }
  hal::inproc::InprocEndpoint& endpoint() { return ep_; }
  Simulator& sim() { return sim_; }

 private:
  Simulator& sim_;
  hal::inproc::InprocEndpoint& ep_;
  std::vector<hal::CanFrame> rx_;
};

}  // namespace gk::sim::test
