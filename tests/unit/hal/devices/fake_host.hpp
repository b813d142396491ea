#pragma once
// The host side of the host link for tests, written from hal/protocol (ISO-TP endpoint + host-link
// codec): sends encoded messages authenticated under `key` with `session` and the next counter, decodes
// (and authenticates) what the firmware sends. With `keep` false it only counts and
// keeps the last report (no allocation per message).

#include <array>
#include <cstdint>
#include <variant>
#include <vector>

#include "bus_fixture.hpp"
#include "hal/protocol/host_link.hpp"
#include "hal/protocol/isotp.hpp"

namespace gk::test {

namespace hl = proto::host_link;
namespace tp = proto::isotp;
using hal::CanFrame;

class FakeHost final : public FakeDevice {
 public:
  explicit FakeHost(BusFixture& fx) : fx_(fx), link_(config()) {}
  static tp::Config config() {
    tp::Config c;
    c.tx_id = hl::kHostToFirmwareId;
    c.rx_id = hl::kFirmwareToHostId;
    return c;
  }
  bool listening = true;
  hl::LinkKey key = hl::kDefaultKey;
  std::uint32_t session = 0;        // the endpoint's default session
  std::uint32_t counter = 0;        // last counter used
  std::uint32_t bad_mac = 0;        // firmware messages that failed authentication
  DurationNs heartbeat_period = 0;  // > 0: a Heartbeat whenever nothing is queued and nothing was sent for
                                    // this long (as a real host does; allocation-free)
  std::uint32_t heartbeats = 0;     // Heartbeats sent
  bool keep = true;                 // keep every decoded message in `received`
  std::vector<hl::Message> received;
  hl::Message last;  // the last decoded message
  std::uint32_t decoded = 0;
  std::uint32_t statuses = 0, telemetry = 0, faults = 0, contact_batches = 0;
  hal::StatusReport last_status{};
  hal::FaultReport last_fault{};

  // Encodes with an explicit sequence and the next counter and queues the bytes; `corrupt` flips a
  // payload bit (the CRC then fails); the message is not sent before `not_before`.
  void send(const hl::Message& m, bool corrupt = false, TimeNs not_before = 0) {
    std::uint8_t buf[hl::kMaxMessageBytes];
    const hl::EncodeResult e = hl::encode(m, seq_++, {session, ++counter}, key, buf);
    ASSERT_TRUE(e.ok());
    if (corrupt) buf[hl::kHeaderBytes] ^= 0x01;
    send_bytes(std::vector<std::uint8_t>(buf, buf + e.bytes), not_before);
  }
  // Queues raw message bytes (a recorded, replayed or forged message).
  void send_bytes(const std::vector<std::uint8_t>& bytes, TimeNs not_before = 0) {
    pending_.push_back(bytes);
    not_before_.push_back(not_before);
  }
  void skip_sequence() { ++seq_; }

  void on_frame(const CanFrame& f, TimeNs now) override {
    if (!listening || f.id != hl::kFirmwareToHostId) return;
    if (link_.on_frame(f, now) == tp::RxEvent::kComplete) {
      hl::Message m;
      const auto d =
          hl::decode(std::span<const std::uint8_t>(link_.receiver().data(), link_.receiver().size()), key, m);
      if (d.reject == hl::Reject::kBadMac) ++bad_mac;
      if (d.ok()) {
        ++decoded;
        last = m;
        if (const auto* st = std::get_if<hal::StatusReport>(&m)) {
          ++statuses;
          last_status = *st;
        }
        if (std::holds_alternative<hal::Telemetry>(m)) ++telemetry;
        if (const auto* fr = std::get_if<hal::FaultReport>(&m)) {
          ++faults;
          last_fault = *fr;
        }
        if (std::holds_alternative<hal::ContactStream>(m)) ++contact_batches;
        if (keep) received.push_back(m);
      }
    }
  }
  void tick(TimeNs now) override {
    if (!link_.sender().busy() && !pending_.empty() && now >= not_before_.front()) {
      link_.send(pending_.front().data(), pending_.front().size());
      pending_.erase(pending_.begin());
      not_before_.erase(not_before_.begin());
      last_send_ = now;
    } else if (!link_.sender().busy() && pending_.empty() && heartbeat_period > 0 &&
               (heartbeats == 0 || now - last_send_ >= heartbeat_period)) {
      const hl::EncodeResult e = hl::encode(hal::Heartbeat{}, seq_++, {session, ++counter}, key, heartbeat_);
      if (e.ok() && link_.send(heartbeat_.data(), e.bytes) == Status::kOk) ++heartbeats;
      last_send_ = now;
    }
    for (int i = 0; i < 64; ++i) {
      if (!have_frame_ && !link_.poll(now, frame_)) break;
      have_frame_ = true;
      if (!listening && frame_.id != hl::kHostToFirmwareId) {
        have_frame_ = false;  // a deaf host sends no flow control
        continue;
      }
      if (fx_.device_send(frame_) != Status::kOk) break;  // bus queue full: retry next tick
      have_frame_ = false;
    }
  }

 private:
  BusFixture& fx_;
  tp::Endpoint link_;
  std::uint16_t seq_ = 0;
  TimeNs last_send_ = 0;
  std::array<std::uint8_t, hl::kMaxMessageBytes> heartbeat_{};
  std::vector<std::vector<std::uint8_t>> pending_;
  std::vector<TimeNs> not_before_;
  CanFrame frame_;
  bool have_frame_ = false;
};

}  // namespace gk::test
