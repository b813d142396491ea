// Fuzzes mesh import (host/perception parse_mesh: OBJ, STL, PLY with faces, through assimp). The first
// byte picks the format, the rest is the file. An import must either give a mesh of at least one
// triangle with finite vertices and in-range indices, or throw InputError with a one-line message;
// a crash, another exception or an allocation beyond the fuzzer's limit is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "host/perception/mesh_sampling.hpp"

// assimp 5.2 (a system library) leaks a few buffers when some malformed STL/OBJ files throw inside it;
// leak checking is off for this target so those leaks are not reported as findings of our code.
extern "C" int __lsan_is_turned_off() {
  return 1;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kFormats[] = {"obj", "stl", "ply"};
  const std::string format = kFormats[data[0] % 3];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const gk::host::TriangleMesh m = gk::host::parse_mesh(bytes, format, "fuzz." + format);
    if (m.triangles.cols() < 1 || !m.vertices.allFinite()) __builtin_trap();
    if (m.triangles.minCoeff() < 0 || m.triangles.maxCoeff() >= m.vertices.cols()) __builtin_trap();
  } catch (const gk::host::InputError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) __builtin_trap();
  }
  return 0;
}
