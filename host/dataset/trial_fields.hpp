#pragma once
// The stored fields of a TrialRecord, in file order, each with its dataset name in /trials
// (docs/datasets.md). One table serves the file writer, the reader and the record comparison, so a field
// added to TrialRecord is added here once. The contacts are not in it (CSR datasets, trial_file.cpp).

#include "host/dataset/trial_record.hpp"

namespace gk::host::dataset {

// Calls visit(name, get) for every field; get(record) returns a reference to the field of a const or
// non-const record (a scalar, an enum, a bool, a std::string or a std::array of numbers).
template <class Visit>
void visit_trial_fields(Visit&& visit) {
  visit(
      "key", [](auto& r) -> auto& { return r.key; });
  visit(
      "object_id", [](auto& r) -> auto& { return r.object_id; });
  visit(
      "seed", [](auto& r) -> auto& { return r.seed; });
  visit(
      "index", [](auto& r) -> auto& { return r.index; });
  visit(
      "effector", [](auto& r) -> auto& { return r.effector; });
  visit(
      "source", [](auto& r) -> auto& { return r.source; });
  visit(
      "parent_index", [](auto& r) -> auto& { return r.parent_index; });
  visit(
      "object_pose_xyz", [](auto& r) -> auto& { return r.object_pose.xyz; });
  visit(
      "object_pose_wxyz", [](auto& r) -> auto& { return r.object_pose.wxyz; });
  visit(
      "object_mass_kg", [](auto& r) -> auto& { return r.object_mass_kg; });
  visit(
      "object_friction", [](auto& r) -> auto& { return r.object_friction; });
  visit(
      "object_size_m", [](auto& r) -> auto& { return r.object_size_m; });
  visit(
      "grasp_pose_xyz", [](auto& r) -> auto& { return r.grasp_pose.xyz; });
  visit(
      "grasp_pose_wxyz", [](auto& r) -> auto& { return r.grasp_pose.wxyz; });
  visit(
      "pregrasp_pose_xyz", [](auto& r) -> auto& { return r.pregrasp_pose.xyz; });
  visit(
      "pregrasp_pose_wxyz", [](auto& r) -> auto& { return r.pregrasp_pose.wxyz; });
  visit(
      "grasp_type", [](auto& r) -> auto& { return r.grasp_type; });
  visit(
      "opening_m", [](auto& r) -> auto& { return r.opening_m; });
  visit(
      "approach_distance_m", [](auto& r) -> auto& { return r.approach_distance_m; });
  visit(
      "force_limit_n", [](auto& r) -> auto& { return r.force_limit_n; });
  visit(
      "has_face", [](auto& r) -> auto& { return r.face.has_face; });
  visit(
      "box_size_m", [](auto& r) -> auto& { return r.face.box_size_m; });
  visit(
      "projection", [](auto& r) -> auto& { return r.face.projection; });
  visit(
      "face_size_m", [](auto& r) -> auto& { return r.face.face_size_m; });
  visit(
      "closing_axis", [](auto& r) -> auto& { return r.face.closing_axis; });
  visit(
      "planner_rank", [](auto& r) -> auto& { return r.face.planner_rank; });
  visit(
      "planner_score", [](auto& r) -> auto& { return r.face.planner_score; });
  visit(
      "planner_eps_l1", [](auto& r) -> auto& { return r.face.planner_eps_l1; });
  visit(
      "planner_vol_l1", [](auto& r) -> auto& { return r.face.planner_vol_l1; });
  visit(
      "planner_force_closure", [](auto& r) -> auto& { return r.face.planner_force_closure; });
  visit(
      "passed_filters", [](auto& r) -> auto& { return r.passed_filters; });
  visit(
      "rejected_by", [](auto& r) -> auto& { return r.rejected_by; });
  visit(
      "outcome", [](auto& r) -> auto& { return r.outcome; });
  visit(
      "reason", [](auto& r) -> auto& { return r.reason; });
  visit(
      "force_stop", [](auto& r) -> auto& { return r.force_stop; });
  visit(
      "stop_opening_m", [](auto& r) -> auto& { return r.stop_opening_m; });
  visit(
      "lifted", [](auto& r) -> auto& { return r.lifted; });
  visit(
      "lift_height_m", [](auto& r) -> auto& { return r.lift_height_m; });
  visit(
      "shake_held", [](auto& r) -> auto& { return r.shake_held; });
  visit(
      "shake_axes_held", [](auto& r) -> auto& { return r.shake_axes_held; });
  visit(
      "slip_m", [](auto& r) -> auto& { return r.slip_m; });
  visit(
      "home_held", [](auto& r) -> auto& { return r.home_held; });
  visit(
      "virtual_s", [](auto& r) -> auto& { return r.virtual_s; });
  visit(
      "force_evaluations", [](auto& r) -> auto& { return r.force_evaluations; });
  visit(
      "eps_l1", [](auto& r) -> auto& { return r.eps_l1; });
  visit(
      "vol_l1", [](auto& r) -> auto& { return r.vol_l1; });
  visit(
      "force_closure", [](auto& r) -> auto& { return r.force_closure; });
}

// The same for the fields of one TrialContact (datasets in /contacts).
template <class Visit>
void visit_contact_fields(Visit&& visit) {
  visit(
      "position_m", [](auto& c) -> auto& { return c.position_m; });
  visit(
      "normal", [](auto& c) -> auto& { return c.normal; });
  visit(
      "force_n", [](auto& c) -> auto& { return c.force_n; });
  visit(
      "link", [](auto& c) -> auto& { return c.link; });
}

}  // namespace gk::host::dataset
