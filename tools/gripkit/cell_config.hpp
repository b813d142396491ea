#pragma once
// The cell configuration the host tools share with the firmware (config/firmware/*.json, the file
// gripkit-fw --config reads): where it is by default, and the host-link key it holds (host.key).
// Not firmware code: reads a file, allocates, throws UsageError with one line on a bad file.

#include <cstdlib>
#include <fstream>
#include <string>

#include "firmware/runtime/config/config_loader.hpp"
#include "tools/gripkit/command.hpp"

#ifndef GK_FIRMWARE_CONFIG_DIR
#define GK_FIRMWARE_CONFIG_DIR "config/firmware"
#endif

namespace gk::tools {

// $GRIPKIT_FIRMWARE_CONFIG, else config/firmware/sim-cell.json of the source tree when it exists, else ""
// (the firmware's built-in defaults).
inline std::string default_cell_config() {
  if (const char* env = std::getenv("GRIPKIT_FIRMWARE_CONFIG"); env != nullptr && *env != '\0') return env;
  const std::string path = std::string(GK_FIRMWARE_CONFIG_DIR) + "/sim-cell.json";
  return std::ifstream(path).good() ? path : std::string();
}

// The parameters of `path` (default_cell_config() when empty; the defaults when that is empty too).
// `command` prefixes the error line ("grasp").
inline fw::Params load_cell_params(const std::string& path, const char* command) {
  fw::Params p;
  const std::string file = path.empty() ? default_cell_config() : path;
  if (file.empty()) return p;
  const fw::LoadResult r = fw::load_params_file(file.c_str(), p);
  if (!r.ok) throw UsageError(std::string(command) + ": --config " + file + ": " + r.message.data());
  return p;
}

}  // namespace gk::tools
