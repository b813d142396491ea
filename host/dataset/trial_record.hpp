#pragma once
// One labelled grasp trial: what was tried (object, effector, grasp, the hypothesis' face) and what
// happened (dynamic labels from the firmware-in-the-loop run, static labels from the plant's contact set
// at the close). Plain data in SI units (m, kg, N, rad, s); poses are world frame unless named otherwise.
// The simulator fills it (sim/trials), the dataset files store it (trial_file.hpp, format in
// docs/datasets.md), learning reads it. Not real-time code.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace gk::host::dataset {

// Version of the record layout; the file format carries it and readers refuse other versions.
inline constexpr int kTrialSchemaVersion = 3;
// Cells per side of a face projection grid (the box planner's 2.5D projection of the face's points).
inline constexpr int kProjectionSize = 15;
inline constexpr int kProjectionCells = kProjectionSize * kProjectionSize;

enum class Effector : std::uint8_t { kGripper = 0, kHand = 1 };
// Where the grasp came from. kEdgeContour and kStrategy2d are the generators that plug in later.
enum class HypothesisSource : std::uint8_t {
  kBox = 0,
  kRandom = 1,
  kPerturb = 2,
  kEdgeContour = 3,
  kStrategy2d = 4
};

struct Pose {
  std::array<double, 3> xyz{};                     // m
  std::array<double, 4> wxyz{1.0, 0.0, 0.0, 0.0};  // unit quaternion, w >= 0
};

// The box face a hypothesis goes through, as the box planner saw it (box sources; zeros, NaN and
// has_face false for the others).
struct GraspFace {
  bool has_face = false;
  std::array<double, 3> box_size_m{};  // the box the face belongs to, along its axes
  // Row-major 15x15 grid of the face's 2.5D projection: min depth / box depth along the normal, in [0, 1];
  // 1 where no point (host/decomposition ProjectionImage::grid).
  std::array<float, kProjectionCells> projection{};
  // The face in the grid's frame: its sides along the grid's u (columns) and v (rows) axes and the box depth
  // along the face normal (the grid's depth normalisation), m.
  std::array<double, 3> face_size_m{};
  std::uint8_t closing_axis = 0;  // the jaws close along 0 +u, 1 +v, 2 -u, 3 -v of the face
  // The box planner's view of it (box sources; NaN and -1 for the others and for hypotheses the filters
  // rejected before scoring): rank among the valid hypotheses (0 = best), ranking score, and the L1 grasp
  // quality and force closure of the jaw contacts on the box model.
  std::int32_t planner_rank = -1;
  double planner_score = std::numeric_limits<double>::quiet_NaN();
  double planner_eps_l1 = std::numeric_limits<double>::quiet_NaN();
  double planner_vol_l1 = std::numeric_limits<double>::quiet_NaN();
  bool planner_force_closure = false;
};

// One contact between the robot and the object at the end of the close, object frame.
struct TrialContact {
  std::array<double, 3> position_m{};  // on the object surface
  std::array<double, 3> normal{};      // unit, the object's outward surface normal
  std::array<double, 3> force_n{};     // force the robot applies to the object
  std::int32_t link = 0;  // robot part: gripper 0/1 = jaw; hand 4*finger + segment (3 = tip), 16 = palm
};

struct TrialRecord {
  // Identity. key = trial_key(object_id, effector, source, seed, index): the resume and merge key.
  std::uint64_t key = 0;
  std::string object_id;  // ObjectSpec id (file stem unless given)
  std::uint64_t seed = 0;
  std::uint32_t index = 0;  // trial number within (object, source, seed)
  Effector effector = Effector::kGripper;
  HypothesisSource source = HypothesisSource::kRandom;
  std::int64_t parent_index = -1;  // kPerturb: index of the grasp that was perturbed; else -1

  // Object.
  Pose object_pose;  // resting pose on the table at the start of the trial
  double object_mass_kg = 0.0;
  double object_friction = 0.0;  // Coulomb coefficient of the object material
  double object_size_m = 0.0;    // longest side of its bounding box

  // Grasp (TCP: gripper between the pads, hand palm centre; z = approach direction).
  Pose grasp_pose;                   // TCP at the grasp
  Pose pregrasp_pose;                // TCP at the start of the trial (placed by IK, no transit)
  std::uint8_t grasp_type = 0;       // hal::GraspType on the wire (parallel jaw, power, pinch)
  double opening_m = 0.0;            // jaw opening or hand pre-shape width before the close
  double approach_distance_m = 0.0;  // pre-grasp -> grasp along the approach
  double force_limit_n = 0.0;

  GraspFace face;  // the hypothesis' face (box sources)

  // The source's filters (box planner: task, visibility, occlusion, graspability, reachability; random and
  // perturbed grasps: aperture and reachability). A grasp that fails them is still run, for the tables.
  bool passed_filters = false;
  std::uint8_t rejected_by = 0;  // bit per filter that rejected it (host/grasp FilterKind order)

  // Dynamic labels (firmware in the loop).
  // The firmware's final status: gripper hal::GraspOutcome / GraspReason of the sequence; hand
  // hal::ExploreOutcome / ExploreReason of the execution. 0 (none) when the trial was cut.
  std::uint8_t outcome = 0;
  std::uint8_t reason = 0;
  bool force_stop = false;           // the jaws/fingers stopped on the object before fully closed
  double stop_opening_m = 0.0;       // jaw opening (hand: thumb-to-finger tip distance) when the close ended
  bool lifted = false;               // the object rose with the effector by the lift check height
  double lift_height_m = 0.0;        // highest rise of the object
  bool shake_held = false;           // still held after the whole shake test
  std::uint8_t shake_axes_held = 0;  // bit i: held after shake stage i (0..2 translate x,y,z; 3..5 rotate)
  double slip_m = 0.0;               // object displacement relative to the TCP, close -> end of shake
  bool home_held = false;            // still held after the return home
  double virtual_s = 0.0;            // virtual time of the trial
  std::int64_t force_evaluations = 0;  // the plant's force evaluations: the trial's deterministic cost

  // Static labels from the contact set at the close (GWS, L1, 8-edge friction cones).
  std::vector<TrialContact> contacts;
  double eps_l1 = 0.0;
  double vol_l1 = 0.0;
  bool force_closure = false;
};

// Deterministic key of a trial: 64-bit FNV-1a over the bytes of object_id, one 0 byte, the effector byte,
// the source byte, the seed (8 bytes) and the index (4 bytes), integers little-endian. The same inputs give
// the same key everywhere.
std::uint64_t trial_key(const std::string& object_id, Effector effector, HypothesisSource source,
                        std::uint64_t seed, std::uint32_t index);

// True when every field is equal (inputs, labels and contacts; doubles compared bitwise).
bool same_trial(const TrialRecord& a, const TrialRecord& b);

// Name of the first field where a and b differ, "" when same_trial: the field's dataset name in the file
// (docs/datasets.md), "contacts" when the contact counts differ, "contacts/<field>" for a contact's field.
std::string first_difference(const TrialRecord& a, const TrialRecord& b);

// "object_id/source/seed/index (key 0x...)" of a record, for messages.
std::string describe_trial(const TrialRecord& r);

const char* to_string(Effector e);
const char* to_string(HypothesisSource s);

}  // namespace gk::host::dataset
