// Object mesh files whose declared counts do not fit the file are refused before assimp allocates.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/plant/mesh_file.hpp"

namespace gk::sim {
namespace {

std::string write(const std::string& name, const std::string& bytes) {
  const auto dir = std::filesystem::temp_directory_path() / ("gk_mesh_counts_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string tetra_ply_header(const std::string& faces, const char* format) {
  return std::string("ply\nformat ") + format +
         " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         faces + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string binary_tetra(const std::string& faces, unsigned char list_count = 3) {
  std::string s = tetra_ply_header(faces, "binary_little_endian");
  const float v[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& t : f) {
    s.push_back(static_cast<char>(list_count));
    s.append(reinterpret_cast<const char*>(t), sizeof t);
  }
  return s;
}

TEST(MeshFileCounts, AGoodBinaryPlyLoads) {
  const MeshLoadResult r = load_mesh_file(write("tetra.ply", binary_tetra("4")));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mesh.faces.size(), 4u);
}

TEST(MeshFileCounts, FaceCountsBeyondTheFileAreRefusedQuickly) {
  for (const char* faces : {"200000000", "4000000000"}) {
    SCOPED_TRACE(faces);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string path = write("lying.ply", binary_tetra(faces));
    const MeshLoadResult r = load_mesh_file(path);
    EXPECT_EQ(r.error, "mesh '" + path + "': PLY declares more items than the file holds");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
    const std::string ascii =
        write("lying_ascii.ply", tetra_ply_header(faces, "ascii") + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
    EXPECT_EQ(load_mesh_file(ascii).error,
              "mesh '" + ascii + "': PLY declares more items than the file holds");
  }
}

TEST(MeshFileCounts, ListLongerThanTheFileIsRefused) {
  const std::string path = write("long_list.ply", binary_tetra("4", 200));
  EXPECT_EQ(load_mesh_file(path).error, "mesh '" + path + "': PLY list longer than the file holds");
}

TEST(MeshFileCounts, FaceIndexBeyondTheVerticesIsRefused) {
  std::string b = binary_tetra("4");
  b[b.size() - 4] = 9;  // the last face's last index: vertex 9 of 4
  const std::string path = write("bad_index.ply", b);
  EXPECT_EQ(load_mesh_file(path).error, "mesh '" + path + "': PLY face vertex index out of range");
  const std::string ascii =
      write("bad_index_ascii.ply", tetra_ply_header("1", "ascii") + "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 4\n");
  EXPECT_EQ(load_mesh_file(ascii).error, "mesh '" + ascii + "': PLY face vertex index out of range");
}

TEST(MeshFileCounts, BinaryStlCountBeyondTheFileIsRefused) {
  std::string stl(80, 'x');
  const std::uint32_t n = 200000000u;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(100, '\0');
  const std::string path = write("lying.stl", stl);
  EXPECT_EQ(load_mesh_file(path).error,
            "mesh '" + path + "': binary STL declares 200000000 triangles, the file holds 2");
}

TEST(MeshFileCounts, VerticesFarAwayAreRefused) {
  const std::string path =
      write("far.obj", "v 0 0 0\nv 1e9 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const std::string e = load_mesh_file(path).error;
  EXPECT_EQ(e.rfind("mesh '" + path + "': vertex ", 0), 0u) << e;
  EXPECT_NE(e.find(" beyond +-1000 m (scaled)"), std::string::npos) << e;
}

}  // namespace
}  // namespace gk::sim
