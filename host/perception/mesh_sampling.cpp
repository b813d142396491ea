// Mesh import with assimp and area-weighted surface sampling.
#include "host/perception/mesh_sampling.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

#include "host/perception/cloud_io.hpp"
#include "host/perception/random.hpp"

namespace gk::host {

namespace {

std::string lower_ascii(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A binary STL is 80 header bytes, a uint32 triangle count and 50 bytes per triangle. An ASCII STL starts
// with "solid" (some binary files do too, so the size formula decides).
void check_stl(std::string_view bytes, const std::string& name) {
  std::uint32_t declared = 0;
  if (bytes.size() >= 84) std::memcpy(&declared, bytes.data() + 80, 4);
  const bool binary_size = bytes.size() >= 84 && (bytes.size() - 84) / 50 == declared;
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  const bool ascii = first != std::string_view::npos && bytes.substr(first, 5) == "solid" && !binary_size;
  if (ascii) return;  // text: assimp's memory use follows the bytes
  if (bytes.size() < 84) throw InputError(name, "binary STL shorter than its 84-byte header");
  if (declared > (bytes.size() - 84) / 50) {
    throw InputError(name, "binary STL declares " + std::to_string(declared) + " triangles, the file holds " +
                               std::to_string((bytes.size() - 84) / 50));
  }
}

}  // namespace

TriangleMesh parse_mesh(std::string_view bytes, const std::string& extension, const std::string& name) {
  if (bytes.empty()) throw InputError(name, "empty file");
  const std::string ext = lower_ascii(extension);
  if (ext == "ply") {
    // Validates the header and every element (vertices, faces, list lengths) against the data.
    const CloudReadResult ply = parse_point_cloud(bytes, CloudFormat::Ply, name);
    if (ply.ply_faces == 0) throw InputError(name, "mesh has no triangles (PLY without faces)");
  } else if (ext == "stl") {
    check_stl(bytes, name);
  }
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFileFromMemory(bytes.data(), bytes.size(),
                                  aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                      aiProcess_PreTransformVertices | aiProcess_SortByPType,
                                  ext.c_str());
  if (scene == nullptr) {
    std::string why = importer.GetErrorString();
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw InputError(name, "cannot import mesh (" + why + ")");
  }
  std::size_t nv = 0, nt = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    nv += mesh->mNumVertices;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      if (mesh->mFaces[f].mNumIndices == 3) ++nt;
    }
  }
  if (nt == 0) throw InputError(name, "mesh has no triangles");
  TriangleMesh out;
  out.vertices.resize(3, static_cast<Eigen::Index>(nv));
  out.triangles.resize(3, static_cast<Eigen::Index>(nt));
  Eigen::Index vbase = 0, t = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      out.vertices.col(vbase + v) = Eigen::Vector3d(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) throw InputError(name, "mesh face index out of range");
        out.triangles(k, t) = static_cast<int>(vbase + face.mIndices[k]);
      }
      ++t;
    }
    vbase += mesh->mNumVertices;
  }
  if (!out.vertices.allFinite()) throw InputError(name, "mesh has non-finite vertices");
  if (nv > 0 && out.vertices.cwiseAbs().maxCoeff() > 1e6) throw InputError(name, "mesh vertex beyond +-1e6");
  return out;
}

TriangleMesh read_mesh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  return parse_mesh(ss.str(), ext, path);
}

namespace {
double triangle_area(const TriangleMesh& mesh, Eigen::Index t) {
  const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
  const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, t));
  const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, t));
  return 0.5 * (b - a).cross(c - a).norm();
}
}  // namespace

double surface_area(const TriangleMesh& mesh) {
  double s = 0.0;
  for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) s += triangle_area(mesh, t);
  return s;
}

PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  const Eigen::Index nt = mesh.triangles.cols();
  if (nt > 0 && (mesh.triangles.minCoeff() < 0 || mesh.triangles.maxCoeff() >= mesh.vertices.cols())) {
    throw std::invalid_argument("sample_surface: triangle index out of range");
  }
  std::vector<double> cumulative(static_cast<std::size_t>(nt));
  double total = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t) {
    total += triangle_area(mesh, t);
    cumulative[static_cast<std::size_t>(t)] = total;
  }
  if (!(total > 0.0) || !std::isfinite(total))
    throw std::invalid_argument("sample_surface: mesh has no surface area");
  Rng rng(seed);
  PointCloud out(3, static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) {
    const double r = rng.uniform() * total;
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), r);
    if (it == cumulative.end()) --it;
    const Eigen::Index t = it - cumulative.begin();
    const Eigen::Vector3d a = mesh.vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d b = mesh.vertices.col(mesh.triangles(1, t));
    const Eigen::Vector3d c = mesh.vertices.col(mesh.triangles(2, t));
    const double s = std::sqrt(rng.uniform());
    const double u = rng.uniform();
    out.col(static_cast<Eigen::Index>(i)) = (1.0 - s) * a + s * (1.0 - u) * b + s * u * c;
  }
  return out;
}

}  // namespace gk::host
