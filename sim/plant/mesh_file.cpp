#include "sim/plant/mesh_file.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace gk::sim {
namespace {

MeshLoadResult failure(const std::string& path, std::string_view reason) {
  MeshLoadResult r;
  std::string line(reason);
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  while (!line.empty() && line.back() == ' ') line.pop_back();
  r.error = "mesh '" + path + "': " + line;
  return r;
}

std::size_t ply_scalar_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

std::uint64_t load_uint(const unsigned char* p, std::size_t n, bool big_endian) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i)
    v |= static_cast<std::uint64_t>(p[big_endian ? i : n - 1 - i]) << (8 * (n - 1 - i));
  return v;
}

// assimp allocates what a PLY header declares (and its 5.2 reader never returns on a non-numeric element
// count), so the header and every element count and list length are checked against the bytes first.
// Returns an empty string if they fit.
std::string check_ply(const std::string& bytes) {
  struct Property {
    std::size_t size = 0, count_size = 0;  // count_size > 0: a list
    bool face_index = false;               // face vertex indices: each must name a vertex
    bool is_signed = false, is_float = false;
  };
  struct Element {
    std::uint64_t count = 0;
    std::vector<Property> properties;
    bool vertex = false;
  };
  std::vector<Element> elements;
  bool face = false;  // the element being declared is "face"
  std::string format;
  std::size_t pos = 0;
  bool ended = false;
  for (int n = 0; n < 10000 && pos < bytes.size() && !ended; ++n) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::istringstream words(bytes.substr(pos, end - pos));
    pos = end + 1;
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      words >> format;
    } else if (keyword == "element") {
      std::string name, count;
      words >> name >> count;
      if (name.empty() || count.empty() || count.size() > 19 ||
          !std::all_of(count.begin(), count.end(),
                       [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }))
        return "malformed PLY header: bad element line";
      elements.push_back({std::stoull(count), {}, name == "vertex"});
      face = name == "face";
    } else if (keyword == "property") {
      if (elements.empty()) return "malformed PLY header: property before any element";
      std::string type, count_type, item_type;
      words >> type;
      Property p;
      if (type == "list") {
        std::string prop_name;
        words >> count_type >> item_type >> prop_name;
        p.count_size = ply_scalar_size(count_type);
        p.size = ply_scalar_size(item_type);
        p.face_index = face && (prop_name == "vertex_indices" || prop_name == "vertex_index");
        p.is_float = item_type.rfind("float", 0) == 0 || item_type == "double";
        p.is_signed = !p.is_float && item_type.find('u') == std::string::npos;
        if (p.count_size == 0 || p.count_size == 8 || count_type.rfind("float", 0) == 0 || p.size == 0)
          return "malformed PLY header: bad list property";
      } else {
        p.size = ply_scalar_size(type);
        if (p.size == 0) return "malformed PLY header: unknown property type '" + type + "'";
      }
      elements.back().properties.push_back(p);
    } else if (keyword == "end_header") {
      ended = true;
    }
  }
  if (!ended) return "malformed PLY header: no end_header";
  if (format.empty()) return "malformed PLY header: no format line";
  const std::size_t size = bytes.size() - std::min(pos, bytes.size());
  if (format == "ascii") {
    // Every value takes at least one character and a separator.
    std::uint64_t values = 0;
    for (const Element& e : elements) {
      const std::uint64_t per_item = std::max<std::size_t>(e.properties.size(), 1);
      if (e.count > (size + 1) / 2 / per_item || values + e.count * per_item > (size + 1) / 2)
        return "PLY declares more items than the file holds";
      values += e.count * per_item;
    }
  } else if (format != "binary_little_endian" && format != "binary_big_endian") {
    return "malformed PLY header: unknown format";
  }
  std::uint64_t vertices = 0;
  for (const Element& e : elements) vertices = e.vertex ? e.count : vertices;
  for (const Element& e : elements) {
    for (const Property& p : e.properties) {
      if (p.face_index && p.is_float) return "PLY face vertex indices must be integers";
    }
  }
  if (format == "ascii") {
    // Walk the lists: each length must be a count and each face index name a vertex.
    std::istringstream body(bytes.substr(std::min(pos, bytes.size())));
    std::string token;
    for (const Element& e : elements) {
      for (std::uint64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.properties) {
          if (!(body >> token)) return "PLY ascii data ends early";
          if (p.count_size == 0) continue;
          char* end = nullptr;
          const unsigned long long n = std::strtoull(token.c_str(), &end, 10);
          if (*end != '\0' || token[0] == '-' || n > size) return "PLY ascii data: bad list length";
          if (p.face_index && n < 3) return "PLY face with fewer than 3 vertices";
          for (unsigned long long j = 0; j < n; ++j) {
            if (!(body >> token)) return "PLY ascii data ends early";
            if (!p.face_index) continue;
            const long long v = std::strtoll(token.c_str(), &end, 10);
            if (*end != '\0' || v < 0 || static_cast<std::uint64_t>(v) >= vertices)
              return "PLY face vertex index out of range";
          }
        }
      }
    }
    return {};
  }
  const bool be = format == "binary_big_endian";
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + std::min(pos, bytes.size());
  std::size_t off = 0;
  for (const Element& e : elements) {
    std::size_t min_stride = 0;
    bool fixed = true;
    for (const Property& p : e.properties) {
      min_stride += p.count_size > 0 ? p.count_size : p.size;
      fixed = fixed && p.count_size == 0;
    }
    if (min_stride == 0) continue;
    if (e.count > (size - off) / min_stride) return "PLY declares more items than the file holds";
    if (fixed) {
      off += e.count * min_stride;
      continue;
    }
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const Property& p : e.properties) {
        if (p.count_size == 0) {
          if (size - off < p.size) return "PLY binary data truncated";
          off += p.size;
          continue;
        }
        if (size - off < p.count_size) return "PLY binary data truncated";
        const std::uint64_t n = load_uint(data + off, p.count_size, be);
        off += p.count_size;
        if (n > (size - off) / p.size) return "PLY list longer than the file holds";
        if (p.face_index && n < 3) return "PLY face with fewer than 3 vertices";
        if (p.face_index && !p.is_float) {
          for (std::uint64_t j = 0; j < n; ++j) {
            const std::uint64_t v = load_uint(data + off + j * p.size, p.size, be);
            const bool negative = p.is_signed && (v >> (8 * p.size - 1)) != 0;
            if (negative || v >= vertices) return "PLY face vertex index out of range";
          }
        }
        off += n * p.size;
      }
    }
  }
  return {};
}

// A binary STL holds 84 header bytes and 50 per triangle; its count must fit the file.
std::string check_stl(const std::string& bytes) {
  std::uint32_t declared = 0;
  if (bytes.size() >= 84) std::memcpy(&declared, bytes.data() + 80, 4);
  const bool binary_size = bytes.size() >= 84 && (bytes.size() - 84) / 50 == declared;
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && bytes.compare(first, 5, "solid") == 0 && !binary_size)
    return {};  // ASCII
  if (bytes.size() < 84) return "binary STL shorter than its 84-byte header";
  if (declared > (bytes.size() - 84) / 50) {
    return "binary STL declares " + std::to_string(declared) + " triangles, the file holds " +
           std::to_string((bytes.size() - 84) / 50);
  }
  return {};
}

// Checks the counts a PLY or STL declares against the file. Returns an empty string if they fit.
std::string check_counts(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  if (bytes.rfind("ply", 0) == 0) return check_ply(bytes);
  if (ext == ".stl") return check_stl(bytes);
  return {};
}

}  // namespace

MeshLoadResult read_mesh_file(const std::string& path, double scale) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return failure(path, "file not found");
  if (!std::filesystem::is_regular_file(path, ec)) return failure(path, "not a regular file");
  if (!(scale > 0) || !std::isfinite(scale)) return failure(path, "scale must be a positive number");

  if (const std::string bad = check_counts(path); !bad.empty()) return failure(path, bad);

  Assimp::Importer importer;
  // Keep only positions and faces; drop normals, UVs and the like before they split vertices.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
                                  aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                  aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS |
                                  aiComponent_MATERIALS);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                aiProcess_PreTransformVertices | aiProcess_FindDegenerates | aiProcess_SortByPType);
  if (scene == nullptr) {
    const std::string why = importer.GetErrorString();
    return failure(path, why.empty() ? "unreadable" : why);
  }
  if (scene->mNumMeshes == 0) return failure(path, "no meshes in file");

  MeshLoadResult result;
  SurfaceMesh& mesh = result.mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if ((am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;  // points or lines
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      const Eigen::Vector3d q(scale * p.x, scale * p.y, scale * p.z);
      if (!q.allFinite()) return failure(path, "vertex " + std::to_string(v) + " is not finite");
      if (q.cwiseAbs().maxCoeff() > 1000.0)
        return failure(path, "vertex " + std::to_string(v) + " beyond +-1000 m (scaled)");
      mesh.vertices.push_back(q);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.faces.push_back({base + static_cast<int>(face.mIndices[0]),
                            base + static_cast<int>(face.mIndices[1]),
                            base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh.faces.empty()) return failure(path, "no triangles in file");
  return result;
}

MeshLoadResult load_mesh_file(const std::string& path, double scale) {
  MeshLoadResult result = read_mesh_file(path, scale);
  if (!result.ok()) return result;
  SurfaceMesh& mesh = result.mesh;
  if (compute_mass_properties(mesh).volume < 0) flip_faces(mesh);
  if (const std::string problem = check_closed_mesh(mesh); !problem.empty()) return failure(path, problem);
  return result;
}

}  // namespace gk::sim
