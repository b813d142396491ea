#pragma once
// Fault injection on the in-process bus. Every fault is seeded (its own xoshiro256** stream derived from
// the bus seed, the order in which faults were added and FaultSpec::seed), so a run is reproducible.
// A fault is active for virtual times start_ns <= t < stop_ns.
//
// Receive-side faults act on what one receiver (or every receiver) gets; the frame itself was on the
// wire, is in the bus log and was received intact by everyone else. Evaluated at the delivery time:
//   kDrop       each delivery to the target is lost with `probability`
//   kBurstLoss  every delivery to the target is lost while the fault is active (a loss window)
//   kDelay      delivery is late by delay_ns plus a uniform [0, jitter_ns] (with `probability`);
//               later frames may overtake it, as behind a gateway
//   kDuplicate  the frame is delivered twice (with `probability`)
//   kCorrupt    `bit_flips` random payload bits are flipped in the copy delivered (with `probability`);
//               models corruption CRC does not catch (a faulty gateway, driver or memory)
// Transmit-side faults act on a transmitting node. Evaluated when the node would transmit:
//   kErrorFrames  a transmission is destroyed by an error (with `probability`): the bus carries an error
//                 frame instead, the transmitter's TEC rises by 8, every receiver's REC by 1, and the
//                 frame is retransmitted (automatic retransmission). Repeated errors lead to bus-off.
//   kBusOff       the target goes bus-off at start_ns (TEC = 256), once; it recovers by itself after
//                 128 x 11 recessive bits (ISO 11898-1), see InprocBus.
//   kBabble       the target floods babble_id at full bus rate (always pending, wins every arbitration
//                 it can); its own queue stalls. Target kAllEndpoints: a phantom node not attached.
//   kSilent       the target's transmissions are swallowed: taken from its queue, counted as sent,
//                 never on the wire (a dead transceiver TX line that still acks).
// Target: an endpoint index (InprocEndpoint::index()) or kAllEndpoints.

#include <cstdint>
#include <limits>

#include "hal/base/time.hpp"

namespace gk::hal::inproc {

inline constexpr std::uint8_t kAllEndpoints = 0xFF;
inline constexpr TimeNs kForever = std::numeric_limits<TimeNs>::max();

enum class FaultKind : std::uint8_t {
  kDrop,
  kBurstLoss,
  kDelay,
  kDuplicate,
  kCorrupt,
  kErrorFrames,
  kBusOff,
  kBabble,
  kSilent,
};

constexpr const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kDrop:
      return "drop";
    case FaultKind::kBurstLoss:
      return "burst-loss";
    case FaultKind::kDelay:
      return "delay";
    case FaultKind::kDuplicate:
      return "duplicate";
    case FaultKind::kCorrupt:
      return "corrupt";
    case FaultKind::kErrorFrames:
      return "error-frames";
    case FaultKind::kBusOff:
      return "bus-off";
    case FaultKind::kBabble:
      return "babble";
    case FaultKind::kSilent:
      return "silent";
  }
  return "unknown";
}

constexpr bool is_receive_side(FaultKind k) {
  return k == FaultKind::kDrop || k == FaultKind::kBurstLoss || k == FaultKind::kDelay ||
         k == FaultKind::kDuplicate || k == FaultKind::kCorrupt;
}

struct FaultSpec {
  FaultKind kind = FaultKind::kDrop;
  std::uint8_t target = kAllEndpoints;
  TimeNs start_ns = 0;          // on the bus clock; a start in the past means "now"
  TimeNs stop_ns = kForever;    // exclusive
  double probability = 1.0;     // kDrop, kDelay, kDuplicate, kCorrupt, kErrorFrames; in [0, 1]
  DurationNs delay_ns = 0;      // kDelay
  DurationNs jitter_ns = 0;     // kDelay
  std::uint8_t bit_flips = 1;   // kCorrupt: bits flipped per corrupted delivery (1..64)
  std::uint32_t babble_id = 0;  // kBabble: identifier flooded (0x000 = highest priority)
  bool babble_extended = false;
  std::uint8_t babble_len = 8;  // kBabble: classic payload length 0..8 (payload drawn from the stream)
  std::uint64_t seed = 0;       // mixed with the bus seed
};

using FaultId = std::uint8_t;

}  // namespace gk::hal::inproc
