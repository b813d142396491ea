#include "host/tactile/exploration_supervisor.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <limits>

#include <libqhull_r/libqhull_r.h>

namespace gk::host {
namespace {

FILE* quiet_stream() {
  static FILE* f = std::fopen("/dev/null", "w");
  return f;
}

}  // namespace

Status convex_hull_faces(const std::vector<Eigen::Vector3d>& points, std::vector<HullFace>* faces) {
  faces->clear();
  if (points.size() < 4 || points.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3)) {
    return Status::kInvalid;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    if (!p.allFinite()) return Status::kInvalid;
    mean += p;
  }
  mean /= static_cast<double>(points.size());
  std::vector<coordT> coords(3 * points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + static_cast<std::size_t>(k)] = points[i](k) - mean(k);

  Status status = Status::kUnsupported;
  for (const char* options : {"qhull Qt", "qhull QJ"}) {
    qhT qh_storage;
    qhT* qh = &qh_storage;
    qh_zero(qh, quiet_stream());
    char cmd[32];
    std::snprintf(cmd, sizeof cmd, "%s", options);
    const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, cmd,
                                      nullptr, quiet_stream());
    if (exitcode == 0) {
      facetT* facet;
      FORALLfacets {
        if (facet->upperdelaunay) continue;
        HullFace f;
        int k = 0;
        vertexT* vertex;
        vertexT** vertexp;
        FOREACHvertex_(facet->vertices) {
          if (k < 3) {
            const int id = qh_pointid(qh, vertex->point);
            f.vertices[static_cast<std::size_t>(k)] = points[static_cast<std::size_t>(id)];
          }
          ++k;
        }
        if (k != 3) continue;  // "Qt" and "QJ" give simplicial facets
        f.centroid = (f.vertices[0] + f.vertices[1] + f.vertices[2]) / 3.0;
        const Eigen::Vector3d c = (f.vertices[1] - f.vertices[0]).cross(f.vertices[2] - f.vertices[0]);
        f.area_m2 = 0.5 * c.norm();
        Eigen::Vector3d n(facet->normal[0], facet->normal[1], facet->normal[2]);
        f.normal = n.normalized();
        faces->push_back(f);
      }
      status = Status::kOk;
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (status == Status::kOk) break;
    faces->clear();
  }
  std::stable_sort(faces->begin(), faces->end(),
                   [](const HullFace& a, const HullFace& b) { return a.area_m2 > b.area_m2; });
  return status;
}

ExplorationSupervisor::ExplorationSupervisor(const ExplorationSupervisorConfig& config)
    : config_(config), next_id_(config.first_id) {
  if (config_.faces > hal::kMaxAttractors) config_.faces = hal::kMaxAttractors;
}

std::optional<hal::ExploreCommand> ExplorationSupervisor::update(TimeNs now_ns, const ContactSet& contacts) {
  if (last_ns_ && now_ns - *last_ns_ < config_.interval_ns) return std::nullopt;
  if (contacts.counters().stored == last_stored_ && last_ns_) return std::nullopt;
  if (contacts.size() < config_.min_points) return std::nullopt;
  last_ns_ = now_ns;
  last_stored_ = contacts.counters().stored;
  return command_now(contacts);
}

std::optional<hal::ExploreCommand> ExplorationSupervisor::command_now(const ContactSet& contacts) {
  if (contacts.size() < config_.min_points || contacts.size() < 4) return std::nullopt;
  scratch_.clear();
  for (const auto& c : contacts.points()) scratch_.push_back(c.position);
  ++counters_.updates;
  if (convex_hull_faces(scratch_, &hull_) != Status::kOk) {
    ++counters_.hull_failures;
    return std::nullopt;
  }
  selected_.clear();
  hal::ExploreCommand cmd;
  for (const HullFace& f : hull_) {
    if (selected_.size() >= config_.faces) break;
    const Eigen::Vector3d centre = f.centroid + config_.centre_offset_m * f.normal;
    if (f.area_m2 < config_.min_face_area_m2 ||
        contacts.nearest_within_density_radius(centre) < config_.min_centre_distance_m) {
      ++counters_.faces_skipped;
      continue;
    }
    selected_.push_back(f);
    cmd.attractors_m[cmd.count] = {centre.x(), centre.y(), centre.z()};
    ++cmd.count;
  }
  if (cmd.count == 0) return std::nullopt;
  cmd.id = next_id_++;
  ++counters_.commands;
  return cmd;
}

}  // namespace gk::host
