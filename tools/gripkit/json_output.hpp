#pragma once
// Writes a command's JSON result: `j` pretty-printed (2 spaces) and a newline to `path`. Throws
// tools::Failure "COMMAND: cannot write 'PATH'". Not real-time code.

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/gripkit/command.hpp"

namespace gk::tools {

inline void write_json_file(const std::string& path, const nlohmann::json& j, const std::string& command) {
  std::ofstream out(path);
  if (!out) throw Failure(command + ": cannot write '" + path + "'");
  out << j.dump(2) << "\n";
  if (!out) throw Failure(command + ": cannot write '" + path + "'");
}

}  // namespace gk::tools
