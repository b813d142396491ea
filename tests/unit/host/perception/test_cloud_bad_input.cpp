// Bad cloud and mesh files: counts checked against the file size before anything is allocated,
// non-finite and huge coordinates refused with the point named, mesh sample limits.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "host/perception/cloud_io.hpp"
#include "host/perception/mesh_sampling.hpp"

namespace gk::host {
namespace {

std::string temp_file(const std::string& name, const std::string& bytes) {
  const auto dir = std::filesystem::temp_directory_path() / ("gk_cloud_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A binary PLY of 3 vertices whose header claims `faces` faces (the file holds none).
std::string ply_claiming_faces(const std::string& faces, bool ascii = false) {
  std::string s =
      std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") +
      " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces +
      "\nproperty list uchar int vertex_indices\nend_header\n";
  if (ascii) return s + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  s.push_back(3);
  const int idx[3] = {0, 1, 2};
  s.append(reinterpret_cast<const char*>(idx), sizeof idx);
  return s;
}

TEST(CloudBadInput, PlyFaceCountBeyondTheFileIsRefusedBeforeAnyAllocation) {
  for (const char* faces : {"200000000", "4000000000"}) {
    for (const bool ascii : {false, true}) {
      SCOPED_TRACE(std::string(faces) + (ascii ? " ascii" : " binary"));
      const std::string bytes = ply_claiming_faces(faces, ascii);
      EXPECT_LT(bytes.size(), 300u);
      EXPECT_NE(error_of([&] { parse_point_cloud(bytes, CloudFormat::Ply, "f.ply"); }).find("element 'face'"),
                std::string::npos);
    }
  }
  // A file whose counts fit is read, faces counted.
  const CloudReadResult ok = parse_point_cloud(ply_claiming_faces("1"), CloudFormat::Ply, "f.ply");
  EXPECT_EQ(ok.ply_faces, 1u);
  EXPECT_EQ(ok.points.cols(), 3);
}

TEST(CloudBadInput, MeshImportOfALyingPlyIsFastAndNamesTheFile) {
  const std::string path = temp_file("lying.ply", ply_claiming_faces("200000000"));
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of([&] { read_mesh(path); });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(e.rfind(path + ": ", 0), 0u) << e;
  EXPECT_LT(s, 1.0);
  EXPECT_EQ(error_of([&] { load_cloud(path); }).rfind(path + ": ", 0), 0u);
}

TEST(CloudBadInput, PlyListLongerThanTheFileIsRefused) {
  std::string s = ply_claiming_faces("1");
  s[s.size() - 13] = static_cast<char>(250);  // the face's list count: 250 indices, 12 bytes present
  EXPECT_NE(error_of([&] { parse_point_cloud(s, CloudFormat::Ply, "f.ply"); }).find("truncated"),
            std::string::npos);
  EXPECT_NE(error_of([&] { parse_mesh(s, "ply", "f.ply"); }).find("truncated"), std::string::npos);
}

TEST(CloudBadInput, PlyFaceIndexBeyondTheVerticesIsRefused) {
  std::string s = ply_claiming_faces("1");
  s[s.size() - 4] = 7;  // the last index: vertex 7 of 3
  EXPECT_NE(error_of([&] {
              parse_mesh(s, "ply", "f.ply");
            }).find("PLY face 1: vertex index 7 out of range (3 vertices)"),
            std::string::npos);
  std::string a = ply_claiming_faces("1", true);
  a.replace(a.size() - 2, 1, "9");
  EXPECT_NE(
      error_of([&] { parse_point_cloud(a, CloudFormat::Ply, "f.ply"); }).find("vertex index 9 out of range"),
      std::string::npos);
}

TEST(CloudBadInput, BinaryStlTriangleCountBeyondTheFileIsRefused) {
  std::string stl(80, ' ');
  const std::uint32_t n = 4000000000u;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(50, '\0');
  const std::string e = error_of([&] { parse_mesh(stl, "stl", "m.stl"); });
  EXPECT_NE(e.find("declares 4000000000 triangles, the file holds 1"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { parse_mesh(std::string("\x01\x02", 2), "stl", "m.stl"); }).find("84-byte"),
            std::string::npos);
}

TEST(CloudBadInput, ObjMeshParsesFromMemory) {
  const TriangleMesh m =
      parse_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n", "obj", "t.obj");
  EXPECT_EQ(m.triangles.cols(), 4);
  EXPECT_NE(error_of([&] {
              parse_mesh("v 1e300 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "obj", "t.obj");
            }).find("t.obj: "),
            std::string::npos);
}

TEST(CloudBadInput, NonFinitePointIsRefusedWithItsLineUnlessDropped) {
  const std::string path = temp_file("nan.xyz", "0 0 0\n1 1 1\nnan 0 0\n2 2 2\n");
  const std::string e = error_of([&] { load_cloud(path); });
  EXPECT_EQ(e, path + ": XYZ line 3: non-finite coordinate (NaN/Inf); 1 such point(s) in the file");
  LoadOptions drop;
  drop.drop_non_finite = true;
  const LoadedCloud c = load_cloud(path, drop);
  EXPECT_EQ(c.points.cols(), 3);
  EXPECT_EQ(c.dropped_non_finite, 1u);
  const std::string pcd = temp_file("nan.pcd",
                                    "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nPOINTS 3\n"
                                    "DATA ascii\n0 0 0\n1 1 1\n0 nan 0\n");
  EXPECT_NE(error_of([&] { load_cloud(pcd); }).find("PCD point 3: non-finite"), std::string::npos);
}

TEST(CloudBadInput, HugeCoordinatesAreRefused) {
  const std::string e =
      error_of([&] { parse_point_cloud("1e308 0 0\n-1e308 0 0\n", CloudFormat::Xyz, "big.xyz"); });
  EXPECT_EQ(e, "big.xyz: XYZ line 1: coordinate beyond +-1e6 m");
  EXPECT_NO_THROW(parse_point_cloud("1e6 0 0\n-1e6 0 0\n", CloudFormat::Xyz, "ok.xyz"));
}

TEST(CloudBadInput, MeshSampleCountIsBounded) {
  const std::string obj = temp_file("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  LoadOptions o;
  o.mesh_samples = 4000000000u;
  EXPECT_NE(error_of([&] { load_cloud(obj, o); }).find("mesh samples must be in 1..10000000"),
            std::string::npos);
  o.mesh_samples = 10;
  EXPECT_EQ(load_cloud(obj, o).points.cols(), 10);
  // A mesh without area is bad input, not a crash.
  const std::string flat = temp_file("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  EXPECT_NE(error_of([&] { load_cloud(flat, o); }).find("no surface area"), std::string::npos);
}

}  // namespace
}  // namespace gk::host
