// Occlusion, blocked edges and 2.5D projections of leaf faces.
#include "host/decomposition/face_annotation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace gk::host {
namespace {

bool inside_grown(const Box& b, const Eigen::Vector3d& p, double tol) {
  const Eigen::Vector3d q = b.axes * (p - b.center);
  return (q.cwiseAbs() - 0.5 * b.extents).maxCoeff() <= tol;
}

std::uint8_t grey(float depth, double max_depth) {
  if (std::isnan(depth)) return 0;
  if (!(max_depth > 0.0)) return 255;
  const double r = std::clamp(static_cast<double>(depth) / max_depth, 0.0, 1.0);
  return static_cast<std::uint8_t>(255 - static_cast<int>(std::lround(254.0 * r)));
}

}  // namespace

ProjectionImage project_onto_face(const BoxTree& tree, const Box& box, int face,
                                  const FaceAnnotationOptions& options) {
  ProjectionImage img;
  if (face < 0 || face > 5) throw std::invalid_argument("project_onto_face: face index must be 0..5");
  const Face& f = box.faces[static_cast<std::size_t>(face)];
  const double du = f.dimensions(0), dv = f.dimensions(1);
  img.max_depth = box.extents(face / 2);
  const double larger = std::max(du, dv);
  const int cap = std::max(options.max_image_size, 1);
  img.pixel_size = std::max(options.pixel_size, larger / cap);
  if (!(img.pixel_size > 0.0)) img.pixel_size = 1e-3;
  img.width = std::clamp(static_cast<int>(std::ceil(du / img.pixel_size)), 1, cap);
  img.height = std::clamp(static_cast<int>(std::ceil(dv / img.pixel_size)), 1, cap);
  img.depth.assign(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height),
                   std::numeric_limits<float>::quiet_NaN());
  img.grid.fill(std::numeric_limits<float>::infinity());
  constexpr int G = ProjectionImage::kGrid;
  const Eigen::Vector3d origin = f.corners[0];
  for (std::uint32_t i : box.point_indices) {
    const Eigen::Vector3d p = tree.points.col(i);
    const double depth = std::clamp((f.center - p).dot(f.normal), 0.0, img.max_depth);
    const double u = (p - origin).dot(f.u), v = (p - origin).dot(f.v);
    const int px = std::clamp(static_cast<int>(u / img.pixel_size), 0, img.width - 1);
    const int py = std::clamp(static_cast<int>(v / img.pixel_size), 0, img.height - 1);
    float& d = img.depth[static_cast<std::size_t>(py) * static_cast<std::size_t>(img.width) +
                         static_cast<std::size_t>(px)];
    if (std::isnan(d) || depth < d) d = static_cast<float>(depth);
    const int gx = du > 0 ? std::clamp(static_cast<int>(u / du * G), 0, G - 1) : 0;
    const int gy = dv > 0 ? std::clamp(static_cast<int>(v / dv * G), 0, G - 1) : 0;
    const float nd = img.max_depth > 0 ? static_cast<float>(depth / img.max_depth) : 0.0f;
    float& g = img.grid[static_cast<std::size_t>(gy * G + gx)];
    g = std::min(g, nd);
  }
  for (float& g : img.grid) {
    if (std::isinf(g)) g = 1.0f;
  }
  return img;
}

void annotate_faces(BoxTree& tree, const FaceAnnotationOptions& options) {
  std::vector<BoxId> leaves;
  for (Box& b : tree.boxes) {
    for (Face& f : b.faces) {
      f.occluded = false;
      f.blocked_edges = {false, false, false, false};
      f.projection = ProjectionImage();
    }
    if (b.leaf) leaves.push_back(b.id);
  }
  constexpr int S = 7;
  const double tol = options.contact_tolerance;
  for (BoxId id : leaves) {
    Box& b = tree.box(id);
    for (Face& f : b.faces) {
      int covered = 0;
      for (int i = 0; i < S; ++i) {
        for (int j = 0; j < S; ++j) {
          const double su = ((i + 0.5) / S - 0.5) * f.dimensions(0),
                       sv = ((j + 0.5) / S - 0.5) * f.dimensions(1);
          const Eigen::Vector3d p = f.center + su * f.u + sv * f.v + tol * f.normal;
          for (BoxId other : leaves) {
            if (other != id && inside_grown(tree.box(other), p, tol)) {
              ++covered;
              break;
            }
          }
        }
      }
      f.occluded = leaves.size() > 1 && covered >= options.occlusion_fraction * S * S;
    }
    for (Face& f : b.faces) {
      for (int e = 0; e < 4; ++e) {
        f.blocked_edges[static_cast<std::size_t>(e)] =
            b.faces[static_cast<std::size_t>(f.edge_neighbour[static_cast<std::size_t>(e)])].occluded;
      }
    }
    if (options.projections) {
      for (int k = 0; k < 6; ++k)
        b.faces[static_cast<std::size_t>(k)].projection = project_onto_face(tree, b, k, options);
    }
  }
}

void write_pgm(const ProjectionImage& image, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << "P5\n" << image.width << ' ' << image.height << "\n255\n";
  std::vector<char> row(static_cast<std::size_t>(image.width));
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      row[static_cast<std::size_t>(x)] = static_cast<char>(
          grey(image.depth[static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) +
                           static_cast<std::size_t>(x)],
               image.max_depth));
    }
    out.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

void write_projection_pgms(BoxTree& tree, const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw std::runtime_error(directory + ": cannot create directory (" + ec.message() + ")");
  for (Box& b : tree.boxes) {
    if (!b.leaf) continue;
    for (Face& f : b.faces) {
      if (f.projection.empty()) continue;
      const std::string name = "box" + std::to_string(b.id) + "_face" + std::to_string(f.index) + ".pgm";
      const std::string path = (std::filesystem::path(directory) / name).string();
      write_pgm(f.projection, path);
      f.projection.pgm_path = path;
    }
  }
}

}  // namespace gk::host
