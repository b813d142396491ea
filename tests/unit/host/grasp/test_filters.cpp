// The filters one by one: visibility, occlusion/blocking, graspability, reachability.
#include <gtest/gtest.h>

#include <cmath>

#include "host/grasp/grasp_planner.hpp"
#include "host/grasp/hypothesis_generation.hpp"
#include "tests/unit/host/grasp/box_fixtures.hpp"

using namespace gk::host;
using namespace gk::host::grasp;
using Eigen::Vector3d;

namespace {

PlannerConfig only(std::initializer_list<FilterKind> on) {
  PlannerConfig c;
  for (FilterKind f : kAllFilters) c.enable(f, false);
  for (FilterKind f : on) c.enable(f, true);
  return c;
}

int count_valid(const PlanResult& r) {
  return static_cast<int>(r.ranking.size());
}

}  // namespace

TEST(Occlusion, OrientedBoxOverlap) {
  using grasp::OrientedBox;
  const OrientedBox a{Vector3d::Zero(), Eigen::Matrix3d::Identity(), Vector3d(1.0, 1.0, 1.0)};
  OrientedBox b = a;
  b.center = Vector3d(0.9, 0, 0);
  EXPECT_TRUE(boxes_overlap(a, b));
  b.center = Vector3d(1.0, 0, 0);  // touching faces: no overlap
  EXPECT_FALSE(boxes_overlap(a, b));
  // Rotated 45 degrees about z: its corner reaches sqrt(2)/2 = 0.707 along x.
  b.axes = Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitZ()).toRotationMatrix().transpose();
  b.center = Vector3d(1.15, 0, 0);
  EXPECT_TRUE(boxes_overlap(a, b));
  b.center = Vector3d(1.25, 0, 0);
  EXPECT_FALSE(boxes_overlap(a, b));
  // Separated only along an edge-edge axis.
  OrientedBox c{Vector3d(0.8, 0.8, 0), Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitZ()).toRotationMatrix(),
                Vector3d(0.6, 0.6, 0.6)};
  EXPECT_FALSE(boxes_overlap(a, c));
}

TEST(Filters, SingleBoxGivesTwentyFourHypothesesMinusFiltered) {
  const BoxTree tree =
      test::make_tree({test::make_box(0, Vector3d(0.45, 0.1, 0.025), Vector3d(0.05, 0.04, 0.05))});
  auto none = only({});
  const auto all = plan_grasps(tree, none);
  EXPECT_EQ(all.hypotheses.size(), 24u);
  EXPECT_EQ(count_valid(all), 24);
  // With every filter and a table at z = 0, the bottom face (4) and the hypotheses closing against
  // the bottom face (the 4 side faces x 2 vertical orientations = 8) go.
  PlannerConfig full;
  full.table_z = 0.0;
  const auto filtered = plan_grasps(tree, full);
  EXPECT_EQ(filtered.hypotheses.size(), 24u);
  EXPECT_EQ(filtered.rejected_by[static_cast<size_t>(FilterKind::kOcclusion)], 12);
  EXPECT_FALSE(filtered.applied[static_cast<size_t>(FilterKind::kVisibility)]);  // no viewpoint
  EXPECT_EQ(count_valid(filtered),
            24 - 12 - filtered.rejected_by[static_cast<size_t>(FilterKind::kReachability)]);
  for (const auto& h : filtered.hypotheses) {
    for (const auto& r : h.rejections) EXPECT_FALSE(r.reason.empty());
  }
}

TEST(Filters, VisibilityKeepsFacesTowardsTheViewpoint) {
  const BoxTree tree =
      test::make_tree({test::make_box(0, Vector3d(0.5, 0.0, 0.025), Vector3d(0.05, 0.04, 0.05))});
  auto c = only({FilterKind::kVisibility});
  c.viewpoint = Vector3d(0.5, 0.0, 1.0);  // straight above: only the top face
  auto r = plan_grasps(tree, c);
  ASSERT_EQ(count_valid(r), 4);
  for (int id : r.ranking)
    EXPECT_GT(tree.box(0).faces[static_cast<size_t>(r.hypotheses[static_cast<size_t>(id)].face)].normal.z(),
              0.9);
  c.viewpoint = Vector3d(2.0, 0.0, 1.0);  // above and in front (+x): top and +x faces
  r = plan_grasps(tree, c);
  EXPECT_EQ(count_valid(r), 8);
  for (const auto& h : r.hypotheses) {
    if (!h.valid()) {
      ASSERT_EQ(h.rejections.size(), 1u);
      EXPECT_EQ(h.rejections[0].filter, FilterKind::kVisibility);
      EXPECT_NE(h.rejections[0].reason.find("faces away"), std::string::npos);
    }
  }
  c.viewpoint.reset();  // no viewpoint: the filter does not apply
  EXPECT_EQ(count_valid(plan_grasps(tree, c)), 24);
}

TEST(Filters, ApertureRejectsAHundredMillimetreFace) {
  // 0.10 x 0.05 x 0.05 m: closing along the 0.10 m side is too wide for a 69 mm gripper.
  const BoxTree tree =
      test::make_tree({test::make_box(0, Vector3d(0.5, 0.0, 0.025), Vector3d(0.10, 0.05, 0.05))});
  auto c = only({FilterKind::kGraspability});
  auto r = plan_grasps(tree, c);
  // Faces +-y and +-z have the 0.10 m x side as one of their edges: 4 faces x 2 orientations.
  EXPECT_EQ(r.rejected_by[static_cast<size_t>(FilterKind::kGraspability)], 8);
  for (const auto& h : r.hypotheses) {
    EXPECT_EQ(h.rejected_by(FilterKind::kGraspability), std::abs(h.closing.x()) > 0.9);
    if (!h.valid()) {
      EXPECT_NE(h.rejections[0].reason.find("0.100 m"), std::string::npos);
    }
  }
  c.gripper.max_aperture = 0.12;  // a 120 mm aperture
  EXPECT_EQ(count_valid(plan_grasps(tree, c)), 24);
}

TEST(Filters, OcclusionBetweenTwoTouchingBoxes) {
  // A (box 1) at x in [0.40, 0.45], B (box 2) at x in [0.45, 0.50]: they touch on A's +x / B's -x face.
  const Box a = test::make_box(1, Vector3d(0.425, 0.0, 0.025), Vector3d(0.05, 0.04, 0.05));
  const Box b = test::make_box(2, Vector3d(0.475, 0.0, 0.025), Vector3d(0.05, 0.04, 0.05));
  const BoxTree tree = test::make_tree({a, b});
  const auto leaves = tree.leaves();
  ASSERT_EQ(leaves.size(), 2u);
  OcclusionConfig oc;
  const int a_plus_x = face_along(tree.box(1), Vector3d::UnitX());
  const auto occ = face_occlusion(tree, leaves, 1, a_plus_x, oc);
  EXPECT_TRUE(occ.occluded);
  ASSERT_EQ(occ.by_boxes.size(), 1u);
  EXPECT_EQ(occ.by_boxes[0], 2);
  // A's top face is only edge-adjacent to B: free.
  EXPECT_FALSE(face_occlusion(tree, leaves, 1, face_along(tree.box(1), Vector3d::UnitZ()), oc).occluded);
  // A small gap within the touch tolerance still occludes; a large one does not.
  const BoxTree gap =
      test::make_tree({a, test::make_box(2, Vector3d(0.480, 0.0, 0.025), Vector3d(0.05, 0.04, 0.05))});
  EXPECT_TRUE(face_occlusion(gap, gap.leaves(), 1, a_plus_x, oc).occluded);
  const BoxTree far =
      test::make_tree({a, test::make_box(2, Vector3d(0.50, 0.0, 0.025), Vector3d(0.05, 0.04, 0.05))});
  EXPECT_FALSE(face_occlusion(far, far.leaves(), 1, a_plus_x, oc).occluded);

  auto c = only({FilterKind::kOcclusion});
  const auto r = plan_grasps(tree, c);
  ASSERT_EQ(r.hypotheses.size(), 48u);
  for (const auto& h : r.hypotheses) {
    const Face& f = tree.box(h.box).faces[static_cast<size_t>(h.face)];
    const Vector3d towards_other = (h.box == 1 ? 1.0 : -1.0) * Vector3d::UnitX();
    const bool face_occluded = f.normal.dot(towards_other) > 0.9;
    const bool fingers_blocked = std::abs(h.closing.dot(towards_other)) > 0.9;
    EXPECT_EQ(h.rejected_by(FilterKind::kOcclusion), face_occluded || fingers_blocked) << "hyp " << h.id;
    if (fingers_blocked && !face_occluded) {
      EXPECT_NE(h.rejections[0].reason.find("finger-side face"), std::string::npos);
    }
  }
  // Per box: the touching face (4) + 4 other faces with 2 orientations closing along x (8) = 12.
  EXPECT_EQ(r.rejected_by[static_cast<size_t>(FilterKind::kOcclusion)], 24);
  // The decomposition's own occlusion flag is honoured.
  BoxTree flagged = test::make_tree({test::make_box(0, Vector3d(0.5, 0, 0.025), Vector3d(0.05, 0.04, 0.05))});
  flagged.box(0).faces[0].occluded = true;
  EXPECT_EQ(plan_grasps(flagged, c).rejected_by[static_cast<size_t>(FilterKind::kOcclusion)], 4 + 8);
}

TEST(Filters, ReachabilityRejectsPosesOutsideTheWorkspace) {
  auto c = only({FilterKind::kReachability});
  c.viewpoint = Vector3d(0.5, 0.1, 1);
  c.enable(FilterKind::kVisibility, true);  // top face only: 4 hypotheses
  const BoxTree near =
      test::make_tree({test::make_box(0, Vector3d(0.5, 0.1, 0.05), Vector3d(0.05, 0.04, 0.1))});
  const auto rn = plan_grasps(near, c);
  ASSERT_EQ(count_valid(rn), 4);
  for (int id : rn.ranking) {
    const auto& s = rn.hypotheses[static_cast<size_t>(id)].score;
    EXPECT_GT(s.reach_rating, 0.0);
    EXPECT_LE(s.reach_rating, 1.0);
    EXPECT_LT(s.ik_position_error, 1e-3);
  }
  c.viewpoint = Vector3d(4.0, 0, 1);
  const BoxTree far =
      test::make_tree({test::make_box(0, Vector3d(3.0, 0.0, 0.05), Vector3d(0.05, 0.04, 0.1))});
  const auto rf = plan_grasps(far, c);
  EXPECT_EQ(count_valid(rf), 0);
  int reach_rejected = 0;
  for (const auto& h : rf.hypotheses) {
    if (h.rejected_by(FilterKind::kReachability)) {
      ++reach_rejected;
      EXPECT_NE(h.rejections.back().reason.find("reach"), std::string::npos) << h.rejections.back().reason;
    }
  }
  EXPECT_EQ(reach_rejected, 8);  // the visible faces (top and +x); the others went to visibility
}

TEST(Reachability, NaturalPostureRatesHighestAndTheTableCounts) {
  ReachabilityConfig rc;
  rc.tcp_offset = 0.15;
  const Reachability reach(rc);
  // The natural posture's own TCP pose is reachable with distance ~0 and rating ~1.
  gk::fw::IkConfig ikc;
  ikc.kinematics.tool(2, 3) = 0.15;
  gk::fw::ArmKinematics kin(ikc.kinematics);
  gk::fw::JointVec qn;
  for (int i = 0; i < 6; ++i) qn[i] = rc.natural_posture[static_cast<size_t>(i)];
  Eigen::Isometry3d pose(kin.forward(qn));
  const auto r = reach.solve(pose);
  ASSERT_TRUE(r.reachable) << r.reason;
  EXPECT_LT(r.posture_distance, 1e-3);
  EXPECT_GT(r.rating, 0.999);
  // Deterministic.
  const auto again = reach.solve(pose);
  EXPECT_EQ(again.q, r.q);
  // A pose below the table: every solution goes through it.
  rc.table_z = 0.0;
  Eigen::Isometry3d low = Eigen::Isometry3d::Identity();
  low.translation() = Vector3d(0.4, 0.0, -0.10);
  low.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();  // z down
  const auto under = Reachability(rc).solve(low);
  EXPECT_FALSE(under.reachable);
  EXPECT_NE(under.reason.find("table"), std::string::npos) << under.reason;
}
