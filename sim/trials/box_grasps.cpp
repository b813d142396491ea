#include "sim/trials/box_grasps.hpp"

#include <exception>

#include "host/learn/grasp_features.hpp"
#include "host/link/wire_pose.hpp"
#include "host/pipeline/grasp_command.hpp"
#include "host/pipeline/pick_planner.hpp"
#include "host/pipeline/sensor_view.hpp"
#include "sim/devices/noise.hpp"
#include "sim/trials/object_points.hpp"

namespace gk::sim::trials {

namespace {

// The PG70 as the planner models it: the cell's gripper datasheet, the TCP where the plant has it.
host::pipeline::GripperGeometry gripper_geometry(const Eigen::Isometry3d& flange_to_tcp) {
  const PlantConfig cell;
  host::pipeline::GripperGeometry g;
  g.stroke_m = cell.gripper.max_opening_m;
  g.finger_length_m = cell.gripper.finger_length_m;
  g.pad_height_m = cell.gripper.pad_height_m;
  g.pad_width_m = cell.gripper.pad_width_m;
  g.tcp_offset_m = flange_to_tcp.translation().z();
  return g;
}

std::uint8_t rejection_bits(const host::grasp::GraspHypothesis& h) {
  std::uint8_t bits = 0;
  for (std::size_t f = 0; f < host::grasp::kAllFilters.size(); ++f)
    if (h.rejected_by(host::grasp::kAllFilters[f])) bits = static_cast<std::uint8_t>(bits | (1u << f));
  return bits;
}

}  // namespace

BoxGrasps::BoxGrasps(const BoxGraspConfig& config)
    : config_(config), flange_to_tcp_(cell_flange_to_tcp(host::dataset::Effector::kGripper)) {}

void BoxGrasps::prepare(const TrialObject& object, std::uint64_t seed) {
  grasps_.clear();
  failure_.clear();
  const PlantConfig cell;
  const Eigen::Isometry3d base = cell.arm.base_pose;
  host::pipeline::SensorViewConfig view;
  const Eigen::Vector3d target = object.config.pose.translation();
  view.camera = host::pipeline::make_camera(base * config_.camera_in_base, target, config_.noise_sigma_m,
                                            derive_seed(seed, "box-view:" + object.id));
  view.table_z = cell.table.top_z;
  host::pipeline::SensorView sensed;
  try {
    sensed = host::pipeline::sense_object(object_mesh_in_world(object), view);
  } catch (const std::exception& e) {
    failure_ = e.what();
    return;
  }
  const host::pipeline::GripperGeometry gripper = gripper_geometry(flange_to_tcp_);
  const host::pipeline::PickPlannerConfig pc =
      host::pipeline::pick_config(gripper, base, view.camera.position, -sensed.table.offset);
  const host::pipeline::PickPlan plan = host::pipeline::plan_pick(sensed.object, pc);
  host::link::CommandFrames frames;
  frames.base_in_world = base;
  frames.flange_to_tcp = flange_to_tcp_;
  host::pipeline::CommandOptions co;
  co.stroke_m = gripper.stroke_m;
  co.force_limit_n = config_.force_n;

  std::vector<int> order;
  if (config_.valid_only) {
    order = plan.plan.ranking;
  } else {
    for (const auto& h : plan.plan.hypotheses) order.push_back(h.id);
  }
  for (int id : order) {
    const host::grasp::GraspHypothesis& h = plan.plan.hypotheses[static_cast<std::size_t>(id)];
    TrialGrasp g;
    g.grasp = h.grasp;
    g.approach_distance_m = (h.grasp.translation() - h.pregrasp.translation()).norm();
    g.opening_m = host::pipeline::to_grasp_command(h, frames, co).opening_m;
    g.force_n = config_.force_n;
    g.source = kind();
    g.passed_filters = h.valid();
    g.rejected_by = rejection_bits(h);
    g.face = host::learn::grasp_face(plan.tree.box(h.box), h, plan.plan.ranking);
    grasps_.push_back(g);
  }
  if (grasps_.empty())
    failure_ = "the box planner made no hypotheses (" + plan.plan.rejection_summary() + ")";
}

}  // namespace gk::sim::trials
