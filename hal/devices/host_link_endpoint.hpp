#pragma once
// Firmware side of the host link: ISO-TP (hal/protocol/isotp.hpp) on the host bus, messages coded by
// hal/protocol/host_link.hpp. Listens on rx_id (host -> firmware, default 0x7E0), sends on tx_id
// (firmware -> host, default 0x7E8); the host bus carries nothing else.
//
// Receive: every complete ISO-TP message is decoded and authenticated under the link key; then its
// freshness is checked (session == this boot's, counter > the last accepted: ReplayGuard). A fresh host
// command goes into a fixed queue (kRxQueue) for receive(); a Heartbeat only refreshes
// health().last_rx_ns (as every fresh command does). Anything else is counted by reason (codec rejects
// incl. bad MAC, wrong session, stale counter, a firmware->host type arriving, queue overflow) and never
// acted on, and it does not feed the host watchdog. ISO-TP protocol errors are counted by the protocol
// layer (receiver counters).
// Send: reports are authenticated the same way (this boot's session, the firmware's own counter).
// send() validates and encodes at once (kInvalid on a bad report) into a fixed queue (kTxQueue,
// kFull when full: the report is dropped and counted); step() starts the next ISO-TP transfer when the
// sender is idle and emits up to max_frames_per_step frames per call, holding a frame the bus refused
// for the next step. A transfer that fails (no flow control within N_Bs, overflow) is counted.
// step() runs every base tick so flow control answers promptly.
// Real-time: configure() is configure-time; everything else is allocation-free and bounded.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/api/can_bus.hpp"
#include "hal/api/devices/host_link.hpp"
#include "hal/base/counters.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/devices/device_link.hpp"
#include "hal/devices/frame_dispatcher.hpp"
#include "hal/protocol/host_link.hpp"
#include "hal/protocol/isotp.hpp"

namespace gk::hal {

struct HostLinkEndpointConfig {
  std::uint32_t rx_id = proto::host_link::kHostToFirmwareId;
  std::uint32_t tx_id = proto::host_link::kFirmwareToHostId;
  DurationNs n_bs_ns = ms(1000);
  DurationNs n_cr_ns = ms(1000);
  std::uint8_t max_frames_per_step = 32;
  proto::host_link::LinkKey key = proto::host_link::kDefaultKey;  // params host.key
  std::uint32_t session = 0;  // this boot's session (params host.boot_nonce); differs per boot
};

struct HostLinkCounters {
  Counter rx_messages;                                             // decoded and queued
  std::array<Counter, proto::host_link::kRejectCount> rejected{};  // by codec reason
  Counter wrong_direction;                                         // a firmware -> host message received
  Counter rx_overflow;                                             // receive queue full: command dropped
  Counter tx_messages;                                             // transfers completed
  Counter tx_overflow;                                             // send queue full: report dropped
  Counter tx_invalid;                                              // report refused by the encoder
  Counter tx_failed;      // ISO-TP transfer aborted (N_Bs timeout, overflow, wait limit)
  Counter sequence_gaps;  // host sequence numbers skipped
  Counter wrong_session;  // authenticated under another session: refused
  Counter stale_counter;  // counter <= last accepted: refused
  Counter heartbeats;     // fresh Heartbeats
};

class HostLinkEndpoint final : public HostLink, public FrameSink {
 public:
  static constexpr std::size_t kRxQueue = 8;
  static constexpr std::size_t kTxQueue = 8;

  HostLinkEndpoint() : isotp_(proto::isotp::Config{}) {}
  Status configure(const HostLinkEndpointConfig& config, CanBus& bus);
  Status add_routes(FrameDispatcher& dispatcher) { return dispatcher.add_route(config_.rx_id, 0x7FF, *this); }

  void step(TimeNs now_ns);
  void on_frame(const CanFrame& frame, TimeNs now_ns) override;

  bool receive(HostCommand& out) override;
  Status send(const FirmwareReport& report) override;
  const DeviceHealth& health() const override { return health_; }
  HostLinkAuth auth() const override;

  const HostLinkCounters& counters() const { return counters_; }
  proto::host_link::Reject last_reject() const { return last_reject_; }
  const proto::isotp::Endpoint& transport() const { return isotp_; }
  std::size_t tx_queued() const { return tx_.size(); }

 private:
  struct Encoded {
    std::array<std::uint8_t, proto::host_link::kMaxMessageBytes> bytes{};
    std::uint16_t len = 0;
  };
  void on_message(const std::uint8_t* data, std::size_t len, TimeNs now);

  HostLinkEndpointConfig config_;
  CanBus* bus_ = nullptr;
  proto::isotp::Endpoint isotp_;
  RingBuffer<HostCommand, kRxQueue> rx_;
  RingBuffer<Encoded, kTxQueue> tx_;
  bool transfer_active_ = false;
  bool have_pending_frame_ = false;
  CanFrame pending_frame_;
  std::uint16_t tx_sequence_ = 0;
  std::uint32_t tx_counter_ = 0;
  proto::host_link::ReplayGuard guard_;
  std::uint16_t rx_sequence_ = 0;
  bool have_rx_sequence_ = false;
  proto::host_link::Reject last_reject_ = proto::host_link::Reject::kNone;
  HostLinkCounters counters_;
  DeviceHealth health_;
};

}  // namespace gk::hal
