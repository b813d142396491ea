#pragma once
// --config-dir DIR of the gripkit executables: the config directory every data file is resolved in
// (hal/platform/data_dir.hpp). Set while the command line is parsed, before any command runs.

#include <CLI/CLI.hpp>
#include <string>

#include "hal/platform/data_dir.hpp"

namespace gk::tools {

inline void add_config_dir_option(CLI::App& app) {
  app.add_option_function<std::string>(
         "--config-dir", [](const std::string& dir) { hal::set_config_dir(dir); },
         "config directory holding firmware/, scenarios/, schedules/, objects/ (default: "
         "$GRIPKIT_DATA_DIR/config, else ../share/gripkit/config next to the executable)")
      ->type_name("DIR")
      ->check(CLI::ExistingDirectory.description(""));
}

}  // namespace gk::tools
