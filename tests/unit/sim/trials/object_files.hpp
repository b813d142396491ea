#pragma once
// Test helpers: a scratch directory per test, files written into it, and the ObjectError message of a
// load.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sim/plant/surface_mesh.hpp"
#include "sim/trials/object_spec.hpp"

namespace gk::sim::test {

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("gk_objects_" + std::string(info->test_suite_name()) + "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  // Writes `text` to NAME in the directory; returns the path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

// A mesh as OBJ text (1-based indices), skipping face `skip` (-1: none).
inline std::string obj_text(const SurfaceMesh& m, int skip = -1) {
  std::string s;
  for (const Eigen::Vector3d& v : m.vertices)
    s += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    if (static_cast<int>(f) == skip) continue;
    s += "f " + std::to_string(m.faces[f][0] + 1) + " " + std::to_string(m.faces[f][1] + 1) + " " +
         std::to_string(m.faces[f][2] + 1) + "\n";
  }
  return s;
}

// The ObjectError message of load_objects(list), or "" when it loads.
inline std::string load_error(const std::string& list) {
  try {
    load_objects(list);
  } catch (const ObjectError& e) {
    return e.what();
  }
  return "";
}

}  // namespace gk::sim::test
