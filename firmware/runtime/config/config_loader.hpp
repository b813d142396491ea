#pragma once
// Configure-time parameter loader: JSON text or file -> validated fw::Params.
// NOT firmware code: it allocates (nlohmann-json) and may read a file. Call it before
// Firmware::configure(), never from the tick path. Target gk_fw_config (no FIRMWARE flags).
//
// File shape: nested objects whose dotted paths are the names in fw::param_table(), e.g.
//   { "arm": { "sync_rate_hz": 250, "joint_min_rad": [-3, -3, -3, -3, -3, -3] }, "hand": { "enabled": false }
//   }
// Fields not in the file keep their value in the `params` passed in (normally the defaults).
// Keys starting with '_' are comments and ignored. Everything else must be a known parameter with the
// right JSON type (number, boolean, array of exactly `count` numbers, or for a hex parameter such as
// host.key one string of exactly 2 x count hex digits). A refused file leaves `params`
// untouched and names the field and the reason.

#include <array>
#include <string_view>

#include "firmware/runtime/params.hpp"

namespace gk::fw {

struct LoadResult {
  bool ok = false;
  std::array<char, 96> field{};     // dotted parameter name ("" for syntax errors)
  std::array<char, 320> message{};  // one line: "<field>: <reason>"
};

LoadResult load_params_json(std::string_view json_text, Params& params);
LoadResult load_params_file(const char* path, Params& params);

}  // namespace gk::fw
