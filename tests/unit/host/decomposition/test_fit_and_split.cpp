// Fit-and-split: shapes that must (not) split, t monotonicity and replay, dropped halves, no flat boxes,
// geometry conventions, face annotation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "host/decomposition/fit_and_split.hpp"
#include "host/perception/cloud_io.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/synthetic.hpp"

namespace gk::host {
namespace {

Eigen::Matrix3Xd sampled(const TriangleMesh& m, std::size_t n = 12000, std::uint64_t seed = 1) {
  return sample_surface(m, n, seed);
}

void expect_leaves_contain_their_points(const BoxTree& tree) {
  for (const Box& b : tree.boxes) {
    OrientedBox ob;
    ob.center = b.center;
    ob.axes = b.axes;
    ob.extents = b.extents;
    ASSERT_EQ(b.point_indices.size(), b.num_points);
    for (std::uint32_t i : b.point_indices)
      ASSERT_TRUE(ob.contains(tree.points.col(i), 1e-12)) << "box " << b.id;
  }
}

TEST(FitAndSplit, ABoxStaysOneBox) {
  const BoxTree tree = decompose(sampled(synthetic::box({0.2, 0.1, 0.05})));
  ASSERT_EQ(tree.leaves().size(), 1u);
  EXPECT_EQ(tree.root().num_points, 12000u);
  EXPECT_NEAR(tree.root().volume, 0.2 * 0.1 * 0.05, 1e-6);
  EXPECT_TRUE(std::isfinite(tree.root().split_gain));  // a split was tried and rejected
  EXPECT_GE(tree.root().split_gain, 0.9);
}

TEST(FitAndSplit, AnLShapeSplitsIntoItsTwoBars) {
  const BoxTree tree = decompose(sampled(synthetic::l_shape()));
  expect_leaves_contain_their_points(tree);
  const auto leaves = tree.leaves();
  ASSERT_EQ(leaves.size(), 2u);
  EXPECT_LT(tree.leaf_volume(), 0.5 * tree.root().volume);
  for (BoxId id : leaves) {
    const Box& b = tree.box(id);
    EXPECT_EQ(b.level, 1);
    EXPECT_EQ(b.parent, tree.root_id);
    Eigen::Vector3d e = b.extents;
    std::sort(e.data(), e.data() + 3);
    EXPECT_NEAR(e(0), 0.05, 0.006);  // a bar of section 0.05 x 0.05
    EXPECT_NEAR(e(1), 0.05, 0.006);
    EXPECT_GT(e(2), 0.14);
  }
}

TEST(FitAndSplit, ATShapeSplitsIntoTwoOrThreeBoxes) {
  const BoxTree tree = decompose(sampled(synthetic::t_shape()));
  expect_leaves_contain_their_points(tree);
  const auto leaves = tree.leaves();
  EXPECT_GE(leaves.size(), 2u);
  EXPECT_LE(leaves.size(), 3u);
  EXPECT_LT(tree.leaf_volume(), 0.5 * tree.root().volume);
  // One leaf is the bar on top: 0.20 long, centred high.
  bool bar = false;
  for (BoxId id : leaves)
    bar = bar || (tree.box(id).extents.maxCoeff() > 0.19 && tree.box(id).center.z() > 0.16);
  EXPECT_TRUE(bar);
}

TEST(FitAndSplit, AMugLosesItsHandle) {
  const BoxTree tree = decompose(sampled(synthetic::mug(), 15000));
  const auto leaves = tree.leaves();
  ASSERT_GE(leaves.size(), 2u);
  int handles = 0, bodies = 0;
  for (BoxId id : leaves) {
    const Box& b = tree.box(id);
    if (b.center.x() > 0.045 && b.volume < 0.1 * tree.root().volume) ++handles;
    if (std::abs(b.center.x()) < 0.01 && b.extents.minCoeff() > 0.075) ++bodies;
  }
  EXPECT_EQ(handles, 1);
  EXPECT_EQ(bodies, 1);
}

TEST(FitAndSplit, LowerGainGivesASubtreeWithTheSameSplits) {
  TriangleMesh scene = synthetic::sprayer();
  const Eigen::Matrix3Xd pts = sampled(scene, 8000, 4);
  DecomposeOptions high;
  high.gain = 0.98;
  const BoxTree full = decompose(pts, high);
  EXPECT_EQ(full.leaves_at(0.98), full.leaves());
  std::size_t previous = 0;
  for (double t : {0.5, 0.8, 0.85, 0.9, 0.93, 0.95, 0.97, 0.98}) {
    const auto leaves = full.leaves_at(t);
    EXPECT_GE(leaves.size(), previous) << "t " << t;
    previous = leaves.size();
    EXPECT_EQ(prune(full, t).leaves().size(), leaves.size());
  }
  for (double t : {0.9, 0.95}) {
    const auto leaves = full.leaves_at(t);
    // A build with t equals the pruned tree: same boxes (centres, volumes, gains), same order.
    DecomposeOptions o;
    o.gain = t;
    const BoxTree direct = decompose(pts, o);
    const BoxTree pruned = prune(full, t);
    ASSERT_EQ(direct.boxes.size(), pruned.boxes.size()) << "t " << t;
    for (std::size_t i = 0; i < direct.boxes.size(); ++i) {
      EXPECT_EQ(direct.boxes[i].center, pruned.boxes[i].center);
      EXPECT_EQ(direct.boxes[i].volume, pruned.boxes[i].volume);
      EXPECT_EQ(direct.boxes[i].parent, pruned.boxes[i].parent);
      EXPECT_EQ(direct.boxes[i].leaf, pruned.boxes[i].leaf);
      if (std::isfinite(direct.boxes[i].split_gain)) {
        EXPECT_EQ(direct.boxes[i].split_gain, pruned.boxes[i].split_gain);
      }
    }
    EXPECT_EQ(direct.leaves().size(), leaves.size());
  }
  EXPECT_GE(full.leaves().size(), 3u);  // body, head, and at least the trigger at 0.98
}

TEST(FitAndSplit, HalvesWithTooFewPointsAreDropped) {
  // A box with a small clump of 30 stray points 3 cm off one end.
  Eigen::Matrix3Xd box = sampled(synthetic::box({0.2, 0.1, 0.05}), 8000, 2);
  Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
  off.translation() = Eigen::Vector3d(0.14, 0.03, 0.0);
  const Eigen::Matrix3Xd clump = synthetic::box_volume_points({0.01, 0.01, 0.01}, 30, 3, off);
  Eigen::Matrix3Xd pts(3, box.cols() + clump.cols());
  pts << box, clump;
  DecomposeOptions o;
  o.min_points = 50;
  const BoxTree tree = decompose(pts, o);
  const auto leaves = tree.leaves();
  ASSERT_EQ(leaves.size(), 1u);
  const Box& leaf = tree.box(leaves[0]);
  EXPECT_EQ(leaf.num_points, 8000u);
  EXPECT_NEAR(leaf.volume, 0.2 * 0.1 * 0.05, 2e-5);
  EXPECT_EQ(tree.box(leaf.parent).dropped_points, 30u);
  EXPECT_EQ(tree.box(leaf.parent).children.size(), 1u);
  // With min_points 10 the clump is a box of its own.
  o.min_points = 10;
  EXPECT_EQ(decompose(pts, o).leaves().size(), 2u);
}

TEST(FitAndSplit, AnExactlyPlanarLayerIsNotSplitOffAsAFlatBox) {
  // What one view of a cylinder (r 13 mm, 55 mm tall) gives: the top and the half of the mantle turned to
  // the camera, nothing in the 6 mm above the table; under it the footprint, a flat disc at z = 0.
  Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
  up.translation() = Eigen::Vector3d(0.0, 0.0, 0.0275);
  const Eigen::Matrix3Xd surface = sampled(synthetic::cylinder(0.013, 0.055, 48, up), 3000, 5);
  std::vector<Eigen::Vector3d> pts;
  for (Eigen::Index i = 0; i < surface.cols(); ++i) {
    const Eigen::Vector3d p = surface.col(i);
    if (p.z() > 0.054 || (p.z() > 0.006 && p.y() < 0.0)) pts.push_back(p);
  }
  const std::size_t seen = pts.size();
  for (double x = -0.012; x <= 0.012; x += 0.003) {
    for (double y = -0.012; y <= 0.012; y += 0.003) {
      if (x * x + y * y <= 0.013 * 0.013) pts.emplace_back(x, y, 0.0);
    }
  }
  ASSERT_GT(pts.size() - seen, 50u);
  Eigen::Matrix3Xd cloud(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) cloud.col(static_cast<Eigen::Index>(i)) = pts[i];
  auto thinnest_leaf = [](const BoxTree& tree) {
    double thinnest = INFINITY;
    for (BoxId id : tree.leaves()) thinnest = std::min(thinnest, tree.box(id).extents.minCoeff());
    return thinnest;
  };
  DecomposeOptions o;
  const BoxTree tree = decompose(cloud, o);
  expect_leaves_contain_their_points(tree);
  EXPECT_GE(thinnest_leaf(tree), 0.002);
  // Without the floor the layer's zero volume makes peeling it off pass the gain test.
  o.min_thickness_m = 0.0;
  EXPECT_LT(thinnest_leaf(decompose(cloud, o)), 1e-9);
}

TEST(FitAndSplit, DeterministicAndValidatesInput) {
  const Eigen::Matrix3Xd pts = sampled(synthetic::l_shape(), 6000, 9);
  const BoxTree a = decompose(pts), b = decompose(pts);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    EXPECT_EQ(a.boxes[i].axes, b.boxes[i].axes);
    EXPECT_EQ(a.boxes[i].point_indices, b.boxes[i].point_indices);
  }
  EXPECT_THROW(decompose(Eigen::Matrix3Xd(3, 0)), std::invalid_argument);
  DecomposeOptions bad;
  bad.gain = 1.5;
  EXPECT_THROW(decompose(pts, bad), std::invalid_argument);
  DecomposeOptions negative;
  negative.min_thickness_m = -0.001;
  EXPECT_THROW(decompose(pts, negative), std::invalid_argument);
}

TEST(BoxGeometry, FacesCornersAndEdgesFollowTheConventions) {
  Box b;
  b.axes = synthetic::random_rotation(3).transpose();
  b.center = Eigen::Vector3d(0.1, 0.2, 0.3);
  b.extents = Eigen::Vector3d(0.3, 0.2, 0.1);
  finish_box_geometry(b);
  EXPECT_NEAR(b.volume, 0.006, 1e-15);
  EXPECT_NEAR((b.corners[7] - b.corners[0]).norm(), b.extents.norm(), 1e-12);
  for (const Face& f : b.faces) {
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    EXPECT_GT((f.center - b.center).dot(f.normal), 0.0);  // outward
    EXPECT_NEAR(f.u.cross(f.v).dot(f.normal), 1.0, 1e-12);
    EXPECT_NEAR((f.corners[2] - f.corners[0]).norm(), f.dimensions.norm(), 1e-12);
    EXPECT_GT((f.corners[1] - f.corners[0]).cross(f.corners[2] - f.corners[1]).dot(f.normal),
              0.0);  // CCW from outside
    for (int e = 0; e < 4; ++e) {
      // The neighbour across edge e contains the edge's midpoint.
      const Eigen::Vector3d mid =
          0.5 * (f.corners[static_cast<std::size_t>(e)] + f.corners[static_cast<std::size_t>((e + 1) % 4)]);
      const Face& n = b.faces[static_cast<std::size_t>(f.edge_neighbour[static_cast<std::size_t>(e)])];
      EXPECT_NEAR((mid - n.center).dot(n.normal), 0.0, 1e-12);
      EXPECT_NEAR(std::abs(n.normal.dot(f.normal)), 0.0, 1e-12);
    }
    // Every corner of the face is a box corner.
    for (const auto& c : f.corners) {
      double best = 1;
      for (const auto& k : b.corners) best = std::min(best, (c - k).norm());
      EXPECT_LT(best, 1e-12);
    }
  }
}

TEST(FaceAnnotation, TouchingBarsOccludeAndBlockEachOther) {
  const BoxTree tree = decompose(sampled(synthetic::l_shape()));
  ASSERT_EQ(tree.leaves().size(), 2u);
  int occluded = 0;
  for (BoxId id : tree.leaves()) {
    const Box& b = tree.box(id);
    for (const Face& f : b.faces) {
      if (!f.occluded) continue;
      ++occluded;
      // Every face bordering an occluded face has that edge blocked.
      for (const Face& g : b.faces) {
        for (int e = 0; e < 4; ++e) {
          if (g.edge_neighbour[static_cast<std::size_t>(e)] == f.index) {
            EXPECT_TRUE(g.blocked_edges[static_cast<std::size_t>(e)]);
          }
        }
      }
    }
    // Projections: every leaf face has one, normalised in [0, 1], with data.
    for (const Face& f : b.faces) {
      ASSERT_FALSE(f.projection.empty());
      EXPECT_EQ(f.projection.depth.size(),
                static_cast<std::size_t>(f.projection.width * f.projection.height));
      EXPECT_LE(std::max(f.projection.width, f.projection.height), 256);
      float lo = 1;
      for (float g : f.projection.grid) {
        EXPECT_GE(g, 0.0f);
        EXPECT_LE(g, 1.0f);
        lo = std::min(lo, g);
      }
      EXPECT_LT(lo, 0.05f);  // the surface touches each face of its MVBB
    }
  }
  EXPECT_GE(occluded, 1);
  EXPECT_LE(occluded, 2);
  for (const Box& b : tree.boxes) {
    if (b.leaf) continue;
    for (const Face& f : b.faces) EXPECT_TRUE(f.projection.empty());
  }
}

#ifdef GK_BUNNY_PLY
TEST(FitAndSplit, StanfordBunny) {
  if (!std::filesystem::exists(GK_BUNNY_PLY)) GTEST_SKIP() << "bunny.ply not present";
  const Eigen::Matrix3Xd pts = read_point_cloud(GK_BUNNY_PLY).points;
  DecomposeOptions o;
  o.gain = 0.95;
  const BoxTree tree = decompose(pts, o);
  expect_leaves_contain_their_points(tree);
  EXPECT_GE(tree.leaves().size(), 2u);
  EXPECT_LT(tree.leaf_volume(), 0.8 * tree.root().volume);
  EXPECT_LE(tree.leaves_at(0.9).size(), tree.leaves().size());
}
#endif

}  // namespace
}  // namespace gk::host
