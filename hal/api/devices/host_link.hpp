#pragma once
// The host link as firmware sees it: decoded host commands in, reports out.
// Implemented by hal/devices/host_link_endpoint (ISO-TP on the host bus, hal/protocol/host_link codec).
//
// Contract (real-time safe, allocation-free, non-blocking):
//  - receive() pops the oldest decoded command from a fixed queue; false when empty. Malformed,
//    unauthenticated and replayed messages never reach it (they are counted in health().rx_rejected
//    and by reason in auth()). health().last_rx_ns is the time of the last authenticated, fresh
//    host message (Heartbeats included): the host watchdog's input.
//  - send() encodes and queues a report; kFull when the transmit queue is full (the report is dropped
//    and counted), kInvalid when the report is not encodable (count over capacity, non-finite values).

#include <cstdint>

#include "hal/api/devices/device_health.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "hal/base/status.hpp"

namespace gk::hal {

// Authentication state of the link (hal/protocol/host_link_auth.hpp), counts since boot.
struct HostLinkAuth {
  std::uint32_t session = 0;        // this boot's session, announced in StatusReport
  std::uint32_t host_counter = 0;   // last accepted host counter
  std::uint32_t bad_mac = 0;        // refused: CRC good, MAC wrong (forged, altered, another key)
  std::uint32_t stale_counter = 0;  // refused: counter <= last accepted (replay within this boot)
  std::uint32_t wrong_session = 0;  // refused: authenticated under another session (replay of an old boot)
};

class HostLink {
 public:
  virtual ~HostLink() = default;

  virtual bool receive(HostCommand& out) = 0;
  virtual Status send(const FirmwareReport& report) = 0;

  virtual const DeviceHealth& health() const = 0;
  virtual HostLinkAuth auth() const { return {}; }
};

}  // namespace gk::hal
