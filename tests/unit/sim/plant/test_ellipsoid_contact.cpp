// Nearest point on an ellipsoid (sim/plant/ellipsoid_nearest.hpp) and the plant's fingertip contact with
// ellipsoid parts. Regression for the explore-duck plant fault: Simbody 3.7's Ellipsoid::findNearestPoint
// threw for points near the duck's beak, and the integrator gave up ("Unable to advance time").
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/plant/ellipsoid_nearest.hpp"
#include "sim/plant/objects.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim {
namespace {

const Eigen::Vector3d kDuckBody(0.045, 0.032, 0.028);
const Eigen::Vector3d kDuckBeak(0.014, 0.009, 0.005);
const Eigen::Vector3d kReceiverCup(0.032, 0.03, 0.022);
// Fingertip centre in the beak's frame at the explore-duck fault (t = 18.137 s): Simbody threw here.
const Eigen::Vector3d kBeakFaultPoint(0.0062225171001335173, 0.010068664742041182, -0.016667010227960855);

double surface_residual(const Eigen::Vector3d& a, const Eigen::Vector3d& x) {
  return x.cwiseQuotient(a).squaredNorm() - 1;
}

// Smallest distance from p to a dense parametric sampling of the surface (brute force reference).
double sampled_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& p) {
  double best = INFINITY;
  constexpr int n = 400;
  for (int i = 0; i <= n; ++i) {
    const double th = M_PI * i / n;
    for (int j = 0; j < 2 * n; ++j) {
      const double ph = M_PI * j / n;
      const Eigen::Vector3d x(a.x() * std::sin(th) * std::cos(ph), a.y() * std::sin(th) * std::sin(ph),
                              a.z() * std::cos(th));
      best = std::min(best, (x - p).norm());
    }
  }
  return best;
}

void expect_nearest(const Eigen::Vector3d& a, const Eigen::Vector3d& p, bool brute_force) {
  const EllipsoidNearest e = nearest_point_on_ellipsoid(a, p);
  ASSERT_TRUE(e.point.allFinite() && e.normal.allFinite()) << p.transpose();
  EXPECT_NEAR(surface_residual(a, e.point), 0, 1e-9) << p.transpose();
  EXPECT_NEAR(e.normal.norm(), 1, 1e-12);
  const bool inside = p.cwiseQuotient(a).squaredNorm() < 1;
  EXPECT_EQ(e.inside, inside) << p.transpose();
  // Stationarity: p - x lies along the normal, outwards for outside points, inwards for inside ones.
  const Eigen::Vector3d d = p - e.point;
  if (d.norm() > 1e-9) {
    EXPECT_GT(std::abs(d.normalized().dot(e.normal)), 1 - 1e-6) << p.transpose();
    EXPECT_EQ(d.dot(e.normal) > 0, !inside) << p.transpose();
  }
  if (brute_force) {
    EXPECT_LE(d.norm(), sampled_distance(a, p) + 1e-9) << p.transpose();
  }
}

TEST(EllipsoidNearest, PointWhereSimbodyThrewGivesTheNearestSurfacePoint) {
  expect_nearest(kDuckBeak, kBeakFaultPoint, true);
}

TEST(EllipsoidNearest, RandomPointsInsideAndOutsideAreOnTheSurfaceAndNoFartherThanASampledSurface) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (const Eigen::Vector3d& a : {kDuckBody, kDuckBeak, kReceiverCup}) {
    int inside = 0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d p = Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(a);
      if (p.cwiseQuotient(a).squaredNorm() < 1) ++inside;
      expect_nearest(a, p, k < 20);
    }
    EXPECT_GT(inside, 50);  // both cases are covered
  }
}

TEST(EllipsoidNearest, CentreAndSymmetryPlanesAreHandled) {
  // The centre: the nearest points are the ends of the smallest axis.
  const EllipsoidNearest c = nearest_point_on_ellipsoid(kDuckBody, Eigen::Vector3d::Zero());
  EXPECT_NEAR(std::abs(c.point.z()), kDuckBody.z(), 1e-12);
  EXPECT_TRUE(c.inside);
  // On an axis outside: the axis end, normal along the axis.
  const EllipsoidNearest x = nearest_point_on_ellipsoid(kDuckBody, Eigen::Vector3d(0.1, 0, 0));
  EXPECT_NEAR((x.point - Eigen::Vector3d(kDuckBody.x(), 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(x.normal.x(), 1, 1e-12);
  // Inside, on the plane z = 0 of the smallest axis, near the long end: nearest is off that plane.
  expect_nearest(kDuckBody, Eigen::Vector3d(0.04, 0, 0), true);
  expect_nearest(kDuckBody, Eigen::Vector3d(0.0, 0.001, 0), true);
  expect_nearest(kDuckBody, Eigen::Vector3d(-0.03, 0, -0.0), true);
}

// A fixed 10 g ellipsoid of the duck's beak shape at the origin.
ObjectConfig fixed_beak() {
  ObjectConfig beak;
  beak.name = "beak";
  ShapeConfig part;
  part.kind = ShapeKind::kEllipsoid;
  part.size = kDuckBeak;
  beak.parts = {part};
  beak.mass_kg = 0.01;
  beak.fixed = true;
  beak.pose = Eigen::Isometry3d::Identity();
  return beak;
}

// A hand plant with a fixed beak-shaped ellipsoid placed so that the middle fingertip's centre sits where
// Simbody's query threw (the failing explore-duck configuration): the plant must step and feel it.
TEST(EllipsoidContact, FingertipWhereSimbodysQueryThrewStepsWithoutAPlantFault) {
  PlantConfig c;
  c.tool = ToolKind::kHand;
  const Eigen::Vector3d tip = Plant(c).fingertip_pose(1).translation();
  ObjectConfig beak = fixed_beak();
  beak.pose.translation() = tip - kBeakFaultPoint;
  c.objects.push_back(beak);
  Plant plant(c);
  for (int k = 0; k < 200; ++k) ASSERT_EQ(plant.step(1e-3), Status::kOk) << plant.fault_reason();
  // The tip sphere (14 mm) overlaps the beak by 0.1 mm there, as in the run.
  const double depth =
      c.hand.fingertip_radius_m -
      (kBeakFaultPoint - nearest_point_on_ellipsoid(kDuckBeak, kBeakFaultPoint).point).norm();
  ASSERT_GT(depth, 0.0);
  const TactileReading t = plant.fingertip_tactile(1);
  EXPECT_TRUE(t.contact);
  EXPECT_GT(t.normal_force_n, 0.0);
}

// The same small ellipsoid 1 mm into the fingertip: a contact with the force and normal of the surface.
TEST(EllipsoidContact, FingertipPressedOnAnEllipsoidFeelsItAlongTheSurfaceNormal) {
  PlantConfig c;
  c.tool = ToolKind::kHand;
  const Eigen::Isometry3d tip = Plant(c).fingertip_pose(1);
  const double r = c.hand.fingertip_radius_m;
  ObjectConfig beak = fixed_beak();
  // The beak's top (z = +c) 1 mm into the bottom of the tip sphere.
  beak.pose.translation() = tip.translation() - Eigen::Vector3d(0, 0, r - 0.001 + kDuckBeak.z());
  c.objects.push_back(beak);
  Plant plant(c);
  for (int k = 0; k < 300; ++k) ASSERT_EQ(plant.step(1e-3), Status::kOk) << plant.fault_reason();
  const TactileReading t = plant.fingertip_tactile(1);
  ASSERT_TRUE(t.contact);
  EXPECT_GT(t.normal_force_n, 0.05);
  EXPECT_LT(t.normal_force_n, 20.0);
  const Eigen::Vector3d down_in_tip =
      plant.fingertip_pose(1).linear().transpose() * Eigen::Vector3d(0, 0, -1);
  EXPECT_GT(t.location.normalized().dot(down_in_tip), 0.95);
}

}  // namespace
}  // namespace gk::sim

namespace gk::sim {
namespace {

// The explore-duck fault as a plant scene: the built-in duck (fixed, then released) under the hand while
// every finger sweeps, so the tips and links pass around the beak, head and body for 1.5 s. Before the
// ellipsoid query was ours this faulted ("Unable to advance time").
TEST(EllipsoidContact, FingersSweepingOverTheDuckFixedThenReleasedNeverFaultThePlant) {
  PlantConfig c;
  c.tool = ToolKind::kHand;
  const double r = c.hand.fingertip_radius_m;
  const Eigen::Vector3d tip = Plant(c).fingertip_pose(1).translation();
  // The beak's top (object frame x 0.045, z 0.071) 2 mm into the bottom of the middle fingertip.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = tip - Eigen::Vector3d(0.045, 0.0, 0.071 + r - 0.002);
  ObjectConfig duck = make_builtin_object(BuiltinObject::kDuck, pose);
  duck.fixed = true;
  c.objects.push_back(duck);
  c.table.top_z = pose.translation().z();
  Plant plant(c);
  int touching_ticks = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 1e-3;
    for (int i = 0; i < Plant::kHandJoints; ++i) {
      JointServo s = plant.suggest_hand_joint_servo(i, 8.0, 1.0);
      s.q_target =
          c.hand.initial_q[static_cast<std::size_t>(i)] + 0.35 * std::sin(2 * M_PI * 1.5 * t + 0.7 * i);
      plant.set_hand_joint_servo(i, s);
    }
    if (k == 1000) {
      ASSERT_EQ(plant.set_object_fixed("duck", false), Status::kOk);
    }
    ASSERT_EQ(plant.step(1e-3), Status::kOk) << "at " << t << " s: " << plant.fault_reason();
    bool touching = false;
    for (int f = 0; f < 4; ++f) touching = touching || plant.fingertip_tactile(f).contact;
    if (touching) ++touching_ticks;
  }
  EXPECT_GT(touching_ticks, 100);  // the sweep does touch the duck
}

}  // namespace
}  // namespace gk::sim
