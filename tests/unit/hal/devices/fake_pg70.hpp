#pragma once
// A tiny PG70-class SMP module for tests, written from hal/protocol/smp.hpp (not from sim/devices):
// periodic GET_STATE, REFERENCE, MOVE_POS (time reply, POS_REACHED), MOVE_GRIP (blocks at an object,
// MOVE_BLOCKED), STOP, ACK with the "error acknowledged" impulse, error injection. Jaws move at `speed`.

#include <cmath>
#include <vector>

#include "bus_fixture.hpp"
#include "hal/protocol/smp.hpp"

namespace gk::test {

namespace smp = proto::smp;
using hal::CanFrame;

class FakePg70 final : public FakeDevice {
 public:
  FakePg70(BusFixture& fx, std::uint8_t id) : fx_(fx), id_(id) {}

  double object_width = -1.0;  // jaws block here when gripping (< 0: no object)
  double speed = 0.05;         // m/s
  int drop_requests = 0;
  bool ack_motion = true;
  bool referenced = false;
  double position = 0.03;
  std::vector<smp::Request> requests;
  double grip_current = 0.0;

  void forget_subscription() { period_ = 0.0; }
  void raise_error(std::uint8_t code) {
    error_ = code;
    fx_.device_send(smp::error_impulse(id_, code).value());
  }

  void on_frame(const CanFrame& f, TimeNs now) override {
    const auto r = smp::decode_request(f);
    if (!r || r->module != id_) return;
    requests.push_back(r.value());
    if (drop_requests > 0) {
      --drop_requests;
      return;
    }
    switch (r->command) {
      case smp::cmd::kGetState:
        period_ = r->value;
        next_state_ = now;
        break;
      case smp::cmd::kReference:
        if (ack_motion) reply(smp::ok(id_, r->command));
        goal_ = 0.0;
        mode_ = Mode::kReference;
        break;
      case smp::cmd::kMovePos:
        if (!referenced) {
          reply(smp::failed(id_, r->command, smp::error::kInitialize));
          break;
        }
        if (ack_motion) reply(smp::move_time(id_, std::fabs(r->value - position) / speed));
        goal_ = r->value;
        mode_ = Mode::kPos;
        break;
      case smp::cmd::kMoveGrip:
        if (ack_motion) reply(smp::ok(id_, r->command));
        grip_current = r->value;
        goal_ = 0.0;
        mode_ = Mode::kGrip;
        break;
      case smp::cmd::kStop:
        reply(smp::ok(id_, r->command));
        mode_ = Mode::kIdle;
        break;
      case smp::cmd::kAck:
        reply(smp::ok(id_, r->command));
        error_ = 0;
        reply(smp::encode_reply(id_, {0, smp::ReplyKind::kErrorAcknowledged, smp::cmd::kErrorAcknowledged}));
        break;
      default:
        break;
    }
  }

  void tick(TimeNs now) override {
    const double step = speed * 1e-3;
    if (mode_ != Mode::kIdle && error_ == 0) {
      const double limit = mode_ == Mode::kGrip && object_width >= 0.0 ? object_width : goal_;
      if (std::fabs(position - limit) <= step) {
        position = limit;
        if (mode_ == Mode::kReference) {
          referenced = true;
          reply(smp::pos_reached(id_, position));
        } else if (mode_ == Mode::kPos) {
          reply(smp::pos_reached(id_, position));
        } else {
          reply(smp::move_blocked(id_, position));
        }
        mode_ = Mode::kIdle;
      } else {
        position += position < limit ? step : -step;
      }
    }
    if (period_ > 0.0 && now >= next_state_) {
      const std::uint8_t bits = static_cast<std::uint8_t>(
          (referenced ? smp::state_bit::kReferenced : 0) |
          (mode_ != Mode::kIdle ? smp::state_bit::kMoving : 0) | (error_ ? smp::state_bit::kError : 0));
      reply(smp::state(id_, position, bits, error_));
      next_state_ = now + from_seconds(period_);
    }
  }

 private:
  enum class Mode { kIdle, kReference, kPos, kGrip };
  void reply(const Expected<CanFrame>& f) { fx_.device_send(f.value()); }
  BusFixture& fx_;
  std::uint8_t id_;
  double period_ = 0.0;
  TimeNs next_state_ = 0;
  double goal_ = 0.0;
  Mode mode_ = Mode::kIdle;
  std::uint8_t error_ = 0;
};

}  // namespace gk::test
