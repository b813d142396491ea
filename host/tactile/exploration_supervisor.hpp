#pragma once
// Exploration supervisor: at fixed intervals, triangulate the contact point set by its 3D
// convex hull (qhull, triangulated facets) and send attractors at the centres of the largest faces back
// to the firmware as an ExploreCommand (which replaces the previous host attractors there).
//
// Large hull triangles span the regions where no contact was made yet; their centroids lie just inside
// the object's (convex) surface, so the field pulls a fingertip onto the unexplored patch and the new
// contact closes the gap. Faces whose centre is within min_centre_distance_m of a stored contact are
// skipped (nothing to learn there). An optional offset moves a centre along the face's outward normal.
// Units: m, ns (firmware clock). Host code (allocates).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "hal/api/devices/host_messages.hpp"
#include "hal/base/status.hpp"
#include "hal/base/time.hpp"
#include "host/tactile/contact_set.hpp"

namespace gk::host {

struct HullFace {
  std::array<Eigen::Vector3d, 3> vertices{};
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // outward
  double area_m2 = 0.0;
};

// Triangulated convex hull of the points (qhull "Qt"; retried joggled "QJ" when degenerate).
// kInvalid for fewer than 4 points or a non-finite one, kUnsupported when qhull fails (e.g. all
// points coplanar even when joggled). Faces sorted by area, largest first.
Status convex_hull_faces(const std::vector<Eigen::Vector3d>& points, std::vector<HullFace>* faces);

struct ExplorationSupervisorConfig {
  DurationNs interval_ns = 1'000'000'000;  // between two commands
  std::size_t faces = 10;                  // attractors per command (<= hal::kMaxAttractors)
  std::size_t min_points = 8;              // no command below this many contacts
  double min_face_area_m2 = 2e-5;          // smaller faces are explored already
  double min_centre_distance_m = 0.006;
  double centre_offset_m = 0.0;  // along the outward face normal (negative: inwards)
  std::uint32_t first_id = 1;
};

struct ExplorationSupervisorCounters {
  std::uint64_t updates = 0;   // hulls computed
  std::uint64_t commands = 0;  // ExploreCommands produced
  std::uint64_t hull_failures = 0;
  std::uint64_t faces_skipped = 0;  // too small or next to a contact
};

class ExplorationSupervisor {
 public:
  explicit ExplorationSupervisor(const ExplorationSupervisorConfig& config = {});

  // Called as often as convenient; computes a command when interval_ns passed since the last one and
  // the set has grown since. Returns the command to send, if any.
  std::optional<hal::ExploreCommand> update(TimeNs now_ns, const ContactSet& contacts);
  // Computes a command now, whatever the interval (nullopt without enough points or faces).
  std::optional<hal::ExploreCommand> command_now(const ContactSet& contacts);

  const std::vector<HullFace>& last_hull() const { return hull_; }
  const std::vector<HullFace>& last_selected() const { return selected_; }
  const ExplorationSupervisorCounters& counters() const { return counters_; }
  const ExplorationSupervisorConfig& config() const { return config_; }

 private:
  ExplorationSupervisorConfig config_;
  std::optional<TimeNs> last_ns_;
  std::uint64_t last_stored_ = 0;
  std::uint32_t next_id_;
  std::vector<HullFace> hull_;
  std::vector<HullFace> selected_;
  std::vector<Eigen::Vector3d> scratch_;
  ExplorationSupervisorCounters counters_;
};

}  // namespace gk::host
