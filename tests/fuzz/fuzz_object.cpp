// Fuzzes the object-file parser (sim/trials parse_object: JSON with parts or a primitive, sizes, mass,
// friction, material). Mesh paths resolve in a directory that does not exist, so the parser itself is what
// runs. A parse must either give an object whose figures are finite and positive with every mesh part
// within the triangle budget, or throw ObjectError with one line; a crash or another exception is a
// finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/trials/object_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const gk::sim::ObjectSpec s = gk::sim::parse_object(text, "fuzz.json", "/nonexistent-gripkit-fuzz-dir");
    if (s.id.empty() || s.config.parts.empty()) __builtin_trap();
    if (!(s.config.mass_kg > 0) || !std::isfinite(s.config.mass_kg)) __builtin_trap();
    if (!(s.size_m > 0) || !std::isfinite(s.size_m) || !(s.friction > 0)) __builtin_trap();
    if (gk::sim::object_mesh_triangles(s.config) > gk::sim::kMeshTriangleBudget * s.config.parts.size())
      __builtin_trap();
  } catch (const gk::sim::ObjectError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) __builtin_trap();
  }
  return 0;
}
