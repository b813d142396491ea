#pragma once
// Grasp hypotheses on boxes: the data model shared by generation, filters, scoring and the
// planner.
//
// Gripper frame convention (the TCP frame of a parallel-jaw gripper):
//   z = approach direction (from the hand towards the object; along the INWARD face normal),
//   y = closing direction (the axis the two fingers move along; fingers at +-opening/2 along y),
//   x = y cross z (the pad-width direction). Origin (TCP) = midpoint between the two finger-pad centres.
// Units: metres, radians. All poses in the cloud ("world") frame, which is also where the arm base is
// placed (ReachabilityConfig::base_in_world).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "host/decomposition/box_tree.hpp"

namespace gk::host::grasp {

enum class GraspType { kPower, kPinch };
const char* to_string(GraspType t);

// The hypothesis filters, in the order the planner applies them. Each can be switched off.
enum class FilterKind { kTask, kVisibility, kOcclusion, kGraspability, kReachability };
inline constexpr std::array<FilterKind, 5> kAllFilters = {FilterKind::kTask, FilterKind::kVisibility,
                                                          FilterKind::kOcclusion, FilterKind::kGraspability,
                                                          FilterKind::kReachability};
const char* to_string(FilterKind f);  // "task", "visibility", "occlusion", "graspability", "reachability"
bool parse_filter(const std::string& name, FilterKind* out);

struct Rejection {
  FilterKind filter = FilterKind::kTask;
  std::string reason;  // one human-readable sentence naming the cause (box/face ids, measured values)
};

// Parallel-jaw gripper geometry (defaults: a Schunk PG70-class gripper on a UR5).
struct GripperModel {
  double max_aperture = 0.069;      // m, widest opening between the finger pads
  double finger_length = 0.04;      // m, usable finger length along the approach (palm to tip)
  double pad_length = 0.02;         // m, pad extent along the approach (z), centred on the TCP
  double pad_width = 0.015;         // m, pad extent across (x)
  double opening_clearance = 0.01;  // m, added to the object width for the pre-grasp opening (total)
  double pregrasp_distance = 0.10;  // m, pre-grasp stand-off along -approach from the face plane
  double power_backoff = 0.005;     // m, power grasp: back-up after the palm touches the face
  double tcp_offset = 0.15;         // m, flange -> TCP along the flange z axis
  double friction = 0.5;            // pad/object Coulomb friction for the quality metric
};

// Execution of a hypothesis: power = approach along z until contact, back up by
// `backoff`, close; pinch = move the TCP to `grasp` (on the approach line at the box-centre depth),
// close.
struct GraspExecution {
  bool approach_until_contact = false;  // true for power grasps (grasp pose is the nominal contact pose)
  double backoff = 0.0;                 // m, back-up after contact (power)
  double approach_distance = 0.0;       // m, pre-grasp -> grasp along z
};

struct ScoreComponents {
  double epsilon = 0.0;  // GWS epsilon (L1) of the jaw contacts, host/quality
  double volume = 0.0;   // GWS 6D volume
  bool force_closure = false;
  double reach_rating = 0.0;  // (0, 1]: 1 at the natural posture; 0 when not reachable/evaluated
  double posture_distance = std::numeric_limits<double>::quiet_NaN();   // rad, weighted joint distance
  double ik_position_error = std::numeric_limits<double>::quiet_NaN();  // m, of the returned solution
  std::array<double, 6> joints{};  // IK solution of the grasp pose (rad), valid when reachable
  double total = -std::numeric_limits<double>::infinity();  // ranking score (see ScoreWeights)
  bool evaluated = false;                                   // quality and reachability were computed
};

struct GraspHypothesis {
  int id = 0;  // index in PlanResult::hypotheses (deterministic order)
  BoxId box = kNoBox;
  int face = -1;        // 0..5, the face the approach goes through
  int orientation = 0;  // 0..3: closing axis = face.u, face.v, -face.u, -face.v
  GraspType type = GraspType::kPower;
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();     // TCP pose at the grasp
  Eigen::Isometry3d pregrasp = Eigen::Isometry3d::Identity();  // TCP pose before the approach
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();         // unit, = grasp z axis
  Eigen::Vector3d closing = Eigen::Vector3d::UnitY();          // unit, = grasp y axis
  double object_width = 0.0;                                   // m, box extent along the closing direction
  double object_depth = 0.0;                                   // m, box extent along the approach
  double opening_width = 0.0;                                  // m, pre-grasp finger opening
  double grasp_depth = 0.0;  // m, TCP depth below the face plane at the grasp
  GraspExecution execution;
  ScoreComponents score;
  std::vector<Rejection> rejections;  // empty = valid

  bool valid() const { return rejections.empty(); }
  bool rejected_by(FilterKind f) const;
};

}  // namespace gk::host::grasp
