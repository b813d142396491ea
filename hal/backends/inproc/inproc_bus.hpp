#pragma once
// Deterministic multi-endpoint CAN bus in virtual time: the wire (InprocBus) and its nodes
// (InprocEndpoint, each a gk::hal::CanBus).
//
// Model:
//  - Time is the bus clock, int64 ns, moved only by advance_to(). send() queues a frame at now().
//  - When the wire is idle, the pending frames of all nodes arbitrate bitwise as on real CAN: 11-bit
//    base id first, then RTR/SRR, then IDE (a standard frame beats an extended one with the same base),
//    then the 18 extension bits, then RTR, then FDF (classic beats FD). Equal keys: the lower endpoint
//    index wins (real nodes must not share an id). Each node offers its FIFO head (TxOrder::kFifo, as
//    SocketCAN) or its highest-priority queued frame (TxOrder::kPriority, as a mailbox controller).
//  - The winner occupies the wire for frame_duration_ns() (hal/api/can_timing.hpp: worst-case stuffing,
//    intermission included; FD data phase at the data rate when BRS). At the end it is delivered to
//    every other attached node that is not bus-off (and to the sender when loopback is on), subject to
//    each node's filters, with timestamp_ns = the end time. The next arbitration starts at that instant.
//  - A frame whose deadline is earlier than the arbitration start is dropped (tx_deadline_miss).
//  - Fault confinement (ISO 11898-1): transmit error TEC += 8, success TEC -= 1; receive error REC += 1,
//    success REC -= 1 (REC > 127 falls to 127). State from error_state_from_counters(). TEC >= 256 is
//    bus-off: the node neither sends nor receives, send() gives kBusOff, its queue is kept (deadlines
//    still apply), and it recovers (TEC = REC = 0) after 128 occurrences of 11 recessive bits: 11 bit
//    times of idle wire each, and one per frame or error seen on the wire (its 11-bit recessive tail).
//    An erroneous transmission lasts its frame time plus 7 bits (error flag + delimiter replace EOF).
//  - Load = busy time / elapsed time, in total and over fixed windows of load_window_ns.
//  - Every frame on the wire (and every error frame) goes to the log sink as a candump -L line with
//    the bus name as interface; same seed and same calls give a bit-identical log.
// Simplifications: no error-passive suspend-transmission delay, no overload frames, a forced bus-off
// does not abort a frame the node already has on the wire, the 11-bit tail after a frame and the idle
// bits after it are counted separately for recovery.
//
// Real-time: no allocation after construction; advance_to() work is bounded by the frames that fit in
// the interval. Not thread-safe: one thread drives the bus and all its endpoints (lockstep).
// Endpoints attach on construction and detach on destruction; the bus must outlive them or be
// destroyed first (it then detaches them).

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

#include "hal/api/can_bus.hpp"
#include "hal/api/can_frame.hpp"
#include "hal/api/can_timing.hpp"
#include "hal/backends/inproc/bus_log.hpp"
#include "hal/backends/inproc/fault.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/prng.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/base/static_vector.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"

namespace gk::hal::inproc {

inline constexpr std::size_t kMaxEndpoints = 16;
inline constexpr std::size_t kTxQueueDepth = 32;   // frames queued per endpoint (incl. one on the wire)
inline constexpr std::size_t kRxQueueDepth = 256;  // frames waiting for receive() per endpoint
inline constexpr std::size_t kMaxFaults = 16;
inline constexpr std::size_t kMaxDelayed = 256;  // late deliveries (kDelay) in flight, whole bus
inline constexpr std::size_t kMaxNameLen = proto::kMaxIfaceName;
inline constexpr TimeNs kNoDeadline = std::numeric_limits<TimeNs>::max();

enum class TxOrder : std::uint8_t { kFifo, kPriority };

struct InprocBusConfig {
  // Interface column of the log. Blanks and non-printable characters become '_', cut at kMaxNameLen.
  std::string_view name = "can0";
  Bitrates rates{};
  bool fd_capable = true;               // false: send() of an FD frame gives kUnsupported
  std::uint64_t seed = 0;               // fault streams derive from it
  DurationNs load_window_ns = ms(100);  // 0: no windowed load
};

struct InprocEndpointConfig {
  std::string_view name = "node";     // CanBus::name(); cut at kMaxNameLen
  bool loopback = false;              // also receive own frames (CAN_RAW_RECV_OWN_MSGS)
  bool receive_error_frames = false;  // deliver error frames (bus errors, state changes) to receive()
  bool auto_bus_off_recovery = true;  // false: stay bus-off until restart()
  TxOrder tx_order = TxOrder::kFifo;
};

struct InprocBusStats {
  Counter frames;          // frames completed on the wire (including babble)
  Counter error_attempts;  // transmissions destroyed by an injected error
  Counter babble_frames;   // frames a babbling node put on the wire
  Counter swallowed;       // transmissions of silent nodes
  Counter dropped;         // deliveries lost to kDrop / kBurstLoss
  Counter delayed;         // deliveries made late by kDelay
  Counter duplicated;      // extra deliveries from kDuplicate
  Counter corrupted;       // deliveries with flipped bits from kCorrupt
  Counter delay_overflow;  // late deliveries lost: kMaxDelayed in flight
  Counter log_failures;    // frames the log could not format (should stay 0)
};

class InprocEndpoint;

class InprocBus {
 public:
  explicit InprocBus(const InprocBusConfig& config = {});
  ~InprocBus();
  InprocBus(const InprocBus&) = delete;
  InprocBus& operator=(const InprocBus&) = delete;

  // Runs the wire up to virtual time t (>= now(); kInvalid otherwise): arbitration, transmission,
  // delivery, faults, recovery, log. Afterwards now() == t.
  Status advance_to(TimeNs t);
  Status advance_by(DurationNs d) { return advance_to(now_ + d); }
  TimeNs now() const { return now_; }
  // True while a frame (or an error) occupies the wire at now().
  bool busy() const { return flight_.active; }

  const Bitrates& rates() const { return config_.rates; }
  std::string_view name() const { return {name_.data(), name_len_}; }

  // Faults (not on the tick path). add_fault: kInvalid for a bad spec, kFull when kMaxFaults are in use.
  Expected<FaultId> add_fault(const FaultSpec& spec);
  // Ends the fault at `at` (clamped to now()). kInvalid for an unknown id.
  Status stop_fault(FaultId id, TimeNs at);
  Status remove_fault(FaultId id);
  void clear_faults();
  std::size_t fault_count() const { return fault_order_.size(); }

  // Log sink for every frame on the wire; nullptr switches the log off. Not owned.
  void set_log_sink(BusLogSink* sink) { log_ = sink; }

  const InprocBusStats& stats() const { return stats_; }
  DurationNs busy_ns() const { return busy_total_ns_; }
  // Busy time / elapsed time since time 0 (0 before any time passed).
  double load_total() const;
  // Load of the last completed window, the highest completed window, the window in progress.
  double load_last_window() const { return last_window_load_; }
  double load_peak_window() const { return peak_window_load_; }
  double load_current_window() const;
  std::uint64_t windows_completed() const { return windows_completed_; }

  std::size_t endpoint_count() const { return attached_; }
  InprocEndpoint* endpoint(std::size_t index) const { return index < kMaxEndpoints ? eps_[index] : nullptr; }

 private:
  friend class InprocEndpoint;

  struct FaultSlot {
    FaultSpec spec;
    Xoshiro256 rng;
    bool in_use = false;
    bool fired = false;  // kBusOff is one-shot
  };
  struct Flight {
    bool active = false;
    bool error = false;
    bool babble = false;
    std::uint8_t sender = 0;     // endpoint index, or kMaxEndpoints + fault slot for a phantom babbler
    std::uint8_t queue_pos = 0;  // position of the frame in the sender's queue
    CanFrame frame;
    TimeNs start = 0;
    TimeNs end = 0;
  };
  struct Delayed {
    TimeNs at = 0;
    std::uint8_t target = 0;
    bool duplicate = false;
    CanFrame frame;
  };

  static constexpr std::uint8_t kNoSender = 0xFF;

  // Endpoint side.
  Expected<std::uint8_t> attach(InprocEndpoint* ep);
  void detach(std::uint8_t index);
  void on_queued() { stalled_ = false; }

  // Wire.
  void pass_time(TimeNs to);
  void pass_idle_recovery(DurationNs idle);
  bool start_arbitration(TimeNs at);
  void complete_flight();
  void deliver(InprocEndpoint& rx, const CanFrame& frame, TimeNs at);
  void deliver_direct(InprocEndpoint& rx, const CanFrame& frame);
  void fire_delayed(TimeNs at);
  void fire_fault_edges(TimeNs at);
  void recover_due(TimeNs at);
  TimeNs next_recovery(TimeNs from) const;
  TimeNs next_fault_edge() const;
  bool anything_to_send(TimeNs at);
  bool fault_active(const FaultSlot& f, TimeNs t) const { return f.spec.start_ns <= t && t < f.spec.stop_ns; }
  bool targets(const FaultSlot& f, std::uint8_t index) const {
    return f.spec.target == kAllEndpoints || f.spec.target == index;
  }
  FaultSlot* babble_for(std::uint8_t index, TimeNs t);  // index kAllEndpoints: a phantom babbler
  bool silent(std::uint8_t index, TimeNs t) const;
  static CanFrame babble_frame(const FaultSpec& spec);
  void rebuild_fault_lists();
  void log_frame(const CanFrame& frame);

  // Fault confinement.
  void transmit_error(InprocEndpoint& ep, TimeNs at);
  void transmit_success(InprocEndpoint& ep, TimeNs at);
  void receive_error(InprocEndpoint& ep, TimeNs at);
  void receive_success(InprocEndpoint& ep, TimeNs at);
  void enter_bus_off(InprocEndpoint& ep, TimeNs at);
  void leave_bus_off(InprocEndpoint& ep, TimeNs at);
  void note_state(InprocEndpoint& ep, BusErrorState before, TimeNs at);

  InprocBusConfig config_;
  std::array<char, kMaxNameLen + 1> name_{};
  std::size_t name_len_ = 0;
  std::array<InprocEndpoint*, kMaxEndpoints> eps_{};
  std::size_t attached_ = 0;
  std::size_t bus_off_count_ = 0;

  TimeNs now_ = 0;
  TimeNs cur_ = 0;  // time the wire has been simulated to (== now_ outside advance_to)
  Flight flight_;
  bool stalled_ = false;  // nothing could be sent at the last arbitration; wait for a change

  std::array<FaultSlot, kMaxFaults> faults_{};
  StaticVector<std::uint8_t, kMaxFaults> fault_order_;  // slots in the order they were added
  StaticVector<std::uint8_t, kMaxFaults> rx_faults_;    // receive-side slots, in that order
  StaticVector<std::uint8_t, kMaxFaults> tx_faults_;    // transmit-side slots, in that order
  std::uint64_t fault_serial_ = 0;

  StaticVector<Delayed, kMaxDelayed> delayed_;
  TimeNs next_delayed_ = kForever;

  BusLogSink* log_ = nullptr;
  InprocBusStats stats_;

  DurationNs busy_total_ns_ = 0;
  DurationNs window_busy_ns_ = 0;
  TimeNs window_end_ = kForever;
  double last_window_load_ = 0.0;
  double peak_window_load_ = 0.0;
  std::uint64_t windows_completed_ = 0;
};

class InprocEndpoint final : public CanBus {
 public:
  // Attaches to `bus`. When kMaxEndpoints are attached already, the endpoint stays detached
  // (attached() false) and send() gives kUnsupported.
  explicit InprocEndpoint(InprocBus& bus, const InprocEndpointConfig& config = {});
  ~InprocEndpoint() override;
  InprocEndpoint(const InprocEndpoint&) = delete;
  InprocEndpoint& operator=(const InprocEndpoint&) = delete;

  // CanBus. send(): kInvalid for a frame that is not well formed or is an error frame, kUnsupported for FD
  // on a classic bus or when detached, kBusOff when bus-off, kFull when the queue is full (those count
  // tx_rejected), kTimeout when deadline_ns < now() (counts tx_deadline_miss). Use kNoDeadline for none.
  Status send(const CanFrame& frame, TimeNs deadline_ns) override;
  Status receive(CanFrame& out) override;
  Status set_filters(std::span<const CanFilter> filters) override;
  BusErrorCounters error_state() const override { return {state_, tec_, rec_}; }
  const CanBusCounters& counters() const override { return counters_; }
  const char* name() const override { return name_.data(); }

  bool attached() const { return bus_ != nullptr; }
  // Index on the bus (fault targets); kAllEndpoints when detached.
  std::uint8_t index() const { return index_; }
  std::size_t tx_pending() const { return tx_.size(); }
  std::size_t rx_pending() const { return rx_.size(); }
  void set_loopback(bool on) { config_.loopback = on; }
  // Leaves bus-off at once (as `ip link set canX type can restart`); kInvalid when not bus-off.
  Status restart();

 private:
  friend class InprocBus;

  struct TxEntry {
    CanFrame frame;
    TimeNs deadline = kNoDeadline;
  };

  bool bus_off() const { return state_ == BusErrorState::kBusOff; }
  void push_rx(const CanFrame& f);
  void remove_tx(std::size_t pos);

  InprocBus* bus_ = nullptr;
  std::uint8_t index_ = kAllEndpoints;
  InprocEndpointConfig config_;
  std::array<char, kMaxNameLen + 1> name_{};

  RingBuffer<TxEntry, kTxQueueDepth> tx_;
  RingBuffer<CanFrame, kRxQueueDepth> rx_;
  StaticVector<CanFilter, kMaxFilters> filters_;
  CanBusCounters counters_;

  BusErrorState state_ = BusErrorState::kErrorActive;
  std::uint32_t tec_ = 0;
  std::uint32_t rec_ = 0;
  // Bus-off recovery progress: 11-bit recessive sequences seen, as bits x 1e9 (see InprocBus).
  std::int64_t recovery_progress_ = 0;
};

}  // namespace gk::hal::inproc
