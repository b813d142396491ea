// The device interfaces firmware sees: value types are trivially copyable, enums print, and each
// abstract class can be implemented by a minimal fake (what module tests do).
#include <gtest/gtest.h>

#include <cstring>
#include <type_traits>

#include "hal/api/devices/arm.hpp"
#include "hal/api/devices/ft_sensor.hpp"
#include "hal/api/devices/gripper.hpp"
#include "hal/api/devices/hand.hpp"
#include "hal/api/devices/host_link.hpp"

namespace gk::hal {
namespace {

static_assert(std::is_trivially_copyable_v<ArmFeedback>);
static_assert(std::is_trivially_copyable_v<GripperFeedback>);
static_assert(std::is_trivially_copyable_v<HandFeedback>);
static_assert(std::is_trivially_copyable_v<FtFeedback>);
static_assert(std::is_trivially_copyable_v<DeviceHealth>);
static_assert(std::is_trivially_copyable_v<HostCommand>);
static_assert(std::is_trivially_copyable_v<FirmwareReport>);

class FakeArm final : public Arm {
 public:
  Status enable() override {
    ++enables;
    return Status::kOk;
  }
  Status disable() override { return Status::kOk; }
  Status quick_stop() override { return Status::kOk; }
  Status fault_reset() override { return Status::kOk; }
  Status set_position_targets(const ArmJoints& q) override {
    targets = q;
    return Status::kOk;
  }
  const ArmFeedback& feedback() const override { return fb; }
  const DeviceHealth& health() const override { return h; }
  ArmFeedback fb;
  DeviceHealth h;
  ArmJoints targets{};
  int enables = 0;
};

TEST(DeviceApi, EnumsHaveNames) {
  EXPECT_STREQ(to_string(DriveState::kOperationEnabled), "operation-enabled");
  EXPECT_STREQ(to_string(DriveState::kFault), "fault");
  EXPECT_STREQ(to_string(DeviceState::kStale), "stale");
  for (int s = 1; s <= static_cast<int>(DriveState::kFault); ++s) {
    EXPECT_STRNE(to_string(static_cast<DriveState>(s)), "unknown") << s;
  }
}

TEST(DeviceApi, DefaultsAreSafe) {
  ArmFeedback fb;
  EXPECT_FALSE(fb.operational);
  EXPECT_EQ(fb.drive_state[0], DriveState::kUnknown);
  DeviceHealth h;
  EXPECT_FALSE(h.usable());
  h.state = DeviceState::kOperational;
  EXPECT_TRUE(h.usable());
  Pose p;
  EXPECT_DOUBLE_EQ(p.orientation_wxyz[0], 1.0);
  GraspCommand g;
  EXPECT_DOUBLE_EQ(g.approach[2], -1.0);
}

TEST(DeviceApi, FakeImplementsArm) {
  FakeArm fake;
  Arm& arm = fake;
  EXPECT_EQ(arm.enable(), Status::kOk);
  ArmJoints q{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  EXPECT_EQ(arm.set_position_targets(q), Status::kOk);
  EXPECT_EQ(fake.targets, q);
  EXPECT_EQ(fake.enables, 1);
}

TEST(DeviceApi, HostCommandVariantHoldsEachType) {
  HostCommand c = ExploreCommand{};
  EXPECT_NE(std::get_if<ExploreCommand>(&c), nullptr);
  c = ResetCommand{42};
  ASSERT_NE(std::get_if<ResetCommand>(&c), nullptr);
  EXPECT_EQ(std::get_if<ResetCommand>(&c)->token, 42u);
  FirmwareReport r = FaultReport{};
  EXPECT_EQ(r.index(), 3u);
}

}  // namespace
}  // namespace gk::hal
