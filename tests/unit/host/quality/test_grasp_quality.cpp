// Grasp-wrench-space quality: force closure on a cube, independent brute-force epsilon, monotonicity,
// invariances and degenerate contact sets.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "host/quality/grasp_quality.hpp"

namespace q = gk::host::quality;
using Eigen::Vector3d;

namespace {

// Unit cube [-h, h]^3 centred at the origin; contact on a face at in-plane offset, normal inward.
q::Contact on_face(const Vector3d& outward, const Vector3d& offset, double mu, double h = 0.05) {
  return {outward * h + offset, -outward, mu};
}

q::ObjectFrame cube_frame(double h = 0.05) {
  return {Vector3d::Zero(), std::sqrt(3.0) * h};
}

// Two contacts per jaw on opposite x faces, separated by 2a along y (a parallel-jaw grasp).
std::vector<q::Contact> jaw_grasp(double mu, double a = 0.02, double h = 0.05) {
  return {on_face(Vector3d::UnitX(), Vector3d(0, a, 0), mu, h),
          on_face(Vector3d::UnitX(), Vector3d(0, -a, 0), mu, h),
          on_face(-Vector3d::UnitX(), Vector3d(0, a, 0), mu, h),
          on_face(-Vector3d::UnitX(), Vector3d(0, -a, 0), mu, h)};
}

// Three contacts at face centres: +x, -x, +y.
std::vector<q::Contact> three_finger(double mu, double h = 0.05) {
  return {on_face(Vector3d::UnitX(), Vector3d::Zero(), mu, h),
          on_face(-Vector3d::UnitX(), Vector3d::Zero(), mu, h),
          on_face(Vector3d::UnitY(), Vector3d::Zero(), mu, h)};
}

// Independent epsilon: enumerate every 6-subset of the wrenches, keep the hyperplanes through them that
// have all points on one side (the supporting hyperplanes = hull facets), and take the smallest distance
// from the origin; 0 if the origin is on the wrong side of any of them. O(C(N,6) N), no qhull.
double brute_force_epsilon(const std::vector<q::Wrench>& w) {
  const int n = static_cast<int>(w.size());
  double best = std::numeric_limits<double>::infinity();
  int idx[6];
  bool any = false;
  std::function<void(int, int)> rec = [&](int start, int depth) {
    if (depth == 6) {
      Eigen::Matrix<double, 6, 7> a;
      for (int r = 0; r < 6; ++r) {
        a.block<1, 6>(r, 0) = w[static_cast<size_t>(idx[r])].transpose();
        a(r, 6) = 1.0;
      }
      Eigen::FullPivLU<Eigen::Matrix<double, 6, 7>> lu(a);
      lu.setThreshold(1e-10);
      if (lu.rank() != 6) return;
      Eigen::Matrix<double, 7, 1> h = lu.kernel().col(0);
      const double norm = h.head<6>().norm();
      if (norm < 1e-12) return;
      h /= norm;
      int pos = 0, neg = 0;
      for (const auto& p : w) {
        const double s = h.head<6>().dot(p) + h[6];
        if (s > 1e-9) ++pos;
        if (s < -1e-9) ++neg;
      }
      if (pos > 0 && neg > 0) return;
      if (pos > 0) h = -h;  // orient: all points at n.x + d <= 0
      any = true;
      best = std::min(best, -h[6]);
      return;
    }
    for (int i = start; i < n; ++i) {
      idx[depth] = i;
      rec(i + 1, depth + 1);
    }
  };
  rec(0, 0);
  if (!any) return 0.0;
  return best > 0.0 ? best : 0.0;
}

}  // namespace

TEST(GraspQuality, ConeEdgesHaveUnitNormalComponentAndFrictionAngle) {
  std::vector<Vector3d> edges;
  ASSERT_TRUE(q::friction_cone_edges({Vector3d::Zero(), Vector3d(0, 0, 2), 0.4}, 8, edges));
  ASSERT_EQ(edges.size(), 8u);
  for (const auto& f : edges) {
    EXPECT_NEAR(f.z(), 1.0, 1e-12);
    EXPECT_NEAR(f.head<2>().norm(), 0.4, 1e-12);
  }
  ASSERT_TRUE(q::friction_cone_edges({Vector3d::Zero(), Vector3d::UnitX(), 0.0}, 8, edges));
  EXPECT_EQ(edges.size(), 1u);
  EXPECT_FALSE(q::friction_cone_edges({Vector3d::Zero(), Vector3d::Zero(), 0.4}, 8, edges));
  EXPECT_FALSE(q::friction_cone_edges({Vector3d::Zero(), Vector3d::UnitX(), -0.1}, 8, edges));
}

TEST(GraspQuality, TwoAntipodalPointContactsAreNotForceClosure) {
  // Hard point contacts cannot resist torsion about the line through them: the wrench set is flat.
  const std::vector<q::Contact> c = {on_face(Vector3d::UnitX(), Vector3d::Zero(), 1.0),
                                     on_face(-Vector3d::UnitX(), Vector3d::Zero(), 1.0)};
  const auto g = q::evaluate_grasp(c, cube_frame());
  EXPECT_FALSE(g.force_closure);
  EXPECT_EQ(g.epsilon, 0.0);
  EXPECT_EQ(g.volume, 0.0);
  EXPECT_EQ(g.wrench_rank, 5);
}

TEST(GraspQuality, ThreeAndFourContactCubeGraspsAreForceClosure) {
  const auto g3 = q::evaluate_grasp(three_finger(0.5), cube_frame());
  EXPECT_TRUE(g3.force_closure) << g3.diagnosis;
  EXPECT_GT(g3.volume, 0.0);
  const auto g4 = q::evaluate_grasp(jaw_grasp(0.5), cube_frame());
  EXPECT_TRUE(g4.force_closure) << g4.diagnosis;
  EXPECT_EQ(g4.contacts_used, 4);
  EXPECT_EQ(g4.wrench_count, 32);
  EXPECT_EQ(g4.wrench_rank, 6);
  // Frictionless jaws cannot resist a force along the jaw faces.
  EXPECT_FALSE(q::evaluate_grasp(jaw_grasp(0.0), cube_frame()).force_closure);
}

TEST(GraspQuality, EpsilonMatchesBruteForceFacetEnumeration) {
  struct Case {
    std::vector<q::Contact> contacts;
    int edges;
  };
  const std::vector<Case> cases = {{jaw_grasp(0.5), 4},
                                   {jaw_grasp(0.3, 0.04), 4},
                                   {three_finger(0.5), 6},
                                   {three_finger(0.8), 4},
                                   {jaw_grasp(0.6), 5}};
  for (const auto& cs : cases) {
    q::QualityParams p;
    p.cone_edges = cs.edges;
    const auto w = q::primitive_wrenches(cs.contacts, cube_frame(), p);
    const double reference = brute_force_epsilon(w);
    ASSERT_GT(reference, 0.0);
    for (auto method : {q::HullMethod::kUnmerged, q::HullMethod::kTriangulated, q::HullMethod::kJoggled}) {
      p.hull.method = method;
      const auto g = q::evaluate_grasp(cs.contacts, cube_frame(), p);
      EXPECT_NEAR(g.epsilon, reference, 1e-7) << "edges " << cs.edges << " method " << g.hull_method;
    }
    p.hull.method = q::HullMethod::kAuto;
    p.compute_volume = false;  // the nearest-facet refinement path
    const auto fast = q::evaluate_grasp(cs.contacts, cube_frame(), p);
    EXPECT_NEAR(fast.epsilon, reference, 1e-7) << "edges " << cs.edges << " method " << fast.hull_method;
    EXPECT_EQ(fast.volume, -1.0);
    p.compute_volume = true;
  }
}

TEST(GraspQuality, SymmetricJawGraspClosedForm) {
  // Frictional jaw grasp on a cube, 4 edges aligned with the axes (n = -x: tangents +-y, +-z up to the
  // tangent basis). A pure force along x is resisted only by normal forces: with sum of normal forces
  // <= 1 the hull reaches exactly |fx| = 1 along +-x, so epsilon <= 1.
  q::QualityParams p;
  p.cone_edges = 4;
  const auto g = q::evaluate_grasp(jaw_grasp(0.5), cube_frame(), p);
  EXPECT_LT(g.epsilon, 1.0);
  // And the support value in direction -x (the largest reachable -fx component) equals 1 exactly.
  const auto w = q::primitive_wrenches(jaw_grasp(0.5), cube_frame(), p);
  double support = -1e9;
  for (const auto& x : w) support = std::max(support, -x[0]);
  EXPECT_NEAR(support, 1.0, 1e-12);
}

TEST(GraspQuality, MonotoneInFrictionAndConeEdges) {
  double last = 0.0;
  double last_vol = 0.0;
  for (double mu = 0.1; mu <= 1.2; mu += 0.1) {
    const auto g = q::evaluate_grasp(jaw_grasp(mu), cube_frame());
    EXPECT_GE(g.epsilon, last - 1e-12) << "mu " << mu;
    EXPECT_GT(g.volume, last_vol) << "mu " << mu;
    last = g.epsilon;
    last_vol = g.volume;
  }
  EXPECT_GT(last, 0.0);
  // Nested edge sets (m, 2m, 4m): the hull grows.
  last = 0.0;
  for (int m : {4, 8, 16}) {
    q::QualityParams p;
    p.cone_edges = m;
    const auto g = q::evaluate_grasp(three_finger(0.5), cube_frame(), p);
    EXPECT_GE(g.epsilon, last - 1e-12) << "m " << m;
    last = g.epsilon;
  }
}

TEST(GraspQuality, EpsilonIsScaleInvariantWithTheDefaultTorqueScale) {
  const auto small = q::evaluate_grasp(jaw_grasp(0.5, 0.02, 0.05), cube_frame(0.05));
  const auto big = q::evaluate_grasp(jaw_grasp(0.5, 0.2, 0.5), cube_frame(0.5));
  EXPECT_NEAR(small.epsilon, big.epsilon, 1e-9);
  EXPECT_NEAR(small.volume, big.volume, 1e-9);
  EXPECT_NEAR(small.torque_scale, std::sqrt(3.0) * 0.05, 1e-12);
  // An explicit torque scale overrides the frame radius and changes epsilon.
  q::QualityParams p;
  p.torque_scale = 1.0;
  const auto fixed = q::evaluate_grasp(jaw_grasp(0.5), cube_frame(), p);
  EXPECT_EQ(fixed.torque_scale, 1.0);
  EXPECT_LT(fixed.epsilon, small.epsilon);  // torques are 1/0.087 times smaller: torsion is the bottleneck
}

TEST(GraspQuality, LinfContainsL1) {
  q::QualityParams p;
  p.cone_edges = 4;
  const auto l1 = q::evaluate_grasp(jaw_grasp(0.5), cube_frame(), p);
  p.norm = q::WrenchNorm::kLinf;
  const auto linf = q::evaluate_grasp(jaw_grasp(0.5), cube_frame(), p);
  EXPECT_EQ(linf.wrench_count, 5 * 5 * 5 * 5);
  EXPECT_TRUE(linf.force_closure);
  EXPECT_GE(linf.epsilon, l1.epsilon);
  EXPECT_GT(linf.volume, l1.volume);
  p.max_linf_points = 100;
  const auto refused = q::evaluate_grasp(jaw_grasp(0.5), cube_frame(), p);
  EXPECT_EQ(refused.epsilon, 0.0);
  EXPECT_FALSE(refused.diagnosis.empty());
}

TEST(GraspQuality, DegenerateContactSetsGiveZeroEpsilonAndFiniteVolume) {
  const auto frame = cube_frame();
  // No contacts; one contact; all contacts on one face (same normal); zero normals; NaN position.
  std::vector<std::vector<q::Contact>> cases;
  cases.push_back({});
  cases.push_back({on_face(Vector3d::UnitZ(), Vector3d::Zero(), 0.5)});
  cases.push_back({on_face(Vector3d::UnitZ(), Vector3d(0.02, 0.02, 0), 0.5),
                   on_face(Vector3d::UnitZ(), Vector3d(-0.02, 0.02, 0), 0.5),
                   on_face(Vector3d::UnitZ(), Vector3d(0.0, -0.03, 0), 0.5)});
  cases.push_back({{Vector3d(0.05, 0, 0), Vector3d::Zero(), 0.5},
                   {Vector3d(-0.05, 0, 0), Vector3d::Zero(), 0.5},
                   {Vector3d(0, 0.05, 0), Vector3d::Zero(), 0.5}});
  cases.push_back({{Vector3d(std::nan(""), 0, 0), Vector3d::UnitX(), 0.5}});
  for (const auto& c : cases) {
    const auto g = q::evaluate_grasp(c, frame);
    EXPECT_EQ(g.epsilon, 0.0);
    EXPECT_FALSE(g.force_closure);
    EXPECT_TRUE(std::isfinite(g.volume));
    EXPECT_GE(g.volume, 0.0);
    EXPECT_FALSE(g.diagnosis.empty());
  }
  // One face: every primitive wrench has the same normal-force component, so the L1 set is flat.
  const auto one_face = q::evaluate_grasp(cases[2], frame);
  EXPECT_EQ(one_face.wrench_rank, 5);
  EXPECT_EQ(one_face.volume, 0.0);
  EXPECT_EQ(q::evaluate_grasp(cases[3], frame).contacts_dropped, 3);
}

TEST(GraspQuality, DuplicatedAndInvalidContactsDoNotChangeAValidGrasp) {
  const auto base = q::evaluate_grasp(jaw_grasp(0.5), cube_frame());
  auto c = jaw_grasp(0.5);
  const auto copy = c;
  c.insert(c.end(), copy.begin(), copy.end());
  c.push_back({Vector3d(0, 0, 0.05), Vector3d::Zero(), 0.5});
  const auto dup = q::evaluate_grasp(c, cube_frame());
  EXPECT_EQ(dup.contacts_dropped, 1);
  EXPECT_NEAR(dup.epsilon, base.epsilon, 1e-9);
  EXPECT_NEAR(dup.volume, base.volume, 1e-9);
}

TEST(GraspQuality, ObjectFrameFromPoints) {
  const auto f = q::object_frame_from_points({Vector3d(1, 0, 0), Vector3d(-1, 0, 0), Vector3d(0, 3, 0)});
  EXPECT_NEAR(f.centre.y(), 1.0, 1e-12);
  EXPECT_NEAR(f.radius, 2.0, 1e-12);
  EXPECT_EQ(q::object_frame_from_points({}).radius, 0.0);
}
