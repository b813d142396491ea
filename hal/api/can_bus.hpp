#pragma once
// The CanBus interface every backend implements and every driver uses.
// Contract:
//  - send() is non-blocking: it queues the frame or returns kFull/kBusOff/kTimeout; it never waits.
//    `deadline_ns` is on the bus clock; a frame still queued after its deadline is dropped and counted.
//  - receive() polls: kOk with a frame, or kWouldBlock when nothing is pending. Never blocks.
//  - Filters are applied on receive; an empty filter list accepts everything.
//  - Real-time safe after open(): no allocation, no locks held across calls by the caller's thread.

#include <cstdint>
#include <span>

#include "hal/api/can_frame.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal {

// Deadline for frames that may wait in the queue forever.
inline constexpr TimeNs kNoDeadline = INT64_MAX;

// Acceptance filter in SocketCAN semantics: match when (rx_id & mask) == (id & mask),
// and when `match_extended`, the frame's extended flag must equal `extended`.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
  bool match_extended = false;
  bool invert = false;  // accept what does not match

  constexpr bool accepts(const CanFrame& f) const {
    bool m = (f.id & mask) == (id & mask);
    if (match_extended) m = m && (f.extended == extended);
    return invert ? !m : m;
  }
};

inline constexpr std::size_t kMaxFilters = 16;

// Frame passes when the list is empty or any filter accepts it.
constexpr bool filters_accept(std::span<const CanFilter> filters, const CanFrame& f) {
  if (filters.empty()) return true;
  for (const CanFilter& flt : filters) {
    if (flt.accepts(f)) return true;
  }
  return false;
}

// ISO 11898-1 fault confinement.
enum class BusErrorState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };

constexpr const char* to_string(BusErrorState s) {
  switch (s) {
    case BusErrorState::kErrorActive:
      return "error-active";
    case BusErrorState::kErrorWarning:
      return "error-warning";
    case BusErrorState::kErrorPassive:
      return "error-passive";
    case BusErrorState::kBusOff:
      return "bus-off";
  }
  return "unknown";
}

// State from the transmit and receive error counters (warning 96, passive 128, bus-off 256).
constexpr BusErrorState error_state_from_counters(std::uint32_t tec, std::uint32_t rec) {
  if (tec >= 256) return BusErrorState::kBusOff;
  if (tec >= 128 || rec >= 128) return BusErrorState::kErrorPassive;
  if (tec >= 96 || rec >= 96) return BusErrorState::kErrorWarning;
  return BusErrorState::kErrorActive;
}

struct BusErrorCounters {
  BusErrorState state = BusErrorState::kErrorActive;
  std::uint32_t tec = 0;  // transmit error counter
  std::uint32_t rec = 0;  // receive error counter
};

struct CanBusCounters {
  Counter tx_frames;         // frames handed to the wire
  Counter rx_frames;         // frames delivered to receive()
  Counter tx_rejected;       // send() refused (queue full, bus-off)
  Counter tx_deadline_miss;  // dropped because their deadline passed
  Counter rx_overflow;       // received but dropped: receive queue full
  Counter rx_filtered;       // dropped by acceptance filters
  Counter rx_malformed;      // undecodable input (datagrams, socket reads)
  Counter error_frames;      // error frames seen
  Counter bus_off_events;    // transitions into bus-off
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  virtual Status send(const CanFrame& frame, TimeNs deadline_ns) = 0;
  virtual Status receive(CanFrame& out) = 0;
  // Replaces the filter list (at most kMaxFilters). Not on the tick path.
  virtual Status set_filters(std::span<const CanFilter> filters) = 0;
  virtual BusErrorCounters error_state() const = 0;
  virtual const CanBusCounters& counters() const = 0;
  // Name used as the interface column in logs ("arm", "can0").
  virtual const char* name() const = 0;
};

}  // namespace gk::hal
