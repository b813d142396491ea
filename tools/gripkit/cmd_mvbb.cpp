// gripkit mvbb: minimum-volume oriented bounding box of a point cloud or mesh.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "host/decomposition/mvbb.hpp"
#include "host/perception/cloud_io.hpp"
#include "tools/gripkit/command.hpp"

namespace {

struct MvbbArgs {
  std::string input;
  std::string json;
  std::size_t samples = 100000;
  std::uint64_t seed = 1;
  bool drop_non_finite = false;
};

nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

void run_mvbb(const MvbbArgs& a) {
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
  gk::host::MvbbOptions opt;
  opt.seed = a.seed;
  const auto t0 = std::chrono::steady_clock::now();
  const gk::host::OrientedBox box = gk::host::minimum_volume_box(cloud.points, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!box.extents.allFinite() || !std::isfinite(box.volume())) {
    throw gk::tools::UsageError(a.input + ": box extents are not finite (coordinates too large)");
  }
  std::printf("mvbb: %s: %lld points (%s), extents %.4f x %.4f x %.4f m, volume %.4e m^3, %.1f ms\n",
              a.input.c_str(), static_cast<long long>(cloud.points.cols()), cloud.source.c_str(),
              box.extents.x(), box.extents.y(), box.extents.z(), box.volume(), 1e3 * seconds);
  if (!a.json.empty()) {
    nlohmann::json j;
    j["input"] = a.input;
    j["center"] = vec(box.center);
    j["axes"] = nlohmann::json::array();
    for (int k = 0; k < 3; ++k) j["axes"].push_back(vec(box.axes.row(k).transpose()));
    j["extents"] = vec(box.extents);
    j["volume"] = box.volume();
    j["num_points"] = cloud.points.cols();
    j["dropped_non_finite"] = cloud.dropped_non_finite;
    j["seconds"] = seconds;
    std::ofstream out(a.json);
    if (!out) throw gk::tools::UsageError(a.json + ": cannot open for writing");
    out << j.dump(2) << "\n";
    if (!out) throw gk::tools::Failure(a.json + ": write failed");
  }
}

void add_mvbb(CLI::App& app) {
  auto args = std::make_shared<MvbbArgs>();
  auto* cmd = app.add_subcommand(
      "mvbb", "Minimum-volume oriented bounding box of a cloud (.pcd .ply .xyz) or mesh (.obj .stl)");
  cmd->add_option("--input,-i", args->input, "Point cloud or mesh file (metres)")->required();
  cmd->add_option("--json", args->json, "Write {center, axes, extents, volume, num_points, seconds} here");
  cmd->add_option("--samples", args->samples, "Surface samples when the input is a mesh (1..1e7)")
      ->check(CLI::Range(std::size_t{1}, gk::host::kMaxMeshSamples));
  cmd->add_flag("--drop-non-finite", args->drop_non_finite,
                "Drop NaN/Inf points (organised sensor clouds) instead of refusing the file");
  cmd->add_option("--seed", args->seed, "Seed of mesh sampling and of the direction grid");
  cmd->callback([args] { run_mvbb(*args); });
}

}  // namespace
GK_REGISTER_COMMAND(mvbb, add_mvbb);
