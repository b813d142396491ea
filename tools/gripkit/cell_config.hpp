#pragma once
// The cell configuration the host tools share with the firmware (config/firmware/*.json, the file
// gripkit-fw --config reads): where it is by default, and the host-link key it holds (host.key).
// Not firmware code: reads a file, allocates, throws UsageError with one line on a bad or missing file.

#include <string>

#include "firmware/runtime/config/config_loader.hpp"
#include "hal/platform/data_dir.hpp"
#include "tools/gripkit/command.hpp"

namespace gk::tools {

// `path` when given, else the cell's default file: $GRIPKIT_FIRMWARE_CONFIG, else
// firmware/sim-cell.json of the config directory (hal/platform/data_dir.hpp).
inline std::string cell_config_file(const std::string& path) {
  return path.empty() ? hal::cell_config_file() : path;
}

// The parameters of cell_config_file(path); a missing or refused file is a UsageError (exit 2) naming it.
// `command` prefixes the error line ("grasp"; "" for none); `used` receives the file read.
inline fw::Params load_cell_params(const std::string& path, const char* command,
                                   std::string* used = nullptr) {
  fw::Params p;
  const std::string file = cell_config_file(path);
  if (used != nullptr) *used = file;
  const std::string prefix = *command != '\0' ? std::string(command) + ": " : std::string();
  if (path.empty()) {
    if (const std::string why = hal::unreadable_reason(file); !why.empty()) {
      throw UsageError(prefix + "config file " + file + ": " + why +
                       " (the cell's default; give --config FILE, --config-dir DIR or $GRIPKIT_DATA_DIR)");
    }
  }
  const fw::LoadResult r = fw::load_params_file(file.c_str(), p);
  if (!r.ok) throw UsageError(prefix + "--config " + file + ": " + r.message.data());
  return p;
}

}  // namespace gk::tools
