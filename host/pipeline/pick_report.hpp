#pragma once
// Report pieces of a planned pick: JSON of a hypothesis and of a plan (nlohmann), and a picture of the
// object's cloud, its leaf boxes and the chosen grasp drawn with the decomposition renderer
// (host/decomposition/render.hpp). Not real-time.

#include <nlohmann/json.hpp>
#include <string>

#include "hal/api/devices/host_messages.hpp"
#include "host/decomposition/render.hpp"
#include "host/pipeline/pick_planner.hpp"

namespace gk::host::pipeline {

// {id, box, face, orientation, type, grasp/pregrasp {position, quaternion_wxyz}, approach, closing,
//  object_width, object_depth, opening_width, grasp_depth, score {...}}
nlohmann::json hypothesis_json(const grasp::GraspHypothesis& h);

// {boxes, leaves, leaf_ids, points, hypotheses, valid, rejected_by {filter: n}, decompose_s, plan_s,
//  best (hypothesis or null)}
nlohmann::json plan_json(const PickPlan& p);

// {id, pre_grasp {xyz, wxyz}, grasp {...}, approach, opening_m, force_limit_n, type}
nlohmann::json grasp_command_json(const hal::GraspCommand& c);

// Segments that draw hypothesis `h` on the render: the approach (red arrow onto the face), the two
// fingers at the grasp pose (dark), the closing direction (blue).
std::vector<RenderSegment> hypothesis_segments(const grasp::GraspHypothesis& h,
                                               const grasp::GripperModel& gripper, double arrow_length_m);

// PNG of the plan's tree (cloud coloured by leaf, leaf wireframes) seen along `view_direction`, with
// `chosen` drawn on top when not null. Throws std::runtime_error naming the file on failure.
void render_pick_png(const PickPlan& p, const grasp::GraspHypothesis* chosen,
                     const grasp::GripperModel& gripper, const Eigen::Vector3d& view_direction,
                     const std::string& path);

}  // namespace gk::host::pipeline
