#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/plant/mesh_file.hpp"
#include "sim/plant/objects.hpp"
#include "sim/plant/surface_mesh.hpp"

namespace gk::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(SurfaceMesh, PrimitivesAreClosedWithTheRightVolume) {
  const SurfaceMesh box = make_box_mesh(Eigen::Vector3d(0.1, 0.2, 0.3), 0.04);
  EXPECT_EQ(check_closed_mesh(box), "");
  EXPECT_NEAR(compute_mass_properties(box).volume, 0.006, 1e-12);
  EXPECT_GT(box.faces.size(), 12u);  // subdivided

  const SurfaceMesh cyl = make_cylinder_mesh(0.03, 0.1, 0.005);
  EXPECT_EQ(check_closed_mesh(cyl), "");
  EXPECT_NEAR(compute_mass_properties(cyl).volume, kPi * 0.03 * 0.03 * 0.1, 0.01 * kPi * 0.03 * 0.03 * 0.1);

  const SurfaceMesh ell = make_ellipsoid_mesh(Eigen::Vector3d(0.02, 0.03, 0.04), 48);
  EXPECT_EQ(check_closed_mesh(ell), "");
  const double v_ell = 4.0 / 3.0 * kPi * 0.02 * 0.03 * 0.04;
  EXPECT_NEAR(compute_mass_properties(ell).volume, v_ell, 0.01 * v_ell);

  const SurfaceMesh torus = make_torus_arc_mesh(0.03, 0.007, kPi, 48, 24);
  EXPECT_EQ(check_closed_mesh(torus), "");
  const double v_half_torus = kPi * 0.007 * 0.007 * kPi * 0.03;  // tube area x centre-line length
  EXPECT_NEAR(compute_mass_properties(torus).volume, v_half_torus, 0.02 * v_half_torus);
}

TEST(SurfaceMesh, MassPropertiesOfABoxMatchTheClosedForm) {
  const SurfaceMesh box = make_box_mesh(Eigen::Vector3d(0.1, 0.2, 0.3));
  SurfaceMesh moved;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1, 2, 3);
  moved.append(box, pose);
  const MeshMassProperties mp = compute_mass_properties(moved);
  EXPECT_LT((mp.centroid - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_NEAR(mp.unit_inertia(0, 0), (0.04 + 0.09) / 12, 1e-12);
  EXPECT_NEAR(mp.unit_inertia(1, 1), (0.01 + 0.09) / 12, 1e-12);
  EXPECT_NEAR(mp.unit_inertia(2, 2), (0.01 + 0.04) / 12, 1e-12);
  EXPECT_NEAR(mp.unit_inertia(0, 1), 0.0, 1e-12);
}

TEST(SurfaceMesh, RefinementKeepsTheSurfaceClosedAndItsVolume) {
  const SurfaceMesh box = make_box_mesh(Eigen::Vector3d(0.08, 0.04, 0.03));  // 12 large triangles
  const SurfaceMesh fine = refine_mesh(box, 0.012);
  EXPECT_EQ(check_closed_mesh(fine), "");
  EXPECT_GE(fine.faces.size(), 12u * 64u);
  EXPECT_NEAR(compute_mass_properties(fine).volume, compute_mass_properties(box).volume, 1e-15);
  EXPECT_EQ(refine_mesh(box, 0.001, 100).faces.size(), 48u);  // face budget respected
}

TEST(SurfaceMesh, OpenAndInsideOutMeshesAreReported) {
  SurfaceMesh box = make_box_mesh(Eigen::Vector3d(0.1, 0.1, 0.1));
  SurfaceMesh open = box;
  open.faces.pop_back();
  EXPECT_NE(check_closed_mesh(open).find("not a closed"), std::string::npos);
  flip_faces(box);
  EXPECT_LT(compute_mass_properties(box).volume, 0);
  EXPECT_EQ(check_closed_mesh(box), "");  // still closed, only inside out
}

TEST(BuiltinObjects, NamesRoundTripAndSurfacesAreClosed) {
  const auto& names = builtin_object_names();
  ASSERT_EQ(names.size(), 7u);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto kind = builtin_object_from_name(names[i]);
    ASSERT_TRUE(kind.has_value()) << names[i];
    EXPECT_EQ(static_cast<std::size_t>(*kind), i);
    const ObjectConfig o = make_builtin_object(*kind);
    EXPECT_EQ(o.name, names[i]);
    EXPECT_FALSE(o.parts.empty());
    EXPECT_GT(o.mass_kg, 0);
  }
  EXPECT_FALSE(builtin_object_from_name("teapot").has_value());
  // The gripper (69 mm stroke) must fit across the box's thin side and across the salt cylinder.
  const ObjectConfig zwieback = make_builtin_object(BuiltinObject::kZwiebackBox);
  EXPECT_LT(zwieback.parts[0].size.minCoeff(), 0.069);
  const ObjectConfig salt = make_builtin_object(BuiltinObject::kSaltCylinder);
  EXPECT_LT(2 * salt.parts[0].size.x(), 0.069);
}

class MeshFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("gk_mesh_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::filesystem::path dir_;
};

// A unit tetrahedron, outward faces.
constexpr const char* kTetraObj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST_F(MeshFileTest, LoadsAnObjScaledToMetres) {
  const MeshLoadResult r = load_mesh_file(write("tetra.obj", kTetraObj), 0.01);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mesh.vertices.size(), 4u);
  EXPECT_EQ(r.mesh.faces.size(), 4u);
  EXPECT_NEAR(compute_mass_properties(r.mesh).volume, 1e-6 / 6, 1e-15);
}

TEST_F(MeshFileTest, LoadsAnAsciiStlAndFixesAnInsideOutSurface) {
  // Same tetrahedron with every face reversed.
  const std::string stl =
      "solid t\n"
      "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
      "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 1 0 0\nendloop\nendfacet\n"
      "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "facet normal 0 0 0\nouter loop\nvertex 1 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n"
      "endsolid t\n";
  const MeshLoadResult r = load_mesh_file(write("tetra.stl", stl));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_NEAR(compute_mass_properties(r.mesh).volume, 1.0 / 6, 1e-12);
}

TEST_F(MeshFileTest, ErrorsAreOneLineNamingTheFileAndReason) {
  const std::string missing = (dir_ / "nope.obj").string();
  const MeshLoadResult a = load_mesh_file(missing);
  EXPECT_FALSE(a.ok());
  EXPECT_EQ(a.error, "mesh '" + missing + "': file not found");

  const std::string garbage = write("garbage.ply", "ply\nformat ascii 1.0\nelement vertex banana\n");
  const MeshLoadResult b = load_mesh_file(garbage);
  EXPECT_FALSE(b.ok());
  EXPECT_EQ(b.error.rfind("mesh '" + garbage + "': ", 0), 0u) << b.error;
  EXPECT_EQ(b.error.find('\n'), std::string::npos);

  // Three faces of the tetrahedron: not closed.
  const std::string open =
      write("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
  const MeshLoadResult c = load_mesh_file(open);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.error.find("not a closed"), std::string::npos) << c.error;
  EXPECT_EQ(c.error.rfind("mesh '" + open + "': ", 0), 0u);

  const MeshLoadResult d = load_mesh_file(write("tetra.obj", kTetraObj), -1);
  EXPECT_FALSE(d.ok());
  EXPECT_NE(d.error.find("scale"), std::string::npos);
}

}  // namespace
}  // namespace gk::sim
