// The sensor-view front end: one noisy view of an object on a table, table removed, object cluster kept.
#include <gtest/gtest.h>

#include "host/perception/synthetic.hpp"
#include "host/pipeline/sensor_view.hpp"

namespace {

namespace pl = gk::host::pipeline;

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(SensorView, SeesTheBoxWithoutTheTable) {
  const Eigen::Vector3d size(0.06, 0.10, 0.12);
  const gk::host::TriangleMesh box = gk::host::synthetic::box(size, at(0.5, 0.1, 0.06));
  pl::SensorViewConfig c;
  c.camera = pl::make_camera(Eigen::Vector3d(-0.1, -0.3, 0.8), Eigen::Vector3d(0.5, 0.1, 0.05), 0.001, 7);
  c.footprint_completion = false;
  const pl::SensorView v = pl::sense_object(box, c);
  EXPECT_EQ(v.footprint_points, 0u);
  EXPECT_EQ(v.seen_points, static_cast<std::size_t>(v.object.cols()));
  EXPECT_GT(v.table_points, 10000u);
  EXPECT_NEAR(-v.table.offset, 0.0, 1e-3);
  EXPECT_EQ(v.clusters, 1u);
  ASSERT_GT(v.object.cols(), 1000);
  const Eigen::Vector3d lo = v.object.rowwise().minCoeff(), hi = v.object.rowwise().maxCoeff();
  // Every object point is on the box (within the noise) and above the table band.
  EXPECT_GT(lo.z(), c.table_band - 1e-9);
  EXPECT_LT(hi.z(), 0.12 + 0.006);
  EXPECT_GT(lo.x(), 0.47 - 0.006);
  EXPECT_LT(hi.x(), 0.53 + 0.006);
  // The top face is seen whole: the extents across it are the box's.
  EXPECT_NEAR(hi.y() - lo.y(), 0.10, 0.01);
  // The deterministic seed gives the same cloud.
  const pl::SensorView again = pl::sense_object(box, c);
  EXPECT_TRUE(again.object.isApprox(v.object));
}

TEST(SensorView, FootprintCompletionClosesTheShellOnTheTableUnderTheObject) {
  const gk::host::TriangleMesh box =
      gk::host::synthetic::box(Eigen::Vector3d(0.06, 0.10, 0.12), at(0.5, 0.1, 0.06));
  pl::SensorViewConfig c;
  c.camera = pl::make_camera(Eigen::Vector3d(-0.1, -0.3, 0.8), Eigen::Vector3d(0.5, 0.1, 0.05), 0.001, 7);
  const pl::SensorView v = pl::sense_object(box, c);
  ASSERT_GT(v.footprint_points, 100u);
  EXPECT_EQ(v.seen_points + v.footprint_points, static_cast<std::size_t>(v.object.cols()));
  for (std::size_t i = v.seen_points; i < static_cast<std::size_t>(v.object.cols()); ++i) {
    const Eigen::Vector3d p = v.object.col(static_cast<Eigen::Index>(i));
    EXPECT_NEAR(v.table.signed_distance(p), 0.0, 1e-9);
    EXPECT_GT(p.x(), 0.47 - 0.006);
    EXPECT_LT(p.x(), 0.53 + 0.006);
    EXPECT_GT(p.y(), 0.05 - 0.006);
    EXPECT_LT(p.y(), 0.15 + 0.006);
  }
  // The thinned footprint has about one point per 3 mm voxel of the 60 x 100 mm base.
  EXPECT_LT(v.footprint_points, 60u * 100u / 9u * 2u);
}

TEST(SensorView, NothingAboveTheTableIsAnError) {
  gk::host::TriangleMesh far_away =
      gk::host::synthetic::box(Eigen::Vector3d(0.05, 0.05, 0.05), at(5.0, 5.0, 0.025));
  pl::SensorViewConfig c;
  c.camera = pl::make_camera(Eigen::Vector3d(-0.1, -0.3, 0.8), Eigen::Vector3d(0.5, 0.1, 0.05), 0.001, 7);
  EXPECT_THROW(pl::sense_object(far_away, c), std::runtime_error);
}

}  // namespace
