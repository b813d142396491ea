// Allegro v4 + fingertip tactile conformance of the emulated hand (sim/devices/allegro_hand), bus hand.
#include <gtest/gtest.h>

#include <cmath>

#include "hal/protocol/allegro.hpp"
#include "hal/protocol/tactile.hpp"
#include "sim/plant/objects.hpp"
#include "tests/unit/sim/devices/sim_master.hpp"

namespace gk::sim::test {
namespace {

namespace al = proto::allegro;
namespace tc = proto::tactile;

bool is_position(const hal::CanFrame& f, std::uint8_t finger) {
  return !f.rtr && f.id == al::can_id(static_cast<std::uint8_t>(al::cmd::kFingerPose1 + finger), 0);
}

std::optional<al::HandInfo> info(Master& m) {
  m.send(al::encode_info_request());
  const auto r = m.wait_for(id_is(al::can_id(al::cmd::kHandInfo, 0)), 5);
  if (!r) return std::nullopt;
  const auto i = al::decode_info(*r);
  if (!i) return std::nullopt;
  return *i;
}

void send_torques(Master& m, double tau) {
  for (std::uint8_t f = 0; f < 4; ++f) {
    al::FingerTorques t;
    t.finger = f;
    t.torque.fill(tau);
    m.send(al::encode_torques(t));
  }
}

TEST(SimAllegroHand, BroadcastsPositionsAndTactileAtTheSetPeriod) {
  Simulator sim(base_scenario(ToolKind::kHand));
  Master m(sim, "hand");
  m.step(5);
  EXPECT_EQ(m.count([](const hal::CanFrame& f) { return is_position(f, 0); }), 0u)
      << "silent until SET_PERIOD";
  m.send(al::encode_set_period({3, 0, 0, 0, false}));
  m.step(1);
  const std::size_t from = m.mark();
  m.step(1000);
  for (std::uint8_t f = 0; f < 4; ++f) {
    const std::size_t n = m.count([f](const hal::CanFrame& fr) { return is_position(fr, f); }, from);
    EXPECT_GE(n, 332u) << "finger " << int(f);
    EXPECT_LE(n, 335u) << "finger " << int(f);
    const std::size_t tactile = m.count(id_is(tc::can_id(f)), from);
    EXPECT_NEAR(static_cast<double>(tactile), static_cast<double>(n), 1.0)
        << "one tactile frame per tip and period";
  }
  // The positions are the plant's joint angles at the encoder resolution.
  const auto last = m.matching([](const hal::CanFrame& fr) { return is_position(fr, 3); }, from).back();
  const auto p = al::decode_positions(last);
  ASSERT_TRUE(p.has_value());
  for (int j = 0; j < 4; ++j)
    EXPECT_NEAR(p->rad[static_cast<std::size_t>(j)], sim.plant().hand_joint_position(12 + j), 0.002);
  // Tactile sequence numbers count up per fingertip.
  const auto tips = m.matching(id_is(tc::can_id(1)), from);
  ASSERT_GE(tips.size(), 2u);
  EXPECT_EQ(static_cast<std::uint8_t>(tc::decode(tips[1])->sequence - tc::decode(tips[0])->sequence), 1);
  // SET_PERIOD 0 stops the broadcast.
  m.send(al::encode_set_period({0, 0, 0, 0, false}));
  m.step(2);
  const std::size_t stop = m.mark();
  m.step(50);
  EXPECT_EQ(m.count([](const hal::CanFrame& f) { return is_position(f, 0); }, stop), 0u);
}

TEST(SimAllegroHand, InfoSerialRtrAndServoOnOff) {
  Simulator sim(base_scenario(ToolKind::kHand));
  Master m(sim, "hand");
  m.step(2);
  auto i = info(m);
  ASSERT_TRUE(i.has_value());
  EXPECT_EQ(i->hw_version, 0x0402);
  EXPECT_EQ(al::torque_scale_for(i->hw_version), 1200.0);
  EXPECT_FALSE(i->servo_on());
  m.send(al::encode_serial_request());
  const auto serial = m.wait_for(id_is(al::can_id(al::cmd::kSerial, 0)), 5);
  ASSERT_TRUE(serial.has_value());
  EXPECT_EQ(al::decode_serial(*serial)->at(0), 'S');
  m.send(al::encode_position_request(2));
  EXPECT_TRUE(m.wait_for([](const hal::CanFrame& f) { return is_position(f, 2); }, 5).has_value());

  // Torques while the servo is off do nothing.
  send_torques(m, 0.3);
  m.step(3);
  EXPECT_EQ(sim.plant().hand_joint_torque(5), 0.0);
  m.send(al::encode_system_on());
  m.step(2);
  send_torques(m, 0.3);
  m.step(2);
  EXPECT_TRUE(info(m)->servo_on());
  EXPECT_NEAR(sim.hand()->commanded_torque(5), 0.3, 1e-3);
  EXPECT_NEAR(sim.plant().hand_joint_torque(5), 0.3, 1e-3);
  send_torques(m, 2.0);  // PWM 1200 clamp = 1.0 nominal; the plant limits to its 0.7 N*m
  m.step(2);
  EXPECT_NEAR(sim.hand()->commanded_torque(5), 1.0, 1e-3);
  EXPECT_NEAR(std::fabs(sim.plant().hand_joint_torque(5)), sim.plant().config().hand.torque_limit_n_m, 1e-3);
  m.send(al::encode_system_off());
  m.step(2);
  EXPECT_FALSE(info(m)->servo_on());
  EXPECT_EQ(sim.plant().hand_joint_torque(5), 0.0);
}

TEST(SimAllegroHand, FlagsCommunicationTimeoutWhenTorquesStop) {
  Simulator sim(base_scenario(ToolKind::kHand));
  Master m(sim, "hand");
  m.step(2);
  m.send(al::encode_set_period({3, 0, 0, 0, false}));
  m.send(al::encode_system_on());
  // Torques every 3 ms for 0.3 s: no timeout.
  for (int k = 0; k < 100; ++k) {
    send_torques(m, 0.05);
    m.step(3);
  }
  EXPECT_FALSE(info(m)->communication_timeout());
  EXPECT_NEAR(sim.plant().hand_joint_torque(0), 0.05, 1e-3);
  // Torques stop: after more than 10 periods (30 ms) the bit is set and the torques are zero.
  m.step(20);
  EXPECT_FALSE(sim.hand()->communication_timeout());
  m.step(20);
  const auto i = info(m);
  ASSERT_TRUE(i.has_value());
  EXPECT_TRUE(i->communication_timeout());
  EXPECT_TRUE(i->servo_on());
  EXPECT_EQ(sim.plant().hand_joint_torque(0), 0.0);
  // They come back: the bit clears and the torques apply again.
  send_torques(m, 0.05);
  m.step(2);
  EXPECT_FALSE(info(m)->communication_timeout());
  EXPECT_NEAR(sim.plant().hand_joint_torque(0), 0.05, 1e-3);
}

TEST(SimAllegroHand, TactilePadReportsContactLocationAndForce) {
  Scenario s = base_scenario(ToolKind::kHand);
  Eigen::Isometry3d tip;
  {
    Simulator probe(s);
    tip = probe.plant().fingertip_pose(0);
  }
  // A fixed ball pressed 1 mm into the index fingertip's pad centre (the tip's +x side).
  const double r_ball = 0.02, r_tip = s.plant.hand.fingertip_radius_m;
  const Eigen::Vector3d centre = tip.translation() + tip.linear().col(0) * (r_tip + r_ball - 0.001);
  ObjectConfig ball;
  ball.name = "ball";
  ShapeConfig sphere;
  sphere.kind = ShapeKind::kSphere;
  sphere.size = Eigen::Vector3d::Constant(r_ball);
  ball.parts.push_back(sphere);
  ball.mass_kg = 0.05;
  ball.fixed = true;
  ball.pose = Eigen::Isometry3d::Identity();
  ball.pose.translation() = centre;
  s.plant.objects.push_back(ball);
  Simulator sim(s);
  Master m(sim, "hand");
  m.step(1);
  m.send(al::encode_set_period({3, 0, 0, 0, false}));
  const auto f = m.wait_for(id_is(tc::can_id(0)), 5);
  ASSERT_TRUE(f.has_value());
  const auto t = tc::decode(*f);
  ASSERT_TRUE(t.has_value());
  EXPECT_TRUE(t->contact);
  EXPECT_GT(t->normal_force_n, 0.01);
  EXPECT_NEAR(t->u_m, 0.0, 0.002);
  EXPECT_NEAR(t->v_m, 0.0, 0.002);
  const auto other = m.matching(id_is(tc::can_id(2)));
  ASSERT_FALSE(other.empty());
  EXPECT_FALSE(tc::decode(other.back())->contact);
  EXPECT_EQ(tc::decode(other.back())->normal_force_n, 0.0);
}

TEST(SimAllegroHand, ForeignDeviceIdsAndMalformedFramesAreIgnored) {
  Simulator sim(base_scenario(ToolKind::kHand));
  Master m(sim, "hand");
  m.step(2);
  m.send(al::encode_system_on(1));  // device 1: not us
  m.step(2);
  EXPECT_FALSE(sim.hand()->servo_on());
  hal::CanFrame bad = al::encode_set_period({3, 0, 0, 0, false});
  bad.len = 3;
  m.send(bad);
  m.step(10);
  EXPECT_EQ(sim.hand()->period().position_ms, 0);
  EXPECT_EQ(sim.hand()->counters().rx_malformed, 1u);
  EXPECT_GE(sim.hand()->counters().rx_ignored, 1u);
}

}  // namespace
}  // namespace gk::sim::test
