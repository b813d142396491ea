#pragma once
// Sends StatusReport and Telemetry to the host at the status rate (30 Hz): sequencer phase, outcome and
// reason, the host's id of the current grasp, latched fault count and first fault code, lift height
// (TCP target height above the grasp pose while lifting/verifying), joint positions, gripper opening and
// force, wrench; the link's authentication state (session, last accepted host counter, refused host
// messages by reason, saturating at 65535). A report the link refuses (queue full) is counted and dropped.
// Real-time safe, O(1).

#include <cstdint>

#include "firmware/runtime/module.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/devices/arm.hpp"
#include "hal/api/devices/ft_sensor.hpp"
#include "hal/api/devices/gripper.hpp"
#include "hal/api/devices/host_link.hpp"

namespace gk::fw {

struct StatusSources {
  hal::Arm* arm = nullptr;
  hal::Gripper* gripper = nullptr;
  hal::FtSensor* ft = nullptr;
};

class StatusModule final : public Module {
 public:
  void configure(hal::HostLink& host, const StatusSources& sources, Topics& topics) {
    host_ = &host;
    src_ = sources;
    topics_ = &topics;
  }
  const char* name() const override { return "status"; }
  void run(const Tick& tick) override;

  const hal::StatusReport& last_status() const { return status_; }
  std::uint32_t sent() const { return sent_; }
  std::uint32_t dropped() const { return dropped_; }

 private:
  hal::HostLink* host_ = nullptr;
  StatusSources src_;
  Topics* topics_ = nullptr;
  hal::StatusReport status_{};
  std::uint32_t sent_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace gk::fw
