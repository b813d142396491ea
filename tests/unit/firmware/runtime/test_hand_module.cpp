// HandModule contact stream with fake devices: contacts leave in base-frame batches; a resting fingertip
// is merged; when the host link refuses, the pending queue keeps the newest contacts and drops (and
// counts) the oldest; ExploreStatus reports the counts. Under the allocation guard.
#include <gtest/gtest.h>

#include <memory>
#include <variant>
#include <vector>

#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/hand_module.hpp"
#include "tests/support/alloc_guard.hpp"

namespace gk::fw {
namespace {

struct FakeHand final : hal::Hand {
  Status servo_on() override { return Status::kOk; }
  Status servo_off() override { return Status::kOk; }
  Status set_torques(const hal::HandJoints&) override { return Status::kOk; }
  Status fault_reset() override { return Status::kOk; }
  const hal::HandFeedback& feedback() const override { return fb; }
  const hal::DeviceHealth& health() const override { return h; }
  hal::HandFeedback fb{};
  hal::DeviceHealth h{};
};

struct FakeArm final : hal::Arm {
  Status enable() override { return Status::kOk; }
  Status disable() override { return Status::kOk; }
  Status quick_stop() override { return Status::kOk; }
  Status fault_reset() override { return Status::kOk; }
  Status set_position_targets(const hal::ArmJoints&) override { return Status::kOk; }
  const hal::ArmFeedback& feedback() const override { return fb; }
  const hal::DeviceHealth& health() const override { return h; }
  hal::ArmFeedback fb{};
  hal::DeviceHealth h{};
};

struct FakeLink final : hal::HostLink {
  bool receive(hal::HostCommand&) override { return false; }
  Status send(const hal::FirmwareReport& r) override {
    if (const auto* c = std::get_if<hal::ContactStream>(&r)) {
      if (!accept_contacts) return Status::kFull;
      for (std::size_t i = 0; i < c->count; ++i) contacts[n++ % contacts.size()] = c->contacts[i];
    } else if (const auto* s = std::get_if<hal::ExploreStatus>(&r)) {
      status = *s;
    }
    return Status::kOk;
  }
  const hal::DeviceHealth& health() const override { return h; }
  bool accept_contacts = true;
  std::array<hal::Contact, 4096> contacts{};
  std::size_t n = 0;
  hal::ExploreStatus status{};
  hal::DeviceHealth h{};
};

class HandModuleTest : public ::testing::Test {
 protected:
  HandModuleTest() : module(std::make_unique<HandModule>()), topics(std::make_unique<Topics>()) {
    arm.fb.position_rad = {3.14159265, -1.57079633, 1.57079633, -1.57079633, -1.57079633, 0.0};
    arm.fb.last_update_ns = 1;
    for (std::size_t j = 0; j < hal::kHandJoints; ++j) hand.fb.position_rad[j] = 0.3;
    hand.fb.last_update_ns = 1;
    SafetyOutput s;
    s.allow_motion = true;
    topics->safety.publish(s, 0);
    HandModuleConfig c;
    c.controller.vmc.arm_q_min = JointVec::Constant(-6.2);
    c.controller.vmc.arm_q_max = JointVec::Constant(6.2);
    EXPECT_EQ(module->configure(c, hand, &link, &arm, *topics), Status::kOk);
  }
  // One hand tick with a fresh pad sample on finger 1 that moved by `step_m` along u.
  void tick(double step_m) {
    now += ms(3);
    u += step_m;
    hal::TactilePad& pad = hand.fb.tactile[1];
    pad.contact = true;
    pad.normal_force_n = 0.5;
    pad.location_m = {u, 0.0};
    pad.last_update_ns = now;
    Tick t;
    t.now_ns = now;
    t.period_ns = ms(3);
    module->run(t);
  }
  std::unique_ptr<HandModule> module;
  std::unique_ptr<Topics> topics;
  FakeHand hand;
  FakeArm arm;
  FakeLink link;
  TimeNs now = seconds(1);
  double u = -0.006;
};

TEST_F(HandModuleTest, RestingContactIsMergedAndMovingContactsAreBatched) {
  test::AllocGuard guard;
  for (int i = 0; i < 100; ++i) tick(0.0);  // resting: one contact, the rest merged
  EXPECT_EQ(module->contacts_sent(), 1u);
  EXPECT_EQ(module->contacts_merged(), 99u);
  for (int i = 0; i < 4; ++i) tick(0.003);  // 3 mm per sample along the pad: every one streamed
  for (int i = 0; i < 40; ++i) tick(0.0);   // the batch period passes
  EXPECT_EQ(module->contacts_sent(), 5u);
  EXPECT_EQ(module->contacts_dropped(), 0u);
  EXPECT_EQ(guard.allocations(), 0u);
  // Base frame: the contacts lie on fingertip 1's sphere surface, not in pad coordinates.
  ASSERT_EQ(link.n, 5u);
  const Vec3 tip = module->last_output().rcp_position_m[1];
  for (std::size_t i = 0; i < link.n; ++i) {
    EXPECT_EQ(link.contacts[i].fingertip, 1);
    const Vec3 p(link.contacts[i].position_m[0], link.contacts[i].position_m[1],
                 link.contacts[i].position_m[2]);
    EXPECT_NEAR((p - tip).norm(), 0.014, 2e-3);
  }
}

TEST_F(HandModuleTest, RefusedStreamKeepsTheNewestAndCountsTheDropped) {
  link.accept_contacts = false;
  test::AllocGuard guard;
  const int produced = 100;
  for (int i = 0; i < produced; ++i) tick(i % 2 == 0 ? 0.003 : -0.003);  // every sample 3 mm from the last
  EXPECT_EQ(module->contacts_sent(), 0u);
  EXPECT_EQ(module->contacts_dropped(), static_cast<std::uint32_t>(produced) - HandModule::kStreamQueue);
  EXPECT_GT(module->stream_refusals(), 0u);
  link.accept_contacts = true;
  const TimeNs last_sample = now;
  for (int i = 0; i < 40; ++i) tick(0.0);
  EXPECT_EQ(module->contacts_sent(), HandModule::kStreamQueue);
  EXPECT_EQ(guard.allocations(), 0u);
  // The survivors are the newest 64, oldest first.
  ASSERT_EQ(link.n, HandModule::kStreamQueue);
  EXPECT_EQ(link.contacts[link.n - 1].time_ns, last_sample);
  EXPECT_EQ(link.contacts[0].time_ns,
            last_sample - ms(3) * static_cast<TimeNs>(HandModule::kStreamQueue - 1));
  for (std::size_t i = 1; i < link.n; ++i) EXPECT_GT(link.contacts[i].time_ns, link.contacts[i - 1].time_ns);
  EXPECT_EQ(link.status.contacts_dropped, module->contacts_dropped());
  EXPECT_EQ(link.status.contacts_sent, HandModule::kStreamQueue);
}

// While exploring, the streamed arm velocity is the VMC's plus explore.arm_windup_gain_per_s x (measured -
// trajectory target): a target that ran ahead of a blocked arm is pulled back; without a streaming
// trajectory nothing is added.
TEST_F(HandModuleTest, ExploringArmStreamPullsTheTrajectoryTargetBackToTheMeasuredJoints) {
  hal::ExploreCommand c;
  c.id = 3;
  c.mode = hal::ExploreMode::kStart;
  c.box.pose.position_m = {0.49, 0.09, 0.045};
  c.box.pose.orientation_wxyz = {1.0, 0.0, 0.0, 0.0};
  c.box.size_m = {0.08, 0.12, 0.09};
  topics->explore.publish(c, now);
  tick(0.0);
  ASSERT_EQ(module->phase(), hal::ExplorePhase::kExploring);
  const JointVec q = to_joint_vec(arm.fb.position_rad);
  JointVec lead;
  lead << 0.01, -0.02, 0.005, 0.0, 0.015, -0.01;
  TrajectoryOutput tr;
  tr.valid = true;
  tr.phase = TrajectoryPhase::kStreaming;
  tr.q_target = q + lead;
  topics->trajectory.publish(tr, now);
  test::AllocGuard guard;
  tick(0.0);
  EXPECT_EQ(guard.allocations(), 0u);
  const ArmStream& st = topics->arm_stream.latest();
  ASSERT_TRUE(st.active);
  const double gain = HandModuleConfig{}.arm_windup_gain_per_s;
  EXPECT_GT(gain, 0.0);
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(st.qd_rad_s(j), module->last_output().arm_qdot(j) - gain * lead(j), 1e-12) << j;
  // A trajectory that is not streaming (holding, moving): the VMC's velocity alone.
  tr.phase = TrajectoryPhase::kHolding;
  topics->trajectory.publish(tr, now);
  tick(0.0);
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(topics->arm_stream.latest().qd_rad_s(j), module->last_output().arm_qdot(j), 1e-12);
}

}  // namespace
}  // namespace gk::fw
