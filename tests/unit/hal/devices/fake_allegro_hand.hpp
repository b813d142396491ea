#pragma once
// A tiny Allegro v4 hand with fingertip pads for tests, written from hal/protocol/allegro.hpp and
// tactile.hpp (not from sim/devices): SYSTEM_ON/OFF, SET_PERIOD, INFO replies with status bits, periodic
// position and tactile frames, torque frames recorded.

#include <array>
#include <vector>

#include "bus_fixture.hpp"
#include "hal/protocol/allegro.hpp"
#include "hal/protocol/tactile.hpp"

namespace gk::test {

namespace al = proto::allegro;
namespace tc = proto::tactile;
using hal::CanFrame;

class FakeHand final : public FakeDevice {
 public:
  explicit FakeHand(BusFixture& fx) : fx_(fx) {}

  bool answer_info = true;
  std::uint16_t hw_version = 0x0402;
  int skip_finger = -1;  // never send this finger's position frame
  bool send_tactile = true;
  bool silent = false;
  tc::Tip tip[4];

  bool servo = false;
  std::uint16_t period_ms = 0;
  std::vector<std::array<std::int16_t, 4>> torques[4];
  bool record = true;  // keep every frame in `torques` / `order` (off: no allocation per frame)
  std::array<std::int16_t, 4> last_torque[4]{};
  std::uint32_t torque_frames = 0;
  std::vector<std::pair<std::uint32_t, bool>> order;  // (id, rtr) of every frame received
  int position_cycles = 0;
  TimeNs last_torque_ns = -1;
  double joint0 = 0.0;

  void on_frame(const CanFrame& f, TimeNs now) override {
    if (record) order.push_back({f.id, f.rtr});
    switch (al::classify(f)) {
      case al::Kind::kSystemOn:
        servo = true;
        break;
      case al::Kind::kSystemOff:
        servo = false;
        break;
      case al::Kind::kSetPeriod:
        period_ms = al::decode_set_period(f)->position_ms;
        break;
      case al::Kind::kHandInfoRequest:
        if (answer_info) {
          al::HandInfo info;
          info.hw_version = hw_version;
          info.fw_version = 0x0406;
          info.temperature_c = 40;
          info.status = static_cast<std::uint8_t>(
              (servo ? al::status_bit::kServoOn : 0) |
              (now - last_torque_ns > ms(50) ? al::status_bit::kCommunicationTimeout : 0));
          fx_.device_send(al::encode_info(info));
        }
        break;
      case al::Kind::kSetTorque: {
        const auto pwm = al::decode_torque_pwm(f);
        const int finger = al::split_id(f.id).command - al::cmd::kSetTorque1;
        last_torque[finger] = pwm.value();
        ++torque_frames;
        if (record) torques[finger].push_back(pwm.value());
        last_torque_ns = now;
        break;
      }
      default:
        break;
    }
  }

  void tick(TimeNs now) override {
    if (silent || period_ms == 0 || now < next_) return;
    next_ = now + ms(period_ms);
    ++position_cycles;
    joint0 += 0.003;  // 1 rad/s at 3 ms
    for (std::uint8_t finger = 0; finger < 4; ++finger) {
      if (finger == skip_finger) continue;
      al::FingerPositions p;
      p.finger = finger;
      p.rad = {finger == 0 ? joint0 : 0.1 * finger, 0.2, 0.3, 0.4};
      fx_.device_send(al::encode_positions(p).value());
      if (send_tactile) {
        tip[finger].finger = finger;
        fx_.device_send(tc::encode(tip[finger]).value());
      }
    }
  }

 private:
  BusFixture& fx_;
  TimeNs next_ = 0;
};

}  // namespace gk::test
