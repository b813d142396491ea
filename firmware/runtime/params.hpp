#pragma once
// Firmware parameters: one plain struct and a static table describing every field by dotted name, type,
// unit, range and help text. Both are generated at build time from the schema firmware/runtime/params.json
// (tools/gen/gen_params.py -> params_struct.hpp, params_table.cpp; defaults in hal/base/param_defaults.hpp).
//
// Life cycle: configure-time only. A loader (firmware/runtime/config: JSON) sets fields by name with
// set_param(), then validate() checks every range and the cross-field rules; Firmware::configure()
// validates again and refuses a bad set. The tick path only reads the struct.
// Everything here is allocation-free (the table is constexpr data), so tools and tests may also use it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware/runtime/params_struct.hpp"
#include "hal/base/status.hpp"

namespace gk::fw {

// kHex: bytes (std::uint8_t elements), written in JSON as one string of 2 x count hex digits.
enum class ParamType : std::uint8_t { kFloat, kInt, kBool, kHex };
const char* to_string(ParamType t);

struct ParamDesc {
  const char* name;  // dotted JSON path, "arm.sync_rate_hz"
  const char* unit;  // "Hz", "ms", "rad", "" for counts/flags
  const char* help;
  ParamType type;
  std::uint8_t count;  // 1 = scalar, > 1 = fixed-length array
  double min;
  double max;
  std::size_t offset;  // of the first element in Params
};

std::span<const ParamDesc> param_table();
const ParamDesc* find_param(std::string_view name);

// Why a parameter set was refused. ok() when reason is empty.
struct ParamError {
  const char* field = "";   // table name (or the cross-field rule's main field)
  int index = -1;           // array element, -1 for scalars
  const char* reason = "";  // static text: "above maximum", "not an integer", ...
  double value = 0.0;       // the offending value
  constexpr bool ok() const { return reason[0] == '\0'; }
};

// Sets element `index` of `desc` to `value` (ints must be integral, bools 0 or 1, all finite).
// Range is not checked here (validate() does). kInvalid with `err` filled on a type mismatch.
Status set_param(Params& params, const ParamDesc& desc, std::size_t index, double value, ParamError* err);
double get_param(const Params& params, const ParamDesc& desc, std::size_t index);

// Every range in the table, in table order (generated). The first problem found.
ParamError validate_ranges(const Params& params);
// validate_ranges(), then the cross-field rules. The first problem found.
ParamError validate(const Params& params);

// Rate-group divider of `rate_hz` on a base of `base_rate_hz`: round(base / rate), >= 1.
// kOutOfRange when the achieved rate is more than 2% off the requested one.
Expected<std::uint32_t> rate_divider(std::int32_t base_rate_hz, double rate_hz);

}  // namespace gk::fw
