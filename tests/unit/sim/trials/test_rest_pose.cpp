// Every object of config/objects comes to rest on the table without a plant fault; rest_pose is
// deterministic and keeps the placement.
#include "sim/trials/rest_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/trials/primitive_objects.hpp"

namespace gk::sim {
namespace {

const std::string kObjectDir = std::string(GK_SOURCE_DIR) + "/config/objects";

TEST(RestPose, EveryConfigObjectComesToRestWithinTwoSeconds) {
  const std::vector<ObjectSpec> set = load_objects(kObjectDir);
  ASSERT_GE(set.size(), 12u);
  for (const ObjectSpec& s : set) {
    SCOPED_TRACE(s.id);
    const SettleResult r = settle_on_table(s, 0.5, -0.4, 0.3);
    EXPECT_EQ(r.fault, "");
    EXPECT_TRUE(r.settled) << r.speed_m_s << " m/s, " << r.angular_rad_s << " rad/s";
    EXPECT_LE(r.settle_time_s, 2.0 + 1e-9);
    EXPECT_LT(r.speed_m_s, SettleOptions{}.speed_m_s);
    // Still on the table near where it was put, not through it.
    EXPECT_LT((r.pose.translation().head<2>() - Eigen::Vector2d(0.5, -0.4)).norm(), 0.05);
    EXPECT_GT(r.pose.translation().z(), -0.01);
  }
}

TEST(RestPose, IsDeterministicAndKeepsPositionAndYawOfAStableObject) {
  const ObjectSpec box = make_primitive(PrimitiveKind::kBox, 0.5, 0.12, 0.0, 4);
  const Eigen::Isometry3d a = rest_pose(box, 0.45, 0.2, 0.7);
  const Eigen::Isometry3d b = rest_pose(box, 0.45, 0.2, 0.7);
  EXPECT_EQ(a.matrix(), b.matrix());  // bit for bit
  EXPECT_NEAR(a.translation().x(), 0.45, 2e-3);
  EXPECT_NEAR(a.translation().y(), 0.2, 2e-3);
  EXPECT_NEAR(a.translation().z(), 0.0, 1e-3);  // on the table (compliant contact sinks micrometres)
  const Eigen::Vector3d x_axis = a.linear().col(0);
  EXPECT_NEAR(std::atan2(x_axis.y(), x_axis.x()), 0.7, 1e-2);
  EXPECT_GT(a.linear()(2, 2), 0.9999);  // flat
  // The placement puts the lowest point on the table top.
  const Eigen::Isometry3d start = table_placement(box, 0.45, 0.2, 0.7, 0.1);
  EXPECT_NEAR(start.translation().z(), 0.1, 1e-12);
}

TEST(RestPose, AnObjectStillMovingAtTheTimeLimitIsReportedNotSettled) {
  // Placed touching the table, an object needs a few tens of milliseconds to load its contact.
  const ObjectSpec s = make_primitive(PrimitiveKind::kCylinder, 1.0, 0.1, 0.0, 1);
  SettleOptions opt;
  opt.max_time_s = 0.05;
  const SettleResult r = settle_on_table(s, 0.5, 0.3, 0.0, opt);
  EXPECT_FALSE(r.settled);
  EXPECT_NEAR(r.settle_time_s, 0.05, 1e-9);
}

}  // namespace
}  // namespace gk::sim
