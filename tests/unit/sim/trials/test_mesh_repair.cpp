// Mesh repair: holes filled, duplicates merged, decimation to the budget keeping the shape, normalisation,
// and the PLY the plant loads back.
#include "sim/trials/mesh_repair.hpp"

#include <gtest/gtest.h>

#include "sim/plant/mesh_file.hpp"
#include "tests/unit/sim/trials/object_files.hpp"

namespace gk::sim {
namespace {

TEST(MeshRepair, FillsAHoleAndMergesDuplicateVertices) {
  SurfaceMesh open = make_box_mesh(Eigen::Vector3d(0.1, 0.08, 0.06), 0.02);
  open.faces.erase(open.faces.begin() + 5);
  // Every face gets its own copy of its vertices (a triangle soup).
  SurfaceMesh soup;
  for (const auto& f : open.faces) {
    const int base = static_cast<int>(soup.vertices.size());
    for (const int i : f) soup.vertices.push_back(open.vertices[static_cast<std::size_t>(i)]);
    soup.faces.push_back({base, base + 1, base + 2});
  }
  ASSERT_NE(check_closed_mesh(soup), "");
  MeshRepairOptions opt;
  opt.max_faces = 0;
  const MeshRepairResult r = repair_mesh(soup, opt);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.holes_filled, 1u);
  EXPECT_EQ(r.duplicate_vertices, soup.vertices.size() - open.vertices.size());
  EXPECT_EQ(check_closed_mesh(r.mesh), "");
  EXPECT_NEAR(compute_mass_properties(r.mesh).volume, 0.1 * 0.08 * 0.06, 1e-9);  // outward, flat patch
  // Without filling, the hole is an error.
  opt.fill_holes = false;
  EXPECT_EQ(repair_mesh(soup, opt).error, "the mesh has holes (fill them)");
}

TEST(MeshRepair, DecimatesToTheBudgetAndKeepsTheShape) {
  const SurfaceMesh fine = make_ellipsoid_mesh(Eigen::Vector3d(0.06, 0.04, 0.03), 96);
  ASSERT_GT(fine.faces.size(), kMeshTriangleBudget);
  MeshRepairOptions opt;
  opt.max_faces = 1000;
  const MeshRepairResult r = repair_mesh(fine, opt);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_LE(r.faces_out, 1000u);
  EXPECT_GT(r.faces_out, 700u);
  EXPECT_EQ(check_closed_mesh(r.mesh), "");
  const double v0 = compute_mass_properties(fine).volume;
  EXPECT_NEAR(compute_mass_properties(r.mesh).volume, v0, 0.03 * v0);
  // Even triangles: no edge longer than the plant's 20 mm support-point spacing, so no face is split.
  EXPECT_EQ(refine_mesh(r.mesh, 0.02).faces.size(), r.mesh.faces.size());
  // Normalised: footprint centred, on z = 0 (max_faces keeps the file's scale when size_m is 0).
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : r.mesh.vertices) box.extend(v);
  EXPECT_NEAR(box.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(box.center().x(), 0.0, 1e-9);
  EXPECT_NEAR(box.sizes().x(), 0.12, 0.002);
}

TEST(MeshRepair, UpAxisAndSizeAndThePlyRoundTrip) {
  const SurfaceMesh box = make_box_mesh(Eigen::Vector3d(1.0, 3.0, 2.0), 0.5);  // y is the long, "up" side
  MeshRepairOptions opt;
  opt.up = UpAxis::kY;
  opt.size_m = 0.15;
  const MeshRepairResult r = repair_mesh(box, opt);
  ASSERT_TRUE(r.ok()) << r.error;
  Eigen::AlignedBox3d b;
  for (const Eigen::Vector3d& v : r.mesh.vertices) b.extend(v);
  EXPECT_NEAR(b.sizes().z(), 0.15, 1e-9);  // the file's y is now z
  EXPECT_NEAR(b.sizes().y(), 0.1, 1e-9);
  test::ScratchDir dir;
  const std::string ply = dir.path() + "/box.ply";
  ASSERT_EQ(write_ply(r.mesh, ply), "");
  const MeshLoadResult back = load_mesh_file(ply);
  ASSERT_TRUE(back.ok()) << back.error;
  EXPECT_EQ(back.mesh.faces.size(), r.mesh.faces.size());
  EXPECT_NEAR(compute_mass_properties(back.mesh).volume, compute_mass_properties(r.mesh).volume, 1e-9);
  EXPECT_EQ(write_ply(r.mesh, dir.path() + "/no/such/dir/x.ply"), "cannot open for writing");
  // A first x of -0.04 (float bytes 0a d7 23 bd) starts the data with a newline byte.
  const SurfaceMesh cube = make_box_mesh(Eigen::Vector3d(0.08, 0.08, 0.08));
  ASSERT_EQ(cube.vertices[0].x(), -0.04);
  ASSERT_EQ(write_ply(cube, dir.path() + "/cube.ply"), "");
  const MeshLoadResult cube_back = load_mesh_file(dir.path() + "/cube.ply");
  ASSERT_TRUE(cube_back.ok()) << cube_back.error;
  EXPECT_NEAR(compute_mass_properties(cube_back.mesh).volume, 0.08 * 0.08 * 0.08, 1e-9);
  EXPECT_EQ(load_object(ply).id, "box");
}

}  // namespace
}  // namespace gk::sim
