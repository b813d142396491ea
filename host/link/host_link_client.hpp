#pragma once
// The host side of the host link, as a planner PC runs it: an ISO-TP endpoint (hal/protocol/isotp.hpp)
// plus the host-link codec (hal/protocol/host_link.hpp) over any CanBus (an in-process endpoint in
// lockstep, a UDP or SocketCAN bus in real time). Written from hal/protocol only, like a real host;
// it never touches the firmware's objects or the simulator.
//
//   HostLinkClient host(bus, {.key = params.host.key});
//   host.send(hal::ResetCommand{1});         // checked now, queued
//   for (;;) { host.poll(now_ns); ... host.last_status() ... }   // every ms or faster
//
// poll(now) reads every pending frame (bounded), feeds the ISO-TP endpoint, decodes and authenticates
// complete messages (hal/protocol/host_link_auth.hpp) into the report state below, starts the next
// queued transfer when the sender is idle and sends the frames that are due (a frame the bus refuses is
// retried on the next poll).
// Authentication: commands wait in the queue until an authenticated StatusReport has announced the
// firmware's session; each is then sealed at the start of its transfer with that session and the next
// counter (continuing above the StatusReport's host_counter, so a second host process, or this one after
// a firmware reboot, carries on where the firmware is). A StatusReport of another session means the
// firmware rebooted: the client adopts it. Reports before the first StatusReport are dropped; reports
// with a bad MAC, another session or a counter not above the last one are dropped and counted.
// Heartbeat: once a session is known, a Heartbeat goes out whenever no transfer has started for
// heartbeat_period_ns (the firmware's host watchdog). set_muted(true) stops every transfer from starting
// (commands stay queued, no Heartbeats) while ISO-TP flow control still answers: a host whose application
// hung.
// `now` is the caller's monotonic clock (virtual time in lockstep); only differences matter (ISO-TP
// timeouts).
// Not real-time code (it keeps reports in std containers); not thread-safe.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "hal/api/can_bus.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "hal/protocol/host_link.hpp"
#include "hal/protocol/isotp.hpp"

namespace gk::host::link {

struct HostLinkClientConfig {
  std::uint32_t tx_id = proto::host_link::kHostToFirmwareId;  // host -> firmware
  std::uint32_t rx_id = proto::host_link::kFirmwareToHostId;  // firmware -> host
  std::size_t max_frames_per_poll = 256;
  std::size_t max_faults_kept = 256;
  std::size_t max_contacts_kept =
      1 << 20;  // ContactStream contacts kept in contacts(); later ones only counted
  proto::host_link::LinkKey key = proto::host_link::kDefaultKey;  // the cell's params host.key
  DurationNs heartbeat_period_ns = ms(100);                       // 0: no Heartbeats
};

struct HostLinkClientCounters {
  std::uint64_t statuses = 0;
  std::uint64_t telemetry = 0;
  std::uint64_t fault_reports = 0;
  std::uint64_t contact_batches = 0;
  std::uint64_t contacts = 0;  // contacts in those batches
  std::uint64_t explore_statuses = 0;
  std::uint64_t decode_rejects = 0;  // complete ISO-TP messages the codec refused (bad_mac included)
  std::uint64_t bad_mac = 0;         // of which: CRC good, MAC wrong (another key, or forged)
  std::uint64_t wrong_session = 0;   // reports of another session than the current one (dropped)
  std::uint64_t stale_counter = 0;   // reports whose counter is not above the last one (dropped)
  std::uint64_t sessions = 0;        // firmware sessions adopted (1 after the first status; more: reboots)
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t commands_sent = 0;     // transfers started
  std::uint64_t transfers_failed = 0;  // ISO-TP sender errors (no flow control, overflow...)
  std::uint64_t tx_refused = 0;        // frames the bus refused (retried)
};

class HostLinkClient {
 public:
  explicit HostLinkClient(hal::CanBus& bus, const HostLinkClientConfig& config = {});

  // Checks `command` with the codec now and queues it. False (with `error`, one line) when the codec
  // refuses it.
  bool send(const hal::HostCommand& command, std::string* error = nullptr);
  void poll(TimeNs now);
  void set_muted(bool muted) { muted_ = muted; }
  bool muted() const { return muted_; }

  // The firmware's session (0 until the first authenticated StatusReport) and the last counter used.
  std::uint32_t session() const { return session_; }
  std::uint32_t counter() const { return counter_; }
  bool has_session() const { return has_session_; }

  // True when nothing is queued or in transfer.
  bool idle() const { return pending_.empty() && !link_.sender().busy() && !have_frame_; }

  const std::optional<hal::StatusReport>& last_status() const { return status_; }
  const std::optional<hal::Telemetry>& last_telemetry() const { return telemetry_; }
  TimeNs last_status_rx_ns() const { return status_rx_ns_; }
  // Every FaultReport received, in order (at most max_faults_kept; later ones are only counted).
  const std::vector<hal::FaultReport>& faults() const { return faults_; }
  // Every streamed contact (base frame), in arrival order (at most max_contacts_kept).
  const std::vector<hal::Contact>& contacts() const { return contacts_; }
  // The latest ExploreStatus (hand explorer state).
  const std::optional<hal::ExploreStatus>& last_explore_status() const { return explore_status_; }
  const HostLinkClientCounters& counters() const { return counters_; }

 private:
  void on_message(const proto::host_link::Message& m, const proto::host_link::Header& h, TimeNs now);
  bool start_transfer(TimeNs now);

  hal::CanBus& bus_;
  HostLinkClientConfig config_;
  proto::isotp::Endpoint link_;
  std::uint16_t sequence_ = 0;
  std::deque<proto::host_link::Message> pending_;
  std::vector<std::uint8_t> tx_bytes_;  // the message in transfer
  bool muted_ = false;
  bool has_session_ = false;
  std::uint32_t session_ = 0;
  std::uint32_t counter_ = 0;         // last counter sealed into a command
  std::uint32_t report_counter_ = 0;  // last firmware counter accepted in this session
  TimeNs last_start_ns_ = 0;          // when the last transfer started
  hal::CanFrame frame_{};
  bool have_frame_ = false;
  std::optional<hal::StatusReport> status_;
  std::optional<hal::Telemetry> telemetry_;
  TimeNs status_rx_ns_ = 0;
  std::vector<hal::FaultReport> faults_;
  std::vector<hal::Contact> contacts_;
  std::optional<hal::ExploreStatus> explore_status_;
  HostLinkClientCounters counters_;
};

}  // namespace gk::host::link
