#include "host/pipeline/pick_report.hpp"

#include <cmath>

#include "host/link/vocabulary.hpp"

namespace gk::host::pipeline {
namespace {

using json = nlohmann::json;

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}
json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json pose_json(const Eigen::Isometry3d& p) {
  Eigen::Quaterniond q(p.rotation());
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({p(r, 0), p(r, 1), p(r, 2)}));
  return {{"position", vec(p.translation())},
          {"quaternion_wxyz", json::array({q.w(), q.x(), q.y(), q.z()})},
          {"rotation", rows}};
}

json wire_pose_json(const hal::Pose& p) {
  return {{"xyz", p.position_m}, {"wxyz", p.orientation_wxyz}};
}

}  // namespace

json hypothesis_json(const grasp::GraspHypothesis& h) {
  json rejections = json::array();
  for (const auto& r : h.rejections)
    rejections.push_back({{"filter", grasp::to_string(r.filter)}, {"reason", r.reason}});
  const auto& s = h.score;
  return {{"id", h.id},
          {"valid", h.valid()},
          {"box", h.box},
          {"face", h.face},
          {"orientation", h.orientation},
          {"type", grasp::to_string(h.type)},
          {"grasp", pose_json(h.grasp)},
          {"pregrasp", pose_json(h.pregrasp)},
          {"approach", vec(h.approach)},
          {"closing", vec(h.closing)},
          {"object_width", h.object_width},
          {"object_depth", h.object_depth},
          {"opening_width", h.opening_width},
          {"grasp_depth", h.grasp_depth},
          {"execution",
           {{"approach_until_contact", h.execution.approach_until_contact},
            {"backoff", h.execution.backoff},
            {"approach_distance", h.execution.approach_distance}}},
          {"score",
           {{"evaluated", s.evaluated},
            {"total", num(s.total)},
            {"epsilon", s.epsilon},
            {"volume", s.volume},
            {"force_closure", s.force_closure},
            {"reach_rating", s.reach_rating},
            {"posture_distance", num(s.posture_distance)},
            {"ik_position_error", num(s.ik_position_error)},
            {"joints", s.evaluated ? json(s.joints) : json(nullptr)}}},
          {"rejections", rejections}};
}

json plan_json(const PickPlan& p) {
  json rejected = json::object();
  for (std::size_t i = 0; i < grasp::kAllFilters.size(); ++i) {
    rejected[grasp::to_string(grasp::kAllFilters[i])] =
        p.plan.applied[i] ? json(p.plan.rejected_by[i]) : json(nullptr);
  }
  const std::vector<BoxId> leaves = p.tree.leaves();
  // Why each hypothesis on the task's box was rejected (what a failed plan needs explained).
  json target = json::array();
  for (const auto& h : p.plan.hypotheses) {
    if (h.box != p.plan.target_box || h.valid()) continue;
    json reasons = json::array();
    for (const auto& r : h.rejections)
      reasons.push_back(std::string(grasp::to_string(r.filter)) + ": " + r.reason);
    target.push_back(
        {{"id", h.id}, {"face", h.face}, {"orientation", h.orientation}, {"rejections", reasons}});
  }
  return {{"points", p.tree.points.cols()},
          {"boxes", p.tree.boxes.size()},
          {"leaves", leaves.size()},
          {"leaf_ids", leaves},
          {"target_box", p.plan.target_box},
          {"hypotheses", p.plan.hypotheses.size()},
          {"valid", p.valid},
          {"rejected_by", rejected},
          {"decompose_s", p.decompose_s},
          {"plan_s", p.plan_s},
          {"best", p.best() ? hypothesis_json(*p.best()) : json(nullptr)},
          {"target_box_rejected", target}};
}

json grasp_command_json(const hal::GraspCommand& c) {
  return {{"id", c.id},
          {"pre_grasp", wire_pose_json(c.pre_grasp)},
          {"grasp", wire_pose_json(c.grasp)},
          {"approach", c.approach},
          {"opening_m", c.opening_m},
          {"force_limit_n", c.force_limit_n},
          {"type", link::to_string(c.type)}};
}

std::vector<RenderSegment> hypothesis_segments(const grasp::GraspHypothesis& h,
                                               const grasp::GripperModel& gripper, double arrow_length_m) {
  const Eigen::Vector3d tcp = h.grasp.translation();
  const Eigen::Vector3d z = h.approach.normalized(), y = h.closing.normalized();
  const double half = 0.5 * h.opening_width;
  const double palm = gripper.finger_length - 0.5 * gripper.pad_length;  // TCP -> palm along -z
  const double tip = 0.5 * gripper.pad_length;                           // TCP -> finger tip along +z
  std::vector<RenderSegment> s;
  const Eigen::Vector3d face = tcp - h.grasp_depth * z;
  s.push_back({face - arrow_length_m * z, face, {220, 30, 30}, 3});  // approach
  for (const double side : {-1.0, 1.0}) {                            // fingers
    s.push_back({tcp + side * half * y - palm * z, tcp + side * half * y + tip * z, {40, 40, 40}, 3});
  }
  s.push_back({tcp - half * y - palm * z, tcp + half * y - palm * z, {40, 40, 40}, 2});  // palm
  s.push_back({tcp - half * y, tcp - 0.3 * half * y, {30, 60, 220}, 2});                 // closing
  s.push_back({tcp + half * y, tcp + 0.3 * half * y, {30, 60, 220}, 2});
  return s;
}

void render_pick_png(const PickPlan& p, const grasp::GraspHypothesis* chosen,
                     const grasp::GripperModel& gripper, const Eigen::Vector3d& view_direction,
                     const std::string& path) {
  RenderOptions o;
  o.width = 800;
  o.height = 600;
  o.view_direction = view_direction;
  o.point_radius = 2;
  if (chosen) {
    const Eigen::Vector3d lo = p.tree.points.rowwise().minCoeff(), hi = p.tree.points.rowwise().maxCoeff();
    o.segments = hypothesis_segments(*chosen, gripper, 0.3 * (hi - lo).norm());
  }
  render_png(p.tree, path, o);
}

}  // namespace gk::host::pipeline
