// The data-directory resolver: override, $GRIPKIT_DATA_DIR, the build-tree fallback of an executable
// inside its build tree, the per-file environment overrides, and the unreadable-file reasons.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hal/platform/data_dir.hpp"

namespace gk::hal {
namespace {

namespace fs = std::filesystem;

// Clears the variables and the override the resolver reads, before and after each test.
class DataDir : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* v : {"GRIPKIT_DATA_DIR", "GRIPKIT_SCENARIO_DIR", "GRIPKIT_FIRMWARE_CONFIG"})
      ::unsetenv(v);
    set_config_dir("");
  }
  void TearDown() override { SetUp(); }
};

TEST_F(DataDir, ATestInsideTheBuildTreeReadsTheSourceTreesConfig) {
  // This executable is not installed: no ../share/gripkit/config next to it, so the fallback applies.
  EXPECT_EQ(fs::path(config_dir()), fs::path(GK_SOURCE_DIR) / "config");
  EXPECT_TRUE(fs::is_regular_file(config_path("firmware/sim-cell.json")));
  EXPECT_EQ(scenario_dir(), config_dir() + "/scenarios");
  EXPECT_EQ(cell_config_file(), config_dir() + "/firmware/sim-cell.json");
}

TEST_F(DataDir, TheOverrideComesFirstThenTheDataDirectory) {
  ::setenv("GRIPKIT_DATA_DIR", "/opt/gk/share/gripkit/", 1);
  EXPECT_EQ(config_dir(), "/opt/gk/share/gripkit/config");
  set_config_dir("/etc/gk/config/");
  EXPECT_EQ(config_dir(), "/etc/gk/config");
  EXPECT_EQ(config_path("schedules/default.txt"), "/etc/gk/config/schedules/default.txt");
  set_config_dir("");
  EXPECT_EQ(config_dir(), "/opt/gk/share/gripkit/config");
}

TEST_F(DataDir, FileVariablesOverrideTheirFileOnly) {
  set_config_dir("/c");
  ::setenv("GRIPKIT_SCENARIO_DIR", "/s", 1);
  ::setenv("GRIPKIT_FIRMWARE_CONFIG", "/f/cell.json", 1);
  EXPECT_EQ(scenario_dir(), "/s");
  EXPECT_EQ(cell_config_file(), "/f/cell.json");
  EXPECT_EQ(config_path("schedules/default.txt"), "/c/schedules/default.txt");
}

TEST_F(DataDir, UnreadableReasons) {
  const fs::path dir = fs::temp_directory_path() / ("gk_data_dir_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "a.json").string();
  std::ofstream(file) << "{}";
  EXPECT_EQ(unreadable_reason(file), "");
  EXPECT_EQ(unreadable_reason((dir / "missing.json").string()), "No such file or directory");
  EXPECT_EQ(unreadable_reason(dir.string()), "is a directory");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gk::hal
