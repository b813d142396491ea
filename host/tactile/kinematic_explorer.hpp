#pragma once
// A kinematic exploration loop without physics, for tests, benchmarks and offline parameter studies:
// the five RCPs are spheres (fingertip radius, a larger palm sphere for the TCP) that move by the
// firmware field's velocity directly (x += v dt); an RCP that reaches the object's surface reports a
// contact (closest surface point, outward normal, optionally noisy) and is put back on the surface.
// The host side runs as it would on the link: every contact sample goes into a ContactSet, and the
// ExplorationSupervisor's commands go back into the field (set_host_attractors).
// Objects: implicit sphere or box; an optional table plane that nothing passes (and that is not
// recorded as contact: the firmware would see it, the affordances should not).
// Units: m, s. Host code (allocates at construction; the field step itself does not).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "firmware/control/potential_field.hpp"
#include "host/tactile/affordances.hpp"
#include "host/tactile/contact_set.hpp"
#include "host/tactile/exploration_supervisor.hpp"

namespace gk::host {

struct ImplicitObject {
  enum class Kind : std::uint8_t { kSphere, kBox };
  Kind kind = Kind::kSphere;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.05);  // box; a sphere uses x as radius

  // Signed distance of p to the surface (negative inside), the closest surface point and its outward normal.
  double signed_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest, Eigen::Vector3d* normal) const;
};

// Signed distance of p to an object's surface (negative inside), its closest surface point and outward
// normal.
using SurfaceFunction =
    std::function<double(const Eigen::Vector3d& p, Eigen::Vector3d* closest, Eigen::Vector3d* normal)>;

struct KinematicExplorerConfig {
  ImplicitObject object;
  SurfaceFunction surface;  // when set, used instead of `object` (composite shapes)
  std::function<void(const TactileContact&)> on_contact;  // every fingertip contact sample, as streamed
  fw::PotentialFieldConfig field{};
  fw::ExplorationBox box{};  // the rough object estimate for the initial grid
  std::array<Eigen::Vector3d, fw::kRcpCount> start{};
  std::array<double, fw::kRcpCount> radius{0.014, 0.014, 0.014, 0.014, 0.04};
  double dt_s = 0.01;  // control step
  double contact_tolerance_m = 1e-4;
  double normal_noise = 0.0;  // std-dev of each normal component before renormalising
  std::uint64_t seed = 1;
  bool table = false;
  double table_z = 0.0;
  bool supervisor = true;
  ExplorationSupervisorConfig supervisor_config{};
  ContactSetConfig contacts{};
  std::size_t trace_every = 0;  // record RCP positions every n steps (0: never)
};

struct KinematicExplorerStats {
  std::uint64_t steps = 0;
  std::uint64_t contact_samples = 0;  // RCP-object touches reported to the field
  std::uint64_t explore_commands = 0;
  std::uint64_t small_reconfigurations = 0;
  std::uint64_t large_reconfigurations = 0;
};

// The standard scene (tests, the plot in docs/tactile-exploration.md, benchmarks): a sphere of radius
// 50 mm or a 60 x 100 x 80 mm box centred at (0.5, 0, 0.15) standing on a table, a rough object estimate
// 1 cm off for the exploration box (clipped at the table), the fingertips 15 cm above the object in a
// hand-like layout, the TCP 10 cm above them, 10 ms control steps.
KinematicExplorerConfig table_scene(ImplicitObject::Kind kind);

class KinematicExplorer {
 public:
  explicit KinematicExplorer(const KinematicExplorerConfig& config);

  // Lays the initial field. kOk or the field's init status.
  fw::FieldInitResult start();
  void step();
  void run(std::size_t steps);
  // Replaces the host attractors of the field (as an ExploreCommand would); the field's status.
  Status set_host_attractors(const std::vector<Eigen::Vector3d>& points);

  const fw::PotentialField& field() const { return *field_; }
  const ContactSet& contacts() const { return contacts_; }
  const ExplorationSupervisor& supervisor() const { return supervisor_; }
  const std::array<Eigen::Vector3d, fw::kRcpCount>& positions() const { return x_; }
  const std::vector<std::array<Eigen::Vector3d, fw::kRcpCount>>& trace() const { return trace_; }
  const KinematicExplorerStats& stats() const { return stats_; }
  // The contact set as oriented points, for find_affordances().
  std::vector<OrientedPoint> oriented_points() const;

 private:
  KinematicExplorerConfig config_;
  std::unique_ptr<fw::PotentialField> field_;
  ContactSet contacts_;
  ExplorationSupervisor supervisor_;
  std::array<Eigen::Vector3d, fw::kRcpCount> x_{};
  std::vector<std::array<Eigen::Vector3d, fw::kRcpCount>> trace_;
  std::uint64_t rng_;
  TimeNs now_ns_ = 0;
  KinematicExplorerStats stats_;
  double gauss();
  double surface(const Eigen::Vector3d& p, Eigen::Vector3d* c, Eigen::Vector3d* n) const {
    return config_.surface ? config_.surface(p, c, n) : config_.object.signed_distance(p, c, n);
  }
};

}  // namespace gk::host
