// Lockstep HIL determinism: the whole loop (firmware, host client, emulated devices, plant, in-process buses
// with injected frame loss and delays) run twice with the same seed gives byte-identical candump logs on
// every bus (digests and files); another seed gives a different log (sensor noise and fault streams).
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/hil/hil_rig.hpp"

namespace gk::hiltest {
namespace {

namespace fs = std::filesystem;

struct LoggedRun {
  sim::HilResult result;
  std::uint64_t allocations = 0;
};

LoggedRun run_once(std::uint64_t seed, const std::string& log_dir) {
  sim::Scenario s = sim::load_scenario("pick-box");
  sim::HilOptions o;
  o.params = cell_params();
  std::vector<std::string> reserved;
  std::string error;
  for (const char* f : {"drop:tool@1.0:0.002", "delay:arm@2.0-3.0:1ms"}) {
    EXPECT_TRUE(sim::add_fault(s, f, o.corruptions, reserved, error)) << error;
  }
  o.duration_s = 10.0;
  o.stop_at_outcome = false;
  o.sim.seed = seed;
  o.sim.log_dir = log_dir;
  GuardHooks hooks;
  o.hooks = &hooks;
  LoggedRun r;
  {
    sim::HilSession session(s, o);
    r.result = session.run();
  }  // logs flushed and closed
  r.allocations = hooks.allocations();
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

TEST(HilDeterminism, SameSeedSameBusLogs) {
  const fs::path dir = fs::temp_directory_path() / ("gk_hil_det_" + std::to_string(::getpid()));
  const LoggedRun a = run_once(7, (dir / "a").string());
  const LoggedRun b = run_once(7, (dir / "b").string());
  const LoggedRun c = run_once(8, "");
  for (const LoggedRun* r : {&a, &b, &c}) {
    EXPECT_GE(r->result.ticks, kMinTicks);
    EXPECT_EQ(r->allocations, 0u);
  }
  EXPECT_EQ(sim::outcome_name(a.result), sim::outcome_name(b.result));
  ASSERT_EQ(a.result.buses.size(), 4u);
  ASSERT_EQ(b.result.buses.size(), 4u);
  bool some_differ = false;
  for (std::size_t i = 0; i < a.result.buses.size(); ++i) {
    const auto& x = a.result.buses[i];
    const auto& y = b.result.buses[i];
    SCOPED_TRACE(x.name);
    EXPECT_EQ(x.digest, y.digest);
    EXPECT_EQ(x.lines, y.lines);
    if (x.name != "hand") {
      EXPECT_GT(x.lines, 1000u);  // real traffic
      ASSERT_FALSE(x.log_path.empty());
      EXPECT_EQ(slurp(x.log_path), slurp(y.log_path));
    }
    some_differ = some_differ || x.digest != c.result.buses[i].digest;
  }
  EXPECT_TRUE(some_differ) << "another seed must change the logs (F/T noise, frame loss)";
  std::printf("digests: arm %016llx tool %016llx host %016llx\n",
              static_cast<unsigned long long>(a.result.buses[0].digest),
              static_cast<unsigned long long>(a.result.buses[2].digest),
              static_cast<unsigned long long>(a.result.buses[3].digest));
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace gk::hiltest
