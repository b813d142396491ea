// SMP conformance of the emulated PG70-class gripper (sim/devices/smp_gripper), module 12 on bus tool.
#include <gtest/gtest.h>

#include <cmath>

#include "hal/protocol/smp.hpp"
#include "sim/plant/objects.hpp"
#include "tests/unit/sim/devices/sim_master.hpp"

namespace gk::sim::test {
namespace {

namespace smp = proto::smp;
constexpr std::uint8_t kModule = 12;

class GripperMaster : public Master {
 public:
  using Master::Master;
  // Sends a request; the next reply (0x70C) to it, or nullopt after `max_ticks`.
  std::optional<smp::Reply> request(const Expected<hal::CanFrame>& f, int max_ticks = 20) {
    request_mark_ = mark();
    send(f);
    const std::uint8_t command = f->data[1];
    const auto r = wait_for(
        [command](const hal::CanFrame& fr) {
          const auto rep = smp::decode_reply(fr);
          return fr.id == smp::from_module_id(kModule) && rep && rep->command == command;
        },
        max_ticks);
    if (!r) return std::nullopt;
    return *smp::decode_reply(*r);
  }
  // Waits for an impulse (MOVE_BLOCKED / POS_REACHED / error) of the given kind, sent since the last
  // request (it may have come with the request's reply).
  std::optional<smp::Reply> impulse(smp::ReplyKind kind, int max_ticks) {
    const auto match = [kind](const hal::CanFrame& fr) {
      const auto rep = smp::decode_reply(fr);
      return rep && rep->module == kModule && rep->kind == kind;
    };
    const auto seen = matching(match, request_mark_);
    if (!seen.empty()) {
      request_mark_ = mark();
      return *smp::decode_reply(seen.front());
    }
    const auto r = wait_for(match, max_ticks);
    request_mark_ = mark();
    if (!r) return std::nullopt;
    return *smp::decode_reply(*r);
  }

 private:
  std::size_t request_mark_ = 0;
};

// A box `width` wide between the jaws, held in place at the TCP (the gripper points down).
Scenario box_between_jaws(double width) {
  Scenario s = base_scenario(ToolKind::kGripper);
  Simulator probe(s);  // only to read the TCP pose of the initial configuration
  const Eigen::Isometry3d tcp = probe.plant().tcp_pose();
  const double height = 0.04;
  Eigen::Isometry3d pose = tcp * Eigen::Translation3d(0, 0, -height / 2);
  // Box extents in the tool frame: x along the pads, y along the jaw axis, z along the fingers.
  ObjectConfig box = make_box_object("box", Eigen::Vector3d(0.03, width, height), 0.1, pose);
  box.fixed = true;
  s.plant.objects.push_back(box);
  return s;
}

TEST(SimSmpGripper, MotionBeforeReferenceIsRefused) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  GripperMaster m(sim, "tool");
  m.step(2);
  for (const auto& req : {smp::move_pos(kModule, 0.03), smp::move_grip(kModule, 1.0),
                          smp::move_vel(kModule, -0.01), smp::move_cur(kModule, 1.0)}) {
    const auto r = m.request(req);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->kind, smp::ReplyKind::kFailed);
    EXPECT_EQ(r->error, smp::error::kInitialize);
  }
  const auto st = m.request(smp::get_state(kModule, 0.0));
  ASSERT_TRUE(st.has_value());
  ASSERT_EQ(st->kind, smp::ReplyKind::kState);
  EXPECT_FALSE(st->state & smp::state_bit::kReferenced);
  EXPECT_NEAR(st->value, 0.069, 0.001);
  EXPECT_NEAR(sim.plant().gripper_opening_m(), 0.069, 0.001) << "nothing moved";
}

TEST(SimSmpGripper, ReferencesThenGripsA50mmBoxAndReportsBlocked) {
  Simulator sim(box_between_jaws(0.050));
  GripperMaster m(sim, "tool");
  m.step(2);
  auto r = m.request(smp::reference(kModule));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->kind, smp::ReplyKind::kOk);
  const auto ref = m.impulse(smp::ReplyKind::kPosReached, 2000);
  ASSERT_TRUE(ref.has_value());
  EXPECT_NEAR(ref->value, 0.069, 0.001);
  EXPECT_TRUE(sim.gripper()->referenced());

  r = m.request(smp::move_grip(kModule, 1.0));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->kind, smp::ReplyKind::kOk);
  const auto blocked = m.impulse(smp::ReplyKind::kMoveBlocked, 2000);
  ASSERT_TRUE(blocked.has_value());
  EXPECT_NEAR(blocked->value, 0.050, 0.001);
  // It keeps squeezing: the jaws stay on the box with the grip force of 1 A.
  m.step(200);
  EXPECT_NEAR(sim.plant().gripper_opening_m(), 0.050, 0.001);
  EXPECT_NEAR(sim.plant().gripper_force_n(), sim.plant().config().gripper.force_constant_n_per_a * 1.0, 2.0);
  const auto st = m.request(smp::get_state(kModule, 0.0));
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->state & smp::state_bit::kReferenced);
  EXPECT_FALSE(st->state & smp::state_bit::kMoving);
  EXPECT_TRUE(st->state & smp::state_bit::kMoveEnd);
  EXPECT_EQ(st->error, 0);
  EXPECT_NEAR(st->value, 0.050, 0.001);
}

TEST(SimSmpGripper, GripOnNothingRunsToTheEndStop) {
  Scenario s = base_scenario(ToolKind::kGripper);
  s.gripper.start_referenced = true;
  Simulator sim(s);
  GripperMaster m(sim, "tool");
  m.step(2);
  ASSERT_EQ(m.request(smp::move_grip(kModule, 1.5))->kind, smp::ReplyKind::kOk);
  const auto end = m.impulse(smp::ReplyKind::kMoveBlocked, 3000);
  ASSERT_TRUE(end.has_value());
  EXPECT_LT(end->value, 0.0015) << "blocked at the end stop: nothing gripped";
  EXPECT_GT(gk::to_seconds(sim.now()), 0.069 / 0.05) << "ran the whole stroke at the grip speed first";
}

TEST(SimSmpGripper, MovePosRepliesTimeAndReachesTarget) {
  Scenario s = base_scenario(ToolKind::kGripper);
  s.gripper.start_referenced = true;
  Simulator sim(s);
  GripperMaster m(sim, "tool");
  m.step(2);
  const auto r = m.request(smp::move_pos(kModule, 0.030));
  ASSERT_TRUE(r.has_value());
  ASSERT_EQ(r->kind, smp::ReplyKind::kMoveTime);
  // 39 mm at 82 mm/s with 320 mm/s^2 ramps.
  EXPECT_NEAR(r->value, 0.039 / 0.082 + 0.082 / 0.32, 0.01);
  const auto reached = m.impulse(smp::ReplyKind::kPosReached, 2000);
  ASSERT_TRUE(reached.has_value());
  EXPECT_NEAR(reached->value, 0.030, 0.0005);
  EXPECT_LT(gk::to_seconds(sim.now()), 0.1 + r->value * 1.5);
  // Soft limits.
  EXPECT_EQ(m.request(smp::move_pos(kModule, 0.2))->error, smp::error::kSoftHigh);
  EXPECT_EQ(m.request(smp::move_pos(kModule, -0.01))->error, smp::error::kSoftLow);
  EXPECT_EQ(m.request(smp::move_vel(kModule, 0.5))->error, smp::error::kTooFast);
  // MOVE_VEL opens until the end stop blocks it; STOP holds.
  ASSERT_EQ(m.request(smp::move_vel(kModule, 0.04))->kind, smp::ReplyKind::kOk);
  const auto blocked = m.impulse(smp::ReplyKind::kMoveBlocked, 3000);
  ASSERT_TRUE(blocked.has_value());
  EXPECT_NEAR(blocked->value, 0.069, 0.0015);
  ASSERT_EQ(m.request(smp::move_vel(kModule, -0.02))->kind, smp::ReplyKind::kOk);
  m.step(300);
  ASSERT_EQ(m.request(smp::stop(kModule))->kind, smp::ReplyKind::kOk);
  m.step(5);
  const double stopped = sim.plant().gripper_opening_m();
  m.step(300);
  EXPECT_NEAR(sim.plant().gripper_opening_m(), stopped, 0.0005);
  EXPECT_LT(stopped, 0.066);
}

TEST(SimSmpGripper, ErrorImpulseRefusalAndAck) {
  Scenario s = base_scenario(ToolKind::kGripper);
  s.gripper.start_referenced = true;
  Simulator sim(s);
  GripperMaster m(sim, "tool");
  m.step(2);
  const std::size_t from = m.mark();
  ASSERT_EQ(m.request(smp::encode_request(kModule, {0, smp::cmd::kEmergencyStop}))->kind,
            smp::ReplyKind::kOk);
  m.step(2);
  const auto errors = m.matching(id_is(smp::error_id(kModule)), from);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(smp::decode_reply(errors[0])->kind, smp::ReplyKind::kError);
  EXPECT_EQ(smp::decode_reply(errors[0])->error, smp::error::kEmergencyStop);
  EXPECT_EQ(m.request(smp::move_pos(kModule, 0.03))->error, smp::error::kEmergencyStop);
  EXPECT_TRUE(m.request(smp::get_state(kModule, 0.0))->state & smp::state_bit::kError);
  ASSERT_EQ(m.request(smp::ack(kModule))->kind, smp::ReplyKind::kOk);
  ASSERT_TRUE(m.impulse(smp::ReplyKind::kErrorAcknowledged, 5).has_value());
  EXPECT_EQ(sim.gripper()->error(), 0);
  EXPECT_EQ(m.request(smp::move_pos(kModule, 0.03))->kind, smp::ReplyKind::kMoveTime);

  // The hard-wired emergency stop: ACK is refused while it is active.
  sim.set_emergency_stop(true);
  m.step(2);
  EXPECT_EQ(sim.gripper()->error(), smp::error::kEmergencyStop);
  EXPECT_EQ(m.request(smp::ack(kModule))->error, smp::error::kEmergencyStop);
  sim.set_emergency_stop(false);
  EXPECT_EQ(m.request(smp::ack(kModule))->kind, smp::ReplyKind::kOk);
}

TEST(SimSmpGripper, GetStatePeriodicAndBadRequests) {
  Simulator sim(base_scenario(ToolKind::kGripper));
  GripperMaster m(sim, "tool");
  m.step(2);
  m.send(smp::get_state(kModule, 0.01));
  const std::size_t from = m.mark();
  m.step(1000);
  const auto is_state = [](const hal::CanFrame& f) {
    const auto rep = smp::decode_reply(f);
    return rep && rep->kind == smp::ReplyKind::kState;
  };
  const std::size_t n = m.count(is_state, from);
  EXPECT_GE(n, 99u);
  EXPECT_LE(n, 102u);
  m.send(smp::get_state(kModule, 0.0));  // period 0: one reply, periodic off
  m.step(5);
  const std::size_t after = m.mark();
  m.step(100);
  EXPECT_EQ(m.count(is_state, after), 0u);

  // A well-framed unknown command: failed with 0xD4. Broken framing: counted, no reply.
  hal::CanFrame unknown = *smp::stop(kModule);
  unknown.data[1] = 0x7A;
  m.send(unknown);
  const auto r = m.wait_for(id_is(smp::from_module_id(kModule)), 5);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(smp::decode_reply(*r)->kind, smp::ReplyKind::kFailed);
  EXPECT_EQ(smp::decode_reply(*r)->error, smp::error::kInvalidPhrase);
  const std::uint32_t malformed = sim.gripper()->counters().rx_malformed;
  hal::CanFrame broken = *smp::stop(kModule);
  broken.data[0] = 6;  // D-Len beyond the frame
  m.send(broken);
  EXPECT_FALSE(m.wait_for(id_is(smp::from_module_id(kModule)), 5).has_value());
  EXPECT_EQ(sim.gripper()->counters().rx_malformed, malformed + 1);
}

}  // namespace
}  // namespace gk::sim::test
