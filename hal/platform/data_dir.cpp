#include "hal/platform/data_dir.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

// Set only when built by this tree's CMake: the source tree's config/ and the build tree's root.
#ifndef GK_SOURCE_CONFIG_DIR
#define GK_SOURCE_CONFIG_DIR ""
#endif
#ifndef GK_BUILD_TREE_DIR
#define GK_BUILD_TREE_DIR ""
#endif

namespace gk::hal {
namespace {

namespace fs = std::filesystem;

std::string& override_dir() {
  static std::string dir;
  return dir;
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// True when `inner` is `outer` or lies below it (both made canonical).
bool lies_inside(const fs::path& inner, const fs::path& outer) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(inner, ec);
  if (ec) return false;
  const fs::path b = fs::weakly_canonical(outer, ec);
  if (ec) return false;
  auto i = a.begin();
  for (auto o = b.begin(); o != b.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == a.end() || *i != *o) return false;
  }
  return true;
}

std::string without_trailing_slash(std::string s) {
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

void set_config_dir(std::string dir) {
  override_dir() = std::move(dir);
}

std::string config_dir() {
  if (!override_dir().empty()) return without_trailing_slash(override_dir());
  if (const std::string data = env("GRIPKIT_DATA_DIR"); !data.empty()) {
    return without_trailing_slash(data) + "/config";
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path installed = ec ? fs::path("share/gripkit/config")
                                : (exe.parent_path().parent_path() / "share" / "gripkit" / "config");
  if (is_dir(installed)) return installed.lexically_normal().string();
  const std::string source = GK_SOURCE_CONFIG_DIR;
  const std::string build = GK_BUILD_TREE_DIR;
  if (!ec && !source.empty() && !build.empty() && lies_inside(exe, build) && is_dir(source)) return source;
  return installed.lexically_normal().string();
}

std::string config_path(std::string_view relative) {
  return config_dir() + "/" + std::string(relative);
}

std::string scenario_dir() {
  if (const std::string dir = env("GRIPKIT_SCENARIO_DIR"); !dir.empty()) return dir;
  return config_path("scenarios");
}

std::string object_dir() {
  if (const std::string dir = env("GRIPKIT_OBJECT_DIR"); !dir.empty()) return dir;
  return config_path("objects");
}

std::string cell_config_file() {
  if (const std::string file = env("GRIPKIT_FIRMWARE_CONFIG"); !file.empty()) return file;
  return config_path("firmware/sim-cell.json");
}

std::string unreadable_reason(const std::string& path) {
  std::error_code ec;
  if (is_dir(path)) return "is a directory";
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) return errno != 0 ? std::strerror(errno) : "cannot be opened";
  return {};
}

}  // namespace gk::hal
