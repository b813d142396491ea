// Readers: every format and variant, and every error case.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "host/perception/cloud_io.hpp"

namespace gk::host {
namespace {

class TempDir {
 public:
  TempDir() : path_(std::filesystem::temp_directory_path() / ("gk_cloud_io_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string write(const std::string& name, const std::string& bytes) const {
    const auto p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  std::string dir() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

template <typename T>
void put(std::string& s, T v, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

std::string error_of(const std::string& bytes, CloudFormat f) {
  try {
    parse_point_cloud(bytes, f, "cloud");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    EXPECT_EQ(e.name(), "cloud");
    return e.reason();
  }
  return "";
}

TEST(CloudIo, PlyAsciiWithExtraPropertiesAndFaces) {
  const std::string ply =
      "ply\nformat ascii 1.0\ncomment test\nelement vertex 3\nproperty float x\nproperty uchar red\n"
      "property float y\nproperty float z\nproperty list uchar int extra\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "1 255 2 3 2 7 8\n4 0 5 6 0\n-1 3 -2 -3 1 9\n3 0 1 2\n";
  const auto r = parse_point_cloud(ply, CloudFormat::Ply);
  ASSERT_EQ(r.points.cols(), 3);
  EXPECT_EQ(r.points.col(1), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(r.points.col(2), Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(r.ply_faces, 1u);
  EXPECT_EQ(r.format, "ply ascii");
}

TEST(CloudIo, PlyBinaryLittleEndianFloatWithElementBeforeVertices) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement camera 1\nproperty list uchar float k\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty double "
      "w\nend_header\n";
  put<std::uint8_t>(ply, 2);
  put<float>(ply, 1.f);
  put<float>(ply, 2.f);
  for (float v : {1.5f, 2.5f, 3.5f}) put(ply, v);
  put<double>(ply, 9.0);
  for (float v : {-1.f, -2.f, -3.f}) put(ply, v);
  put<double>(ply, 9.0);
  const auto r = parse_point_cloud(ply, CloudFormat::Ply);
  ASSERT_EQ(r.points.cols(), 2);
  EXPECT_EQ(r.points.col(0), Eigen::Vector3d(1.5, 2.5, 3.5));
  EXPECT_EQ(r.points.col(1), Eigen::Vector3d(-1, -2, -3));
}

TEST(CloudIo, PlyBinaryBigEndianDouble) {
  std::string ply =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nproperty ushort flags\nend_header\n";
  for (double v : {0.125, -7.0, 1e-3}) put(ply, v, true);
  put<std::uint16_t>(ply, 1, true);
  for (double v : {1.0, 2.0, 3.0}) put(ply, v, true);
  put<std::uint16_t>(ply, 1, true);
  const auto r = parse_point_cloud(ply, CloudFormat::Ply);
  ASSERT_EQ(r.points.cols(), 2);
  EXPECT_EQ(r.points.col(0), Eigen::Vector3d(0.125, -7.0, 1e-3));
  EXPECT_EQ(r.format, "ply binary_big_endian");
}

TEST(CloudIo, PlyErrors) {
  EXPECT_NE(
      error_of("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", CloudFormat::Ply)
          .find("lacks x, y or z"),
      std::string::npos);
  EXPECT_NE(error_of("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n", CloudFormat::Ply)
                .find("end_header"),
            std::string::npos);
  EXPECT_NE(error_of("PLX\nformat ascii\n", CloudFormat::Ply).find("magic"), std::string::npos);
  std::string truncated =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  put<float>(truncated, 1.f);
  EXPECT_NE(error_of(truncated, CloudFormat::Ply).find("truncated"), std::string::npos);
  EXPECT_NE(
      error_of(
          "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
          "end_header\n1 2 3\n4 5\n",
          CloudFormat::Ply)
          .find("declares more items"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
          "end_header\n1 2 3 4 five 6\n",
          CloudFormat::Ply)
          .find("bad number"),
      std::string::npos);
  EXPECT_NE(error_of("ply\nformat weird 1.0\nend_header\n", CloudFormat::Ply).find("unknown format"),
            std::string::npos);
}

TEST(CloudIo, PcdAsciiAndBinary) {
  const std::string ascii =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
      "3\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3 0.5\n4 5 6 0.5\nnan nan nan 0\n";
  const auto a = parse_point_cloud(ascii, CloudFormat::Pcd);
  EXPECT_EQ(a.points.cols(), 2);
  EXPECT_EQ(a.dropped_non_finite, 1u);
  EXPECT_EQ(a.points.col(1), Eigen::Vector3d(4, 5, 6));

  std::string bin =
      "VERSION 0.7\nFIELDS intensity x y z\nSIZE 2 8 8 8\nTYPE U F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT "
      "1\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    put<std::uint16_t>(bin, 7);
    for (double v : {1.0 + i, 2.0 + i, 3.0 + i}) put(bin, v);
  }
  const auto b = parse_point_cloud(bin, CloudFormat::Pcd);
  ASSERT_EQ(b.points.cols(), 2);
  EXPECT_EQ(b.points.col(1), Eigen::Vector3d(2, 3, 4));
  EXPECT_EQ(b.format, "pcd binary");
}

TEST(CloudIo, PcdErrors) {
  EXPECT_NE(error_of("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\nDATA binary_compressed\n",
                     CloudFormat::Pcd)
                .find("binary_compressed"),
            std::string::npos);
  EXPECT_NE(error_of("FIELDS x y\nSIZE 4 4\nTYPE F F\nPOINTS 1\nDATA ascii\n1 2\n", CloudFormat::Pcd)
                .find("x, y and z"),
            std::string::npos);
  EXPECT_NE(error_of("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 100\nDATA binary\n123", CloudFormat::Pcd)
                .find("truncated"),
            std::string::npos);
  EXPECT_NE(error_of("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", CloudFormat::Pcd)
                .find("disagree"),
            std::string::npos);
  EXPECT_NE(error_of("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\n", CloudFormat::Pcd).find("DATA"),
            std::string::npos);
}

TEST(CloudIo, XyzWithCommentsCommasAndExtraColumns) {
  const auto r =
      parse_point_cloud("# header\n1 2 3 0 0 1\n\n4,5,6\n  7\t8\t9 # tail\ninf 0 0\n", CloudFormat::Xyz);
  ASSERT_EQ(r.points.cols(), 3);
  EXPECT_EQ(r.points.col(2), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(r.dropped_non_finite, 1u);
  EXPECT_NE(error_of("1 2 3\n4 5\n", CloudFormat::Xyz).find("line 2"), std::string::npos);
  EXPECT_NE(error_of("1 2 3\n4 5 x\n", CloudFormat::Xyz).find("bad number"), std::string::npos);
}

TEST(CloudIo, DegenerateContentErrors) {
  EXPECT_EQ(error_of("", CloudFormat::Xyz), "empty file");
  EXPECT_EQ(error_of("# nothing\n", CloudFormat::Xyz), "no points");
  EXPECT_NE(error_of("nan nan nan\nnan 0 0\n", CloudFormat::Xyz).find("all 2 points are non-finite"),
            std::string::npos);
  EXPECT_NE(error_of("inf 0 0\n1e999 0 0\n", CloudFormat::Xyz).find("non-finite"), std::string::npos);
  EXPECT_NE(error_of("1 2 3\n", CloudFormat::Xyz).find("only 1 finite point"), std::string::npos);
  EXPECT_NE(error_of("1 2 3\nnan 1 1\n", CloudFormat::Xyz).find("only 1"), std::string::npos);
  EXPECT_FALSE(error_of(std::string("\x7f\x45\x4c\x46\x00\x01garbage", 14), CloudFormat::Xyz).empty());
  EXPECT_FALSE(error_of(std::string("\x00\x01\x02", 3), CloudFormat::Pcd).empty());
}

TEST(CloudIo, FilesByExtensionAndErrorsNameTheFile) {
  TempDir tmp;
  const auto xyz = tmp.write("a.XYZ", "0 0 0\n1 1 1\n");
  EXPECT_EQ(read_point_cloud(xyz).points.cols(), 2);
  EXPECT_EQ(cloud_format_from_path("x.pcd"), CloudFormat::Pcd);
  EXPECT_FALSE(cloud_format_from_path("x.bin").has_value());
  const auto unknown = tmp.write("a.bin", "0 0 0\n1 1 1\n");
  try {
    load_cloud(unknown);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.name(), unknown);
    EXPECT_NE(e.reason().find("unknown format"), std::string::npos);
  }
  EXPECT_THROW(read_point_cloud(tmp.dir() + "/missing.ply"), InputError);
  EXPECT_THROW(read_point_cloud(tmp.dir()), InputError);  // a directory named like nothing known
  const auto garbage = tmp.write("g.ply", "definitely not a ply");
  try {
    read_point_cloud(garbage);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), garbage + ": not a PLY file (missing 'ply' magic)");
  }
}

TEST(CloudIo, PlyMeshIsSampledByLoadCloud) {
  TempDir tmp;
  const auto ply = tmp.write(
      "tri.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  LoadOptions o;
  o.mesh_samples = 500;
  const auto mesh_cloud = load_cloud(ply, o);
  EXPECT_EQ(mesh_cloud.points.cols(), 500);
  EXPECT_LE(mesh_cloud.points.row(2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((mesh_cloud.points.row(0) + mesh_cloud.points.row(1)).maxCoeff(), 1.0 + 1e-9);
  o.sample_ply_meshes = false;
  EXPECT_EQ(load_cloud(ply, o).points.cols(), 3);
}

#ifdef GK_BUNNY_PLY
TEST(CloudIo, StanfordBunny) {
  if (!std::filesystem::exists(GK_BUNNY_PLY)) GTEST_SKIP() << "bunny.ply not present";
  const auto r = read_point_cloud(GK_BUNNY_PLY);
  EXPECT_EQ(r.points.cols(), 30571);
  EXPECT_EQ(r.dropped_non_finite, 0u);
  EXPECT_LT(r.points.cwiseAbs().maxCoeff(), 1.0);  // metres
}
#endif

}  // namespace
}  // namespace gk::host
