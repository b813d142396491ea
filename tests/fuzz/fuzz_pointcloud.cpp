// Fuzzes the PLY, PCD and XYZ readers with arbitrary bytes: each input is parsed as all three formats.
// A reader must either return a cloud of at least two finite points or throw InputError with a
// one-line message; anything else (crash, other exception, huge allocation) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "host/perception/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const auto format :
       {gk::host::CloudFormat::Ply, gk::host::CloudFormat::Pcd, gk::host::CloudFormat::Xyz}) {
    try {
      const auto result = gk::host::parse_point_cloud(bytes, format, "fuzz");
      if (result.points.cols() < 2 || !result.points.allFinite()) __builtin_trap();
    } catch (const gk::host::InputError& e) {
      if (std::string(e.what()).find('\n') != std::string::npos) __builtin_trap();
    }
  }
  return 0;
}
