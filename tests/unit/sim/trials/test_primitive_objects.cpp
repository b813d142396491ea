// Procedural primitives: deterministic for a seed, sized and proportioned as asked, concave kinds built of
// the parts they promise.
#include "sim/trials/primitive_objects.hpp"

#include <gtest/gtest.h>

namespace gk::sim {
namespace {

bool same_parts(const ObjectConfig& a, const ObjectConfig& b) {
  if (a.parts.size() != b.parts.size()) return false;
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    if (a.parts[i].kind != b.parts[i].kind || a.parts[i].size != b.parts[i].size ||
        !a.parts[i].pose.isApprox(b.parts[i].pose, 0.0))
      return false;
  }
  return a.mass_kg == b.mass_kg;
}

TEST(PrimitiveObjects, SameSeedSameObjectOtherSeedOtherProportions) {
  for (const PrimitiveKind k : kPrimitiveKinds) {
    SCOPED_TRACE(to_string(k));
    const ObjectSpec a = make_primitive(k, 1.5, 0.12, 0.6, 7);
    const ObjectSpec b = make_primitive(k, 1.5, 0.12, 0.6, 7);
    const ObjectSpec c = make_primitive(k, 1.5, 0.12, 0.6, 8);
    EXPECT_TRUE(same_parts(a.config, b.config));
    EXPECT_FALSE(same_parts(a.config, c.config));
    EXPECT_EQ(a.id, std::string(to_string(k)) + "-7");
    EXPECT_EQ(a.source, "<primitive>");
  }
}

TEST(PrimitiveObjects, SizeAspectAndMassFollowTheArguments) {
  ObjectDefaults d;
  d.density_kg_m3 = 1000;
  d.friction = 0.9;
  for (const PrimitiveKind k : kPrimitiveKinds) {
    for (const double aspect : {0.4, 1.0, 2.5}) {
      SCOPED_TRACE(std::string(to_string(k)) + " aspect " + std::to_string(aspect));
      const ObjectSpec s = make_primitive(k, aspect, 0.15, 0.5, 3, d);
      const Eigen::Vector3d size = object_bounds(s.config).sizes();
      EXPECT_NEAR(s.size_m, 0.15, 0.15 * 0.03);  // a cup's wall corners reach 2 % beyond the rim
      EXPECT_NEAR(size.z() / size.x(), aspect, 0.35 * aspect);  // +-15 % on width and height each
      EXPECT_NEAR(object_bounds(s.config).min().z(), 0.0, 1e-12);
      EXPECT_NEAR(s.config.mass_kg, 1000 * object_volume(s.config), 1e-12);
      EXPECT_DOUBLE_EQ(s.friction, 0.9);
    }
  }
}

TEST(PrimitiveObjects, ConcaveKindsAreMadeOfBoxesAndConcavityThinsTheirWalls) {
  EXPECT_EQ(make_primitive(PrimitiveKind::kBox, 1, 0.1, 0.5, 1).config.parts.size(), 1u);
  EXPECT_EQ(make_primitive(PrimitiveKind::kL, 1, 0.1, 0.5, 1).config.parts.size(), 2u);
  EXPECT_EQ(make_primitive(PrimitiveKind::kU, 1, 0.1, 0.5, 1).config.parts.size(), 3u);
  const ObjectSpec cup = make_primitive(PrimitiveKind::kCup, 1, 0.1, 0.5, 1);
  ASSERT_EQ(cup.config.parts.size(), 17u);  // base disc + 16 wall boxes
  EXPECT_EQ(cup.config.parts[0].kind, ShapeKind::kCylinder);
  for (std::size_t i = 1; i < cup.config.parts.size(); ++i)
    EXPECT_EQ(cup.config.parts[i].kind, ShapeKind::kBox);
  for (const PrimitiveKind k : {PrimitiveKind::kL, PrimitiveKind::kU, PrimitiveKind::kCup}) {
    SCOPED_TRACE(to_string(k));
    const double thick = object_volume(make_primitive(k, 1, 0.1, 0.1, 1).config);
    const double thin = object_volume(make_primitive(k, 1, 0.1, 0.9, 1).config);
    EXPECT_LT(thin, 0.6 * thick);
  }
  // Seed 0: the nominal proportions (a box 0.725 as deep as wide).
  const Eigen::Vector3d nominal =
      object_bounds(make_primitive(PrimitiveKind::kBox, 1, 0.1, 0, 0).config).sizes();
  EXPECT_NEAR(nominal.y() / nominal.x(), 0.725, 1e-12);
}

}  // namespace
}  // namespace gk::sim
