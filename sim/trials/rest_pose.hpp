#pragma once
// Where an object comes to rest on the table: the object alone in a plant (no tool, so the arm cannot touch
// it), placed with its lowest point on the table top at (x, y) and turned by yaw about z, then simulated
// until it stops. Deterministic: the same spec and placement give the same pose. Not real-time code (builds
// a plant, about 0.1 to 1 s of wall time per call).

#include <Eigen/Geometry>
#include <string>

#include "sim/plant/plant_config.hpp"
#include "sim/trials/object_spec.hpp"

namespace gk::sim {

struct SettleOptions {
  double max_time_s = 2.0;      // virtual time allowed to come to rest
  double speed_m_s = 0.005;     // at rest: object-origin speed below this ...
  double angular_rad_s = 0.05;  // ... and angular speed below this ...
  double hold_s = 0.1;          // ... for this long
  double step_s = 1e-3;         // plant step
  double table_top_z = 0.0;     // m
};

struct SettleResult {
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();  // placement, world
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();   // object frame in world at the end
  bool settled = false;                                     // at rest within max_time_s
  double settle_time_s = 0;     // virtual time when the rest condition first held for hold_s (or the end)
  double speed_m_s = 0;         // at the end
  double angular_rad_s = 0;     // at the end
  double real_time_factor = 0;  // virtual / wall time of the plant steps
  std::string fault;            // plant fault reason, empty if none
};

// The placement: lowest point of the object's parts on the table top at (x, y), yaw about world z.
Eigen::Isometry3d table_placement(const ObjectSpec& spec, double x, double y, double yaw,
                                  double table_top_z = 0);

// The plant of a settle run: default table, no tool, this one object at `pose`.
PlantConfig object_only_plant(const ObjectSpec& spec, const Eigen::Isometry3d& pose);

SettleResult settle_on_table(const ObjectSpec& spec, double x, double y, double yaw,
                             const SettleOptions& options = {});

// The object's pose after settling at (x, y) with that yaw (default options). Throws ObjectError
// "ID: ..." if the plant faults or the object is still moving after max_time_s.
Eigen::Isometry3d rest_pose(const ObjectSpec& spec, double x, double y, double yaw);

}  // namespace gk::sim
