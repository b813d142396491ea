// Writes a trial file of deterministic sample records (tests/unit/host/dataset/trial_fixtures.hpp) for the
// dataset interop and CLI tests.
//   trial_fixture --out OUT [--objects a,b] [--seeds N] [--per N] [--shard I/N] [--flip-lifted K] [--nan]
// --shard keeps the records whose position in the run is I modulo N; --flip-lifted K inverts the lifted
// label of record K (a conflicting copy); --nan stores NaN in record 0's slip_m and projection[17].
#include <CLI/CLI.hpp>
#include <cstdio>
#include <limits>

#include "host/dataset/trial_file.hpp"
#include "tests/unit/host/dataset/trial_fixtures.hpp"

int main(int argc, char** argv) {
  namespace ds = gk::host::dataset;
  CLI::App app{"Writes a trial file of sample records"};
  std::string out;
  std::vector<std::string> objects = {"box", "mug"};
  std::uint64_t seeds = 2;
  std::uint32_t per = 3;
  std::string shard;
  long flip = -1;
  bool nan = false;
  app.add_option("--out", out, "Trial file to write")->required();
  app.add_option("--objects", objects, "Object ids")->delimiter(',');
  app.add_option("--seeds", seeds, "Seeds 1..N per object and source");
  app.add_option("--per", per, "Trials per (object, source, seed)");
  app.add_option("--shard", shard, "I/N: keep every N-th record from I");
  app.add_option("--flip-lifted", flip, "Invert the lifted label of this record");
  app.add_flag("--nan", nan, "NaN in record 0's slip_m and projection[17]");
  CLI11_PARSE(app, argc, argv);
  std::vector<ds::TrialRecord> run = ds::testing::sample_run(objects, seeds, per);
  if (nan && !run.empty()) {
    run[0].slip_m = std::numeric_limits<double>::quiet_NaN();
    run[0].face.projection[17] = std::numeric_limits<float>::quiet_NaN();
  }
  if (flip >= 0 && static_cast<std::size_t>(flip) < run.size())
    run[static_cast<std::size_t>(flip)].lifted = !run[static_cast<std::size_t>(flip)].lifted;
  std::vector<ds::TrialRecord> kept;
  std::size_t i = 0, n = 1;
  if (!shard.empty() && std::sscanf(shard.c_str(), "%zu/%zu", &i, &n) != 2) {
    std::fprintf(stderr, "trial_fixture: --shard I/N\n");
    return 2;
  }
  for (std::size_t k = 0; k < run.size(); ++k)
    if (k % n == i) kept.push_back(run[k]);
  std::string generator = "trial_fixture";
  for (int a = 1; a < argc; ++a) generator += std::string(" ") + argv[a];
  ds::write_trial_file(out, kept, generator);
  std::printf("trial_fixture: %zu trials to %s\n", kept.size(), out.c_str());
  return 0;
}
