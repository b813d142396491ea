#include "sim/trials/rest_pose.hpp"

#include <cmath>
#include <memory>
#include <sstream>

#include "sim/plant/plant.hpp"

namespace gk::sim {

Eigen::Isometry3d table_placement(const ObjectSpec& spec, double x, double y, double yaw,
                                  double table_top_z) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, y, table_top_z - object_bounds(spec.config).min().z());
  return pose;
}

PlantConfig object_only_plant(const ObjectSpec& spec, const Eigen::Isometry3d& pose) {
  PlantConfig c;
  c.tool = ToolKind::kNone;
  ObjectConfig o = spec.config;
  o.pose = pose;
  o.fixed = false;
  c.objects = {std::move(o)};
  return c;
}

SettleResult settle_on_table(const ObjectSpec& spec, double x, double y, double yaw,
                             const SettleOptions& opt) {
  SettleResult r;
  r.start = table_placement(spec, x, y, yaw, opt.table_top_z);
  PlantConfig c = object_only_plant(spec, r.start);
  c.table.top_z = opt.table_top_z;
  std::unique_ptr<Plant> built;
  try {
    built = std::make_unique<Plant>(c);
  } catch (const PlantError& e) {
    throw ObjectError(spec.id + ": " + e.what());
  }
  Plant& plant = *built;
  const int steps = static_cast<int>(std::ceil(opt.max_time_s / opt.step_s - 1e-9));
  double still_since = -1;
  for (int k = 0; k < steps; ++k) {
    if (plant.step(opt.step_s) != Status::kOk) {
      r.fault = plant.fault_reason();
      break;
    }
    const Twist v = plant.object_velocity(0);
    r.angular_rad_s = v.head<3>().norm();
    r.speed_m_s = v.tail<3>().norm();
    const bool still = r.speed_m_s < opt.speed_m_s && r.angular_rad_s < opt.angular_rad_s;
    if (!still) {
      still_since = -1;
      continue;
    }
    if (still_since < 0) still_since = plant.time();
    if (plant.time() - still_since >= opt.hold_s - 1e-9) {
      r.settled = true;
      break;
    }
  }
  r.settle_time_s = plant.time();
  r.pose = plant.object_pose(0);
  r.real_time_factor = plant.stats().real_time_factor();
  return r;
}

Eigen::Isometry3d rest_pose(const ObjectSpec& spec, double x, double y, double yaw) {
  const SettleResult r = settle_on_table(spec, x, y, yaw);
  if (!r.fault.empty()) throw ObjectError(spec.id + ": plant fault while settling: " + r.fault);
  if (!r.settled) {
    std::ostringstream o;
    o << spec.id << ": still moving after " << SettleOptions{}.max_time_s << " s (" << r.speed_m_s << " m/s, "
      << r.angular_rad_s << " rad/s)";
    throw ObjectError(o.str());
  }
  return r.pose;
}

}  // namespace gk::sim
