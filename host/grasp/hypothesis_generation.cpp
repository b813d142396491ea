// Grasp hypothesis generation on boxes. See hypothesis_generation.hpp.
#include "host/grasp/hypothesis_generation.hpp"

#include <algorithm>

namespace gk::host::grasp {

const char* to_string(GraspType t) {
  return t == GraspType::kPower ? "power" : "pinch";
}

const char* to_string(FilterKind f) {
  switch (f) {
    case FilterKind::kTask:
      return "task";
    case FilterKind::kVisibility:
      return "visibility";
    case FilterKind::kOcclusion:
      return "occlusion";
    case FilterKind::kGraspability:
      return "graspability";
    case FilterKind::kReachability:
      return "reachability";
  }
  return "unknown";
}

bool parse_filter(const std::string& name, FilterKind* out) {
  for (FilterKind f : kAllFilters) {
    if (name == to_string(f)) {
      *out = f;
      return true;
    }
  }
  return false;
}

bool GraspHypothesis::rejected_by(FilterKind f) const {
  return std::any_of(rejections.begin(), rejections.end(), [f](const Rejection& r) { return r.filter == f; });
}

int face_along(const Box& box, const Eigen::Vector3d& direction) {
  int best = 0;
  double best_dot = -2.0;
  for (int f = 0; f < 6; ++f) {
    const double d = box.faces[static_cast<size_t>(f)].normal.dot(direction);
    if (d > best_dot) {
      best_dot = d;
      best = f;
    }
  }
  return best;
}

GraspHypothesis make_hypothesis(const Box& box, int face_index, int orientation, GraspType type,
                                const GripperModel& g) {
  const Face& face = box.faces[static_cast<size_t>(face_index)];
  GraspHypothesis h;
  h.box = box.id;
  h.face = face_index;
  h.orientation = orientation & 3;
  h.type = type;
  const Eigen::Vector3d z = -face.normal.normalized();
  Eigen::Vector3d y;
  switch (h.orientation) {
    case 0:
      y = face.u;
      break;
    case 1:
      y = face.v;
      break;
    case 2:
      y = -face.u;
      break;
    default:
      y = -face.v;
      break;
  }
  y = (y - y.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  h.approach = z;
  h.closing = y;
  h.object_width = (h.orientation % 2 == 0) ? face.dimensions(0) : face.dimensions(1);
  h.object_depth = box.extents(face_index / 2);

  const double palm_depth = std::max(0.0, g.finger_length - 0.5 * g.pad_length);
  if (type == GraspType::kPower) {
    h.grasp_depth = std::max(0.0, palm_depth - g.power_backoff);
    h.execution.approach_until_contact = true;
    h.execution.backoff = g.power_backoff;
  } else {
    h.grasp_depth = std::clamp(0.5 * h.object_depth, 0.0, palm_depth);
  }
  h.grasp = Eigen::Isometry3d::Identity();
  h.grasp.linear() = r;
  h.grasp.translation() = face.center + h.grasp_depth * z;
  h.pregrasp = h.grasp;
  h.pregrasp.translation() = face.center - g.pregrasp_distance * z;
  h.execution.approach_distance = g.pregrasp_distance + h.grasp_depth;
  h.opening_width = std::min(g.max_aperture, h.object_width + g.opening_clearance);
  return h;
}

std::vector<GraspHypothesis> box_hypotheses(const Box& box, GraspType type, const GripperModel& gripper,
                                            int first_id) {
  std::vector<GraspHypothesis> out;
  out.reserve(24);
  for (int f = 0; f < 6; ++f) {
    for (int o = 0; o < 4; ++o) {
      out.push_back(make_hypothesis(box, f, o, type, gripper));
      out.back().id = first_id + static_cast<int>(out.size()) - 1;
    }
  }
  return out;
}

}  // namespace gk::host::grasp
