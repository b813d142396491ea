// Hypothesis generation: counts, frames, execution parameters, jaw contacts.
#include <gtest/gtest.h>

#include <set>

#include "host/grasp/grasp_scoring.hpp"
#include "host/grasp/hypothesis_generation.hpp"
#include "tests/unit/host/grasp/box_fixtures.hpp"

using namespace gk::host;
using namespace gk::host::grasp;
using Eigen::Vector3d;

TEST(Hypotheses, TwentyFourPerBoxWithRightHandedFramesAlongTheFaces) {
  const Box b = test::make_box(3, Vector3d(0.5, 0.1, 0.05), Vector3d(0.06, 0.04, 0.1));
  const auto hs = box_hypotheses(b, GraspType::kPower, GripperModel{}, 10);
  ASSERT_EQ(hs.size(), 24u);
  std::set<std::pair<int, int>> seen;
  for (size_t i = 0; i < hs.size(); ++i) {
    const auto& h = hs[i];
    EXPECT_EQ(h.id, 10 + static_cast<int>(i));
    EXPECT_EQ(h.box, 3);
    seen.insert({h.face, h.orientation});
    const Eigen::Matrix3d r = h.grasp.linear();
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    const Face& f = b.faces[static_cast<size_t>(h.face)];
    EXPECT_NEAR((r.col(2) + f.normal).norm(), 0.0, 1e-12);  // z = inward normal = approach
    EXPECT_NEAR((r.col(2) - h.approach).norm(), 0.0, 1e-12);
    EXPECT_NEAR((r.col(1) - h.closing).norm(), 0.0, 1e-12);  // y = closing
    // Closing along a face edge; width = the face side along it.
    const double du = std::abs(h.closing.dot(f.u));
    const double dv = std::abs(h.closing.dot(f.v));
    EXPECT_NEAR(std::max(du, dv), 1.0, 1e-12);
    EXPECT_NEAR(h.object_width, du > 0.5 ? f.dimensions(0) : f.dimensions(1), 1e-12);
  }
  EXPECT_EQ(seen.size(), 24u);
  // The four orientations of one face are 90 degrees apart about the approach.
  for (int o = 0; o < 4; ++o) {
    EXPECT_NEAR(hs[static_cast<size_t>(o)].closing.dot(hs[static_cast<size_t>((o + 1) % 4)].closing), 0.0,
                1e-12);
    EXPECT_NEAR(hs[static_cast<size_t>(o)].closing.dot(hs[static_cast<size_t>((o + 2) % 4)].closing), -1.0,
                1e-12);
  }
}

TEST(Hypotheses, PowerAndPinchExecutionParameters) {
  GripperModel g;
  const Box b = test::make_box(0, Vector3d(0.5, 0.0, 0.05), Vector3d(0.05, 0.04, 0.1));
  const int top = face_along(b, Vector3d::UnitZ());
  const auto power = make_hypothesis(b, top, 0, GraspType::kPower, g);
  const auto pinch = make_hypothesis(b, top, 0, GraspType::kPinch, g);
  const Face& f = b.faces[static_cast<size_t>(top)];
  // Power: palm contact depth minus the back-up; approach until contact.
  EXPECT_NEAR(power.grasp_depth, g.finger_length - 0.5 * g.pad_length - g.power_backoff, 1e-12);
  EXPECT_TRUE(power.execution.approach_until_contact);
  EXPECT_NEAR(power.execution.backoff, g.power_backoff, 1e-12);
  // Pinch: box-centre depth (0.05) clamped to the palm depth (0.03).
  EXPECT_NEAR(pinch.grasp_depth, std::min(0.05, g.finger_length - 0.5 * g.pad_length), 1e-12);
  EXPECT_FALSE(pinch.execution.approach_until_contact);
  const Box flat = test::make_box(0, Vector3d(0.5, 0.0, 0.01), Vector3d(0.05, 0.04, 0.02));
  EXPECT_NEAR(make_hypothesis(flat, top, 0, GraspType::kPinch, g).grasp_depth, 0.01, 1e-12);
  // Poses: grasp below the face along the approach, pre-grasp outside it.
  EXPECT_NEAR((power.grasp.translation() - (f.center + power.grasp_depth * power.approach)).norm(), 0.0,
              1e-12);
  EXPECT_NEAR((power.pregrasp.translation() - (f.center - g.pregrasp_distance * power.approach)).norm(), 0.0,
              1e-12);
  EXPECT_NEAR(power.execution.approach_distance, g.pregrasp_distance + power.grasp_depth, 1e-12);
  EXPECT_TRUE(power.pregrasp.linear().isApprox(power.grasp.linear()));
  // Opening: width + clearance, capped by the aperture.
  EXPECT_NEAR(power.opening_width, std::min(g.max_aperture, power.object_width + g.opening_clearance), 1e-12);
}

TEST(Hypotheses, JawContactsLieOnTheFacesPerpendicularToTheClosingDirection) {
  GripperModel g;
  const Box b = test::make_box(0, Vector3d(0.5, 0.0, 0.05), Vector3d(0.05, 0.04, 0.1));
  const int top = face_along(b, Vector3d::UnitZ());
  for (int o = 0; o < 4; ++o) {
    const auto h = make_hypothesis(b, top, o, GraspType::kPower, g);
    const auto c = jaw_contacts(h, b, g);
    ASSERT_EQ(c.size(), 4u);
    for (const auto& k : c) {
      const Vector3d local = k.position - b.center;
      EXPECT_NEAR(std::abs(local.dot(h.closing)), 0.5 * h.object_width, 1e-12);  // on a jaw face
      EXPECT_NEAR(std::abs(k.normal.dot(h.closing)), 1.0, 1e-12);
      EXPECT_LT(k.normal.dot(local), 0.0);                     // inward
      EXPECT_LE(k.position.z(), b.center.z() + 0.05 + 1e-12);  // inside the box's height
    }
    const auto q = quality::evaluate_grasp(c, object_frame(test::make_tree({b})));
    EXPECT_TRUE(q.force_closure) << q.diagnosis;
  }
  // A pad that misses the box gives no contacts.
  auto h = make_hypothesis(b, top, 0, GraspType::kPower, g);
  h.grasp_depth = -0.05;
  EXPECT_TRUE(jaw_contacts(h, b, g).empty());
}
