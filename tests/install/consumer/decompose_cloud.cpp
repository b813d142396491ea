// decompose_cloud [CLOUD]: box decomposition of CLOUD (a .ply/.pcd/.xyz file, e.g. the Stanford bunny), or
// without an argument of a sampled L-shape (two 0.20 x 0.05 x 0.05 bars), with the installed gripkit.
// Prints the leaves; exit 0 when the result is right (the L-shape: two bars; a cloud: at least two boxes,
// every point inside its box, the leaves' volume well below the root's), else 1.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "host/decomposition/fit_and_split.hpp"
#include "host/decomposition/mvbb.hpp"
#include "host/perception/cloud_io.hpp"
#include "host/perception/mesh_sampling.hpp"
#include "host/perception/synthetic.hpp"

namespace {

bool points_inside_their_boxes(const gk::host::BoxTree& tree) {
  for (const gk::host::Box& b : tree.boxes) {
    gk::host::OrientedBox ob;
    ob.center = b.center;
    ob.axes = b.axes;
    ob.extents = b.extents;
    for (std::uint32_t i : b.point_indices) {
      if (!ob.contains(tree.points.col(i), 1e-9)) return false;
    }
  }
  return true;
}

bool is_bar(const gk::host::Box& b) {
  Eigen::Vector3d e = b.extents;
  std::sort(e.data(), e.data() + 3);
  return e(0) > 0.044 && e(1) < 0.056 && e(2) > 0.14 && e(2) < 0.21;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const bool l_shape = argc < 2;
    const Eigen::Matrix3Xd cloud = l_shape
                                       ? gk::host::sample_surface(gk::host::synthetic::l_shape(), 12000, 1)
                                       : gk::host::load_cloud(argv[1]).points;
    gk::host::DecomposeOptions options;
    if (!l_shape) options.gain = 0.95;
    const gk::host::BoxTree tree = gk::host::decompose(cloud, options);
    const auto leaves = tree.leaves();
    std::printf("%s: %td points, root volume %.6f m^3, %zu leaves, leaf volume %.6f m^3\n",
                l_shape ? "l-shape" : argv[1], cloud.cols(), tree.root().volume, leaves.size(),
                tree.leaf_volume());
    bool ok = points_inside_their_boxes(tree) && leaves.size() >= 2;
    for (gk::host::BoxId id : leaves) {
      const gk::host::Box& b = tree.box(id);
      std::printf("  box %d: %zu points, extents %.4f %.4f %.4f m\n", static_cast<int>(id), b.num_points,
                  b.extents(0), b.extents(1), b.extents(2));
      if (l_shape) ok = ok && is_bar(b);
    }
    if (l_shape) ok = ok && leaves.size() == 2 && tree.leaf_volume() < 0.5 * tree.root().volume;
    if (!l_shape) ok = ok && tree.leaf_volume() < 0.8 * tree.root().volume;
    std::printf("%s\n", ok ? "decomposition ok" : "decomposition WRONG");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decompose_cloud: %s\n", e.what());
    return 2;
  }
}
