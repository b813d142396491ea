// The box-based grasp planner. See grasp_planner.hpp.
#include "host/grasp/grasp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "host/grasp/hypothesis_generation.hpp"

namespace gk::host::grasp {
namespace {

std::string format(const char* fmt, auto... args) {
  char buf[320];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

void reject(GraspHypothesis& h, FilterKind f, std::string reason) {
  h.rejections.push_back({f, std::move(reason)});
}

Eigen::Vector3d cloud_centroid(const BoxTree& tree) {
  if (tree.points.cols() > 0) return tree.points.rowwise().mean();
  return tree.empty() ? Eigen::Vector3d::Zero() : tree.root().center;
}

std::string box_list(const std::vector<BoxId>& ids) {
  std::string s;
  for (BoxId id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}

}  // namespace

const char* to_string(Task t) {
  return t == Task::kPick ? "pick" : "show";
}

bool parse_task(const std::string& name, Task* out) {
  if (name == "pick")
    *out = Task::kPick;
  else if (name == "show")
    *out = Task::kShow;
  else
    return false;
  return true;
}

std::string PlanResult::rejection_summary() const {
  std::string s;
  for (FilterKind f : kAllFilters) {
    const auto i = static_cast<size_t>(f);
    s += (s.empty() ? "" : ", ") + std::string(to_string(f)) + ": " +
         (applied[i] ? std::to_string(rejected_by[i]) : std::string("off"));
  }
  return s;
}

PlanResult plan_grasps(const BoxTree& tree, const PlannerConfig& config,
                       const std::vector<BoxId>* leaves_in) {
  PlanResult result;
  result.task = config.task;
  if (tree.empty()) return result;
  result.leaves = leaves_in != nullptr ? *leaves_in : tree.leaves();
  std::sort(result.leaves.begin(), result.leaves.end());
  const GraspType type = config.task == Task::kPick ? GraspType::kPower : GraspType::kPinch;

  // 1. Generation.
  for (BoxId id : result.leaves) {
    auto hs = box_hypotheses(tree.box(id), type, config.gripper, static_cast<int>(result.hypotheses.size()));
    result.hypotheses.insert(result.hypotheses.end(), hs.begin(), hs.end());
  }
  if (result.leaves.empty()) return result;

  // Task box: largest leaf (pick) or outermost leaf (show); ties -> lower id.
  const Eigen::Vector3d reference = config.outermost == OutermostReference::kRobotBase
                                        ? Eigen::Vector3d(config.reach.base_in_world.translation())
                                        : cloud_centroid(tree);
  double best_key = -std::numeric_limits<double>::infinity();
  for (BoxId id : result.leaves) {
    const Box& b = tree.box(id);
    const double key = config.task == Task::kPick ? b.volume : (b.center - reference).norm();
    if (key > best_key) {
      best_key = key;
      result.target_box = id;
    }
  }

  // 2. Cheap filters on every hypothesis.
  auto idx = [](FilterKind f) { return static_cast<size_t>(f); };
  result.applied[idx(FilterKind::kTask)] = config.enabled(FilterKind::kTask);
  result.applied[idx(FilterKind::kVisibility)] =
      config.enabled(FilterKind::kVisibility) && config.viewpoint.has_value();
  result.applied[idx(FilterKind::kOcclusion)] = config.enabled(FilterKind::kOcclusion);
  result.applied[idx(FilterKind::kGraspability)] = config.enabled(FilterKind::kGraspability);
  result.applied[idx(FilterKind::kReachability)] = config.enabled(FilterKind::kReachability);

  // Face occlusion per (leaf, face), computed once.
  OcclusionConfig occlusion_config = config.occlusion;
  if (config.table_z) occlusion_config.table_z = config.table_z;
  std::vector<std::array<FaceOcclusion, 6>> occlusion(result.leaves.size());
  if (result.applied[idx(FilterKind::kOcclusion)]) {
    for (size_t i = 0; i < result.leaves.size(); ++i) {
      for (int f = 0; f < 6; ++f) {
        occlusion[i][static_cast<size_t>(f)] =
            face_occlusion(tree, result.leaves, result.leaves[i], f, occlusion_config);
      }
    }
  }
  auto occlusion_text = [](const FaceOcclusion& o) {
    std::string s;
    if (!o.by_boxes.empty()) s += "box " + box_list(o.by_boxes);
    if (o.by_table) s += std::string(s.empty() ? "" : " and ") + "the table";
    if (o.by_tree_flag && s.empty()) s = "the decomposition's occlusion flag";
    return s;
  };

  const Box& target = tree.box(result.target_box);
  for (auto& h : result.hypotheses) {
    const Box& box = tree.box(h.box);
    const size_t leaf_index = static_cast<size_t>(
        std::lower_bound(result.leaves.begin(), result.leaves.end(), h.box) - result.leaves.begin());
    const Face& face = box.faces[static_cast<size_t>(h.face)];
    if (result.applied[idx(FilterKind::kTask)] && h.box != result.target_box) {
      if (config.task == Task::kPick) {
        reject(h, FilterKind::kTask,
               format("pick: box %d (%.3g m^3) is not the largest leaf box (box %d, %.3g m^3)", h.box,
                      box.volume, target.id, target.volume));
      } else {
        reject(h, FilterKind::kTask,
               format("show: box %d (%.3f m from the %s) is not the outermost leaf box (box %d, %.3f m)",
                      h.box, (box.center - reference).norm(),
                      config.outermost == OutermostReference::kRobotBase ? "robot" : "centroid", target.id,
                      (target.center - reference).norm()));
      }
    }
    if (result.applied[idx(FilterKind::kVisibility)]) {
      const Eigen::Vector3d to_view = *config.viewpoint - face.center;
      const double n = to_view.norm();
      const double c = n > 0.0 ? face.normal.dot(to_view) / n : -1.0;
      if (!(c > config.visibility_min_cos)) {
        reject(h, FilterKind::kVisibility,
               format("face %d of box %d faces away from the viewpoint (cos %.2f <= %.2f)", h.face, h.box, c,
                      config.visibility_min_cos));
      }
    }
    if (result.applied[idx(FilterKind::kOcclusion)]) {
      const FaceOcclusion& own = occlusion[leaf_index][static_cast<size_t>(h.face)];
      if (own.occluded) {
        reject(h, FilterKind::kOcclusion,
               format("face %d of box %d is occluded by %s", h.face, h.box, occlusion_text(own).c_str()));
      }
      for (double side : {1.0, -1.0}) {
        const int f = face_along(box, side * h.closing);
        const FaceOcclusion& o = occlusion[leaf_index][static_cast<size_t>(f)];
        if (o.occluded) {
          reject(
              h, FilterKind::kOcclusion,
              format("finger-side face %d of box %d is blocked by %s", f, h.box, occlusion_text(o).c_str()));
        }
      }
    }
    if (result.applied[idx(FilterKind::kGraspability)] && h.object_width > config.gripper.max_aperture) {
      reject(h, FilterKind::kGraspability,
             format("width %.3f m across the closing direction exceeds the aperture %.3f m", h.object_width,
                    config.gripper.max_aperture));
    }
  }

  // 3. Reachability and scoring on the survivors (or all).
  ReachabilityConfig reach_config = config.reach;
  reach_config.tcp_offset = config.gripper.tcp_offset;
  if (config.table_z) reach_config.table_z = config.table_z;
  const Reachability reach(reach_config);
  const quality::ObjectFrame frame = object_frame(tree);
  for (auto& h : result.hypotheses) {
    if (!h.valid() && !config.evaluate_rejected) continue;
    const Box& box = tree.box(h.box);
    ScoreComponents& s = h.score;
    s.evaluated = true;
    const auto contacts = jaw_contacts(h, box, config.gripper);
    const auto q = quality::evaluate_grasp(contacts, frame, config.quality);
    s.epsilon = q.epsilon;
    s.volume = q.volume;
    s.force_closure = q.force_closure;
    if (result.applied[idx(FilterKind::kReachability)]) {
      const ReachResult r = reach.solve(h.grasp);
      s.ik_position_error = r.position_error;
      s.joints = r.q;
      if (r.reachable) {
        s.reach_rating = r.rating;
        s.posture_distance = r.posture_distance;
        if (config.reach_pregrasp) {
          const ReachResult pre = reach.solve(h.pregrasp);
          if (!pre.reachable) reject(h, FilterKind::kReachability, "pre-grasp pose: " + pre.reason);
        }
      } else {
        reject(h, FilterKind::kReachability, "grasp pose: " + r.reason);
      }
    } else {
      s.reach_rating = 1.0;  // not evaluated: neutral
    }
    s.total = total_score(s, config.weights);
  }

  for (const auto& h : result.hypotheses) {
    for (FilterKind f : kAllFilters) {
      if (h.rejected_by(f)) ++result.rejected_by[idx(f)];
    }
  }

  // 4. Ranking.
  for (const auto& h : result.hypotheses) {
    if (h.valid()) result.ranking.push_back(h.id);
  }
  std::sort(result.ranking.begin(), result.ranking.end(), [&](int a, int b) {
    const auto& ha = result.hypotheses[static_cast<size_t>(a)];
    const auto& hb = result.hypotheses[static_cast<size_t>(b)];
    if (ha.score.force_closure != hb.score.force_closure) return ha.score.force_closure;
    if (ha.score.total != hb.score.total) return ha.score.total > hb.score.total;
    return a < b;
  });
  return result;
}

void attach_hypotheses(BoxTree& tree, const PlanResult& result) {
  for (BoxId id : result.leaves) tree.box(id).hypotheses.clear();
  for (const auto& h : result.hypotheses) {
    HypothesisRecord rec;
    rec.face = h.face;
    rec.kind = to_string(h.type);
    rec.position = h.grasp.translation();
    rec.approach = h.approach;
    rec.closing = h.closing;
    rec.score = h.valid() ? h.score.total : std::numeric_limits<double>::quiet_NaN();
    rec.attributes["id"] = h.id;
    rec.attributes["orientation"] = h.orientation;
    rec.attributes["epsilon"] = h.score.epsilon;
    rec.attributes["volume"] = h.score.volume;
    rec.attributes["force_closure"] = h.score.force_closure ? 1.0 : 0.0;
    rec.attributes["reach_rating"] = h.score.reach_rating;
    rec.attributes["opening_width"] = h.opening_width;
    rec.attributes["rejected"] = h.valid() ? 0.0 : 1.0;
    tree.box(h.box).hypotheses.push_back(std::move(rec));
  }
}

}  // namespace gk::host::grasp
