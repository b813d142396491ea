// A sensed view with footprint completion, decomposed as the pick planner does: the footprint closes the
// shell and never becomes a box of its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "host/decomposition/fit_and_split.hpp"
#include "host/perception/synthetic.hpp"
#include "host/pipeline/sensor_view.hpp"

namespace {

namespace pl = gk::host::pipeline;

// A small upright cylinder (26 mm across, 55 mm tall) at (0.5, 0) on the table, seen from above and in
// front with 2 mm range noise, footprint completed.
pl::SensorView small_cylinder_view() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.5, 0.0, 0.0275);
  const gk::host::TriangleMesh cylinder = gk::host::synthetic::cylinder(0.013, 0.055, 48, pose);
  pl::SensorViewConfig c;
  c.camera = pl::make_camera(Eigen::Vector3d(-0.1, -0.3, 0.8), Eigen::Vector3d(0.5, 0.0, 0.03), 0.002, 3);
  return pl::sense_object(cylinder, c);
}

gk::host::DecomposeOptions pick_options() {
  gk::host::DecomposeOptions o;
  o.gain = 0.9;
  o.min_points = 50;
  return o;
}

double thinnest_leaf(const gk::host::BoxTree& tree) {
  double thinnest = INFINITY;
  for (gk::host::BoxId id : tree.leaves()) thinnest = std::min(thinnest, tree.box(id).extents.minCoeff());
  return thinnest;
}

TEST(ViewDecomposition, TheFootprintIsNotSplitOffAsAFlatBox) {
  const pl::SensorView v = small_cylinder_view();
  ASSERT_GT(v.footprint_points, 50u);
  const gk::host::DecomposeOptions o = pick_options();
  const gk::host::BoxTree tree = gk::host::decompose(v.object, o);
  EXPECT_GE(thinnest_leaf(tree), 0.002);
  // The footprint stays in a box that reaches above the table: the box the planner grasps has the
  // object's height, not the table's.
  std::size_t footprint_leaves = 0;
  for (gk::host::BoxId id : tree.leaves()) {
    const gk::host::Box& b = tree.box(id);
    bool has_footprint = false;
    double lo = INFINITY, hi = -INFINITY;
    for (std::uint32_t i : b.point_indices) {
      has_footprint = has_footprint || i >= v.seen_points;
      lo = std::min(lo, tree.points(2, i));
      hi = std::max(hi, tree.points(2, i));
    }
    if (!has_footprint) continue;
    ++footprint_leaves;
    EXPECT_GT(hi - lo, 0.04) << "box " << id;
  }
  EXPECT_GE(footprint_leaves, 1u);
}

TEST(ViewDecomposition, WithoutAThicknessFloorTheFootprintBecomesAFlatBox) {
  // The same view and settings with the floor off: the exactly planar footprint is peeled off as a
  // zero-thickness leaf (its zero volume makes the split look like a gain).
  const pl::SensorView v = small_cylinder_view();
  gk::host::DecomposeOptions o = pick_options();
  o.min_thickness_m = 0.0;
  const gk::host::BoxTree tree = gk::host::decompose(v.object, o);
  EXPECT_LT(thinnest_leaf(tree), 1e-9);
}

}  // namespace
