// gripkit decompose: fit-and-split box decomposition of a cloud or mesh, with XML/JSON/PNG/PGM outputs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "host/decomposition/box_tree_io.hpp"
#include "host/decomposition/face_annotation.hpp"
#include "host/decomposition/fit_and_split.hpp"
#include "host/decomposition/render.hpp"
#include "host/perception/cloud_io.hpp"
#include "host/perception/processing.hpp"
#include "tools/gripkit/command.hpp"

namespace {

struct DecomposeArgs {
  std::string input, json, xml, png, pgm_dir;
  double gain = 0.9;
  std::size_t min_points = 50;
  int max_depth = 10;
  double voxel = 0.0;
  std::size_t samples = 100000;
  std::uint64_t seed = 1;
  bool drop_non_finite = false;
  std::vector<double> view{-1.0, -0.7, -0.5};
  std::vector<double> up{0.0, 0.0, 1.0};
  std::vector<int> png_size{800, 600};
  int fitted = 3;
};

// Writes are bad input when the path cannot be opened (exit 2), a failure otherwise.
template <typename F>
void writing(const std::string& path, F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    throw gk::tools::UsageError(e.what());
  }
  (void)path;
}

void run_decompose(const DecomposeArgs& a) {
  gk::host::LoadedCloud cloud;
  try {
    gk::host::LoadOptions lo;
    lo.mesh_samples = a.samples;
    lo.seed = a.seed;
    lo.drop_non_finite = a.drop_non_finite;
    cloud = gk::host::load_cloud(a.input, lo);
  } catch (const gk::host::InputError& e) {
    throw gk::tools::UsageError(e.what());
  }
  Eigen::Matrix3Xd points = std::move(cloud.points);
  if (a.voxel > 0.0) points = gk::host::voxel_downsample(points, a.voxel);
  gk::host::DecomposeOptions opt;
  opt.gain = a.gain;
  opt.min_points = a.min_points;
  opt.max_depth = a.max_depth;
  opt.projections_fitted = a.fitted;
  opt.mvbb.seed = a.seed;
  const auto t0 = std::chrono::steady_clock::now();
  gk::host::BoxTree tree = gk::host::decompose(points, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (tree.boxes.empty() || !std::isfinite(tree.root().volume)) {
    throw gk::tools::UsageError(a.input + ": box extents are not finite (coordinates too large)");
  }
  const auto leaves = tree.leaves();
  std::printf(
      "decompose: %s: %lld points, %zu boxes, %zu leaves (t=%.3g, min-points %zu), root %.4e m^3, leaves "
      "%.4e m^3, %.1f ms\n",
      a.input.c_str(), static_cast<long long>(points.cols()), tree.boxes.size(), leaves.size(), a.gain,
      a.min_points, tree.root().volume, tree.leaf_volume(), 1e3 * seconds);
  if (!a.pgm_dir.empty()) writing(a.pgm_dir, [&] { gk::host::write_projection_pgms(tree, a.pgm_dir); });
  if (!a.xml.empty()) writing(a.xml, [&] { gk::host::write_box_tree_xml(tree, a.xml); });
  if (!a.json.empty()) {
    nlohmann::json j = gk::host::box_tree_json(tree);
    j["input"] = a.input;
    j["seconds"] = seconds;
    std::ofstream out(a.json);
    if (!out) throw gk::tools::UsageError(a.json + ": cannot open for writing");
    out << j.dump(1) << "\n";
    if (!out) throw gk::tools::Failure(a.json + ": write failed");
  }
  if (!a.png.empty()) {
    gk::host::RenderOptions ro;
    ro.view_direction = Eigen::Vector3d(a.view[0], a.view[1], a.view[2]);
    ro.up = Eigen::Vector3d(a.up[0], a.up[1], a.up[2]);
    ro.width = a.png_size[0];
    ro.height = a.png_size[1];
    if (!(ro.view_direction.norm() > 0.0) || !(ro.up.norm() > 0.0))
      throw gk::tools::UsageError("--view and --up must be non-zero");
    writing(a.png, [&] { gk::host::render_png(tree, a.png, ro); });
  }
}

void add_decompose(CLI::App& app) {
  auto args = std::make_shared<DecomposeArgs>();
  auto* cmd = app.add_subcommand("decompose", "Fit-and-split box decomposition of a cloud or mesh");
  cmd->add_option("--input,-i", args->input, "Point cloud (.pcd .ply .xyz) or mesh (.obj .stl), metres")
      ->required();
  cmd->add_option("--gain,-t", args->gain, "Accept a split when Theta* < gain (0.90..0.98 typical)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--min-points", args->min_points, "Halves with fewer points are dropped")
      ->capture_default_str();
  cmd->add_option("--max-depth", args->max_depth, "Deepest level that is split")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--fitted", args->fitted,
                  "Projections whose best cut is fitted (1 = strictly the lowest area ratio)")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  cmd->add_option("--voxel", args->voxel, "Voxel-grid downsampling leaf (m) before decomposing; 0 = off")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--samples", args->samples, "Surface samples when the input is a mesh (1..1e7)")
      ->check(CLI::Range(std::size_t{1}, gk::host::kMaxMeshSamples));
  cmd->add_flag("--drop-non-finite", args->drop_non_finite,
                "Drop NaN/Inf points (organised sensor clouds) instead of refusing the file");
  cmd->add_option("--seed", args->seed, "Seed of mesh sampling and MVBB direction grids");
  cmd->add_option("--json", args->json, "Write the box tree as JSON");
  cmd->add_option("--xml", args->xml, "Write the box tree as XML (BoxDecomposition)");
  cmd->add_option("--png", args->png, "Render cloud and leaf boxes to a PNG");
  cmd->add_option("--view", args->view, "PNG view direction x,y,z (the camera looks along it)")
      ->expected(3)
      ->delimiter(',');
  cmd->add_option("--up", args->up, "PNG up direction x,y,z")->expected(3)->delimiter(',');
  cmd->add_option("--png-size", args->png_size, "PNG width,height in pixels")
      ->expected(2)
      ->delimiter(',')
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--pgm-dir", args->pgm_dir,
                  "Write each leaf face's projection image (PGM) into this directory");
  cmd->callback([args] {
    if (!(args->gain > 0.0)) throw gk::tools::UsageError("--gain must be in (0, 1]");
    run_decompose(*args);
  });
}

}  // namespace
GK_REGISTER_COMMAND(decompose, add_decompose);
