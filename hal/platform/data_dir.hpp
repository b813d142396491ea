#pragma once
// Where gripkit's executables find their data: the config directory (firmware/, scenarios/, schedules/,
// objects/; the repository's config/, installed as <prefix>/share/gripkit/config). One resolver for every
// executable, so an installed tree never reads the source tree. First match wins:
//   1. set_config_dir(DIR)                                (the executables' --config-dir DIR)
//   2. $GRIPKIT_DATA_DIR/config                           (GRIPKIT_DATA_DIR names the share/gripkit dir)
//   3. <directory of the running executable>/../share/gripkit/config, when it exists (an installed tree)
//   4. the source tree's config/, when it exists and the running executable lies inside the build tree
//      it was built in (build-tree runs only)
// When none matches, config_dir() is candidate 3, so a missing file is reported where it is expected.
// Not real-time: reads the environment and the file system. Not thread-safe against set_config_dir().

#include <string>
#include <string_view>

namespace gk::hal {

// The --config-dir override; "" clears it.
void set_config_dir(std::string dir);

// The config directory (see above), without a trailing '/'.
std::string config_dir();

// config_dir() + "/" + relative, e.g. config_path("schedules/default.txt").
std::string config_path(std::string_view relative);

// Scenario files: $GRIPKIT_SCENARIO_DIR if set, else config_path("scenarios").
std::string scenario_dir();

// Object files of grasp trials (docs/objects.md): $GRIPKIT_OBJECT_DIR if set, else config_path("objects").
std::string object_dir();

// The simulated cell's firmware parameters: $GRIPKIT_FIRMWARE_CONFIG if set, else
// config_path("firmware/sim-cell.json").
std::string cell_config_file();

// "" when `path` is a file that can be opened for reading, else why not ("No such file or directory",
// "is a directory").
std::string unreadable_reason(const std::string& path);

}  // namespace gk::hal
