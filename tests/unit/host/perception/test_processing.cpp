// Mesh import and sampling, voxel grid, table removal, clustering and the simulated depth view.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "host/perception/cloud_io.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/processing.hpp"
#include "host/perception/random.hpp"
#include "host/perception/synthetic.hpp"
#include "host/perception/view_sampler.hpp"

namespace gk::host {
namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p =
      (std::filesystem::temp_directory_path() / ("gk_proc_" + std::to_string(::getpid()) + "_" + name))
          .string();
  std::ofstream(p) << text;
  return p;
}

// A 2 x 1 x 1 box as OBJ and ASCII STL.
const char* kObj =
    "v -1 -0.5 -0.5\nv 1 -0.5 -0.5\nv 1 0.5 -0.5\nv -1 0.5 -0.5\nv -1 -0.5 0.5\nv 1 -0.5 0.5\nv 1 0.5 0.5\nv "
    "-1 0.5 0.5\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

TEST(MeshSampling, ObjAndStlImportAndAreaWeightedSampling) {
  const auto obj = temp_file("box.obj", kObj);
  const TriangleMesh mesh = read_mesh(obj);
  EXPECT_EQ(mesh.triangles.cols(), 12);
  EXPECT_NEAR(surface_area(mesh), 2 * (2 + 2 + 1), 1e-9);
  const PointCloud pts = sample_surface(mesh, 20000, 7);
  ASSERT_EQ(pts.cols(), 20000);
  // Every sample lies on the surface; the two 1x1 end caps get 2/10 of the samples.
  std::size_t on_caps = 0;
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    const Eigen::Vector3d q = pts.col(i).cwiseAbs();
    EXPECT_NEAR(std::max({q.x() - 1.0, q.y() - 0.5, q.z() - 0.5}), 0.0, 1e-9);
    on_caps += std::abs(q.x() - 1.0) < 1e-9;
  }
  EXPECT_NEAR(static_cast<double>(on_caps) / 20000.0, 0.2, 0.02);
  EXPECT_EQ(sample_surface(mesh, 100, 7), sample_surface(mesh, 100, 7));
  EXPECT_NE(sample_surface(mesh, 100, 7), sample_surface(mesh, 100, 8));

  std::string stl = "solid t\n";
  stl +=
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n "
      "endfacet\n";
  stl += "endsolid t\n";
  const auto stl_path = temp_file("tri.stl", stl);
  LoadOptions lo;
  lo.mesh_samples = 300;
  const LoadedCloud c = load_cloud(stl_path, lo);
  EXPECT_EQ(c.points.cols(), 300);
  EXPECT_NE(c.source.find("mesh stl"), std::string::npos);
  EXPECT_THROW(read_mesh(temp_file("bad.obj", "this is not an obj\n")), InputError);
  std::filesystem::remove(obj);
  std::filesystem::remove(stl_path);
}

TEST(Processing, VoxelDownsampleKeepsOneCentroidPerVoxel) {
  PointCloud grid(3, 1000);
  int k = 0;
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 10; ++y)
      for (int z = 0; z < 10; ++z)
        grid.col(k++) = Eigen::Vector3d(x, y, z) * 0.01 + Eigen::Vector3d::Constant(0.0005);
  const PointCloud d = voxel_downsample(grid, 0.02);
  EXPECT_EQ(d.cols(), 125);
  EXPECT_NEAR(d.col(0).x(), 0.0055, 1e-12);  // centroid of 0.0005 and 0.0105
  EXPECT_THROW(voxel_downsample(grid, 0.0), std::invalid_argument);
}

// A 1 m x 1 m table at z = 0.7 with 1 mm noise, two boxes standing on it.
PointCloud table_scene(std::uint64_t seed) {
  Rng rng(seed);
  PointCloud table(3, 6000);
  for (Eigen::Index i = 0; i < table.cols(); ++i) {
    table.col(i) =
        Eigen::Vector3d(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.7 + 0.001 * rng.normal());
  }
  const PointCloud a = sample_surface(synthetic::box({0.1, 0.1, 0.2}, at(-0.2, 0, 0.8)), 3000, seed + 1);
  const PointCloud b =
      sample_surface(synthetic::cylinder(0.04, 0.12, 32, at(0.2, 0.1, 0.76)), 2000, seed + 2);
  PointCloud all(3, table.cols() + a.cols() + b.cols());
  all << table, a, b;
  return all;
}

TEST(Processing, TableRemovalByRansacAndByGravityThenClustering) {
  const PointCloud scene = table_scene(3);
  for (bool gravity : {false, true}) {
    TableOptions opt;
    opt.distance_threshold = 0.005;
    if (gravity) opt.gravity = Eigen::Vector3d(0, 0, -1);
    const TableRemoval r = remove_table_plane(scene, opt);
    EXPECT_GT(r.table.normal.z(), 0.999) << "gravity " << gravity;
    EXPECT_NEAR(-r.table.offset, 0.7, 0.002);
    EXPECT_GE(r.table_points, 6000u);
    // Objects keep their points except the bottoms standing on the table (about 550 of 5000).
    EXPECT_GT(r.objects.cols(), 4200);
    EXPECT_LT(r.objects.cols(), 4600);
    EXPECT_GT((r.objects.row(2).array() > 0.7 + opt.distance_threshold).count(), r.objects.cols() - 1);
    ClusterOptions co;
    co.tolerance = 0.02;
    co.min_size = 50;
    const auto clusters = euclidean_clusters(r.objects, co);
    ASSERT_EQ(clusters.size(), 2u);
    EXPECT_GE(clusters[0].size(), clusters[1].size());
    const PointCloud first = select(r.objects, clusters[0]);
    EXPECT_NEAR(first.row(0).mean(), -0.2, 0.01);  // the box has more points
  }
}

TEST(Processing, RansacIsDeterministicPerSeedAndRespectsTheAxis) {
  const PointCloud scene = table_scene(5);
  RansacOptions o;
  o.seed = 11;
  const PlaneFit a = fit_plane_ransac(scene, o), b = fit_plane_ransac(scene, o);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.plane.normal, b.plane.normal);
  // Only vertical planes allowed: the table cannot be found, a box side can.
  o.axis = Eigen::Vector3d::UnitX();
  o.distance_threshold = 0.002;
  const PlaneFit side = fit_plane_ransac(scene, o);
  ASSERT_FALSE(side.inliers.empty());
  EXPECT_GT(std::abs(side.plane.normal.x()), std::cos(o.max_angle));
  EXPECT_THROW(fit_plane_ransac(PointCloud(3, 2), o), std::invalid_argument);
}

TEST(Processing, ClustersRespectSizeLimits) {
  const PointCloud a = synthetic::box_volume_points({0.05, 0.05, 0.05}, 400, 1, at(0, 0, 0));
  const PointCloud b = synthetic::box_volume_points({0.05, 0.05, 0.05}, 100, 2, at(0.3, 0, 0));
  PointCloud ab(3, 500);
  ab << a, b;
  ClusterOptions co;
  co.tolerance = 0.02;
  co.min_size = 150;
  const auto c = euclidean_clusters(ab, co);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].size(), 400u);
  EXPECT_EQ(c[0].front(), 0u);
  co.min_size = 1;
  co.max_size = 300;
  EXPECT_EQ(euclidean_clusters(ab, co).size(), 1u);
}

TEST(ViewSampler, SeesOnlyTheFacingSideWithNoiseAndSeed) {
  const TriangleMesh box = synthetic::box({0.1, 0.1, 0.1});
  DepthCamera cam;
  cam.position = Eigen::Vector3d(0.5, 0, 0);
  cam.target = Eigen::Vector3d::Zero();
  cam.width = 160;
  cam.height = 120;
  const PointCloud clean = sample_view(box, cam);
  ASSERT_GT(clean.cols(), 500);
  EXPECT_NEAR(clean.row(0).minCoeff(), 0.05, 1e-9);  // only the +x face is visible
  EXPECT_NEAR(clean.row(0).maxCoeff(), 0.05, 1e-9);
  EXPECT_LE(clean.row(1).cwiseAbs().maxCoeff(), 0.05 + 1e-9);
  cam.noise_sigma = 0.002;
  const PointCloud noisy = sample_view(box, cam);
  EXPECT_EQ(noisy.cols(), clean.cols());
  const double spread =
      (noisy.row(0).array() - 0.05).matrix().norm() / std::sqrt(static_cast<double>(noisy.cols()));
  EXPECT_NEAR(spread, 0.002, 0.0004);
  EXPECT_EQ(noisy, sample_view(box, cam));
  cam.seed = 2;
  EXPECT_NE(noisy, sample_view(box, cam));
  cam.up = Eigen::Vector3d::UnitX();
  EXPECT_THROW(sample_view(box, cam), std::invalid_argument);
  // From above, a mug shows its rim and inside bottom but no side below the rim.
  DepthCamera top;
  top.position = Eigen::Vector3d(0.001, 0, 0.6);
  top.up = Eigen::Vector3d::UnitX();
  const PointCloud mug_top = sample_view(synthetic::mug(), top);
  EXPECT_GT(mug_top.cols(), 100);
  EXPECT_GT(mug_top.row(2).minCoeff(), 0.0 - 1e-9);
}

}  // namespace
}  // namespace gk::host
