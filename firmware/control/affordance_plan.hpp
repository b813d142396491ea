#pragma once
// Grasp plan of an affordance (ExploreCommand kExecute) for the Allegro hand: palm orientation, palm
// position and per-finger fingertip goals, chosen so that every used fingertip can reach its target
// (per-finger IK), in the palm frame (docs/tactile-exploration.md "Execution").
//
// Grasp frame. With the thumb and at least one finger used: the palm x axis is the approach direction
// (the palm faces the object), the palm z axis (the fingers' direction) is the grasp axis from the thumb's
// target to the fingers' targets, y = z x x. This is the Allegro's opposition: the thumb meets the curled
// fingers in front of the palm along palm z, 0..0.13 m from the palm (the thumb cannot reach past
// palm z ~0.02, so a pinch along palm x is impossible). Without the thumb the present palm orientation
// is kept. The non-thumb targets are re-ordered so that their palm-y order matches index > middle > ring.
//
// Palm position. The grasp centre (the used targets' centroid) sits at m in the palm frame; m is chosen
// (without the thumb: where the present hand shape puts the used tips' centroid clearance_m back along
// the approach from the targets' centroid) on a grid (coarse, then refined) minimising the sum of the used
// fingertips' IK residuals (thumb x 2) plus 0.03 x |m_x - 0.075 m| (the centre 75 mm in front of the palm is
// preferred, so that the palm stays off an object's top) to their touch
// points (tip sphere centre one fingertip radius outside the target along the face's outward normal,
// +-grasp axis). With the thumb, a finger whose residual stays above reach_tolerance_m is dropped (not
// used); the plan fails (kTargetUnreachable) when the thumb or every other finger is dropped. Without the
// thumb every used finger closes towards its best reachable point.
//
// Goals per used finger (tip sphere centres, palm frame): open (opening_m further out along the face
// normal; back along the approach for a tip pushing up on a bottom face, whose normal points at the
// table), touch, squeeze (squeeze_m inside). Unused fingers 0..2 go straight (q = 0: clear of the
// object, along the grasp axis at the palm), or curl into a fist when the grasp axis points down (they
// would reach the table); an unused thumb keeps its position.
//
// Units: m, rad. Real-time: allocation-free, no clock; bounded. The palm search is kPlanMaxCandidates
// evaluations (each: one IK of kIkIterations fingertip FK+Jacobian per used finger, ~25-45 us); the
// AffordancePlanner spreads them over calls of step(n) (n candidates each), so a hand tick can plan
// a slice; plan_affordance() runs them all at once (2-4 ms: tests and tools only).

#include <array>
#include <cstdint>

#include "firmware/control/affordance.hpp"
#include "firmware/control/hand_kinematics.hpp"
#include "firmware/control/math_types.hpp"
#include "firmware/control/potential_field.hpp"  // zero_array

namespace gk::fw {

inline constexpr int kIkIterations = 16;
inline constexpr int kPlanCoarseCandidates = 63;  // 7 (palm x) x 9 (palm z), 20 mm apart
inline constexpr int kPlanFineCandidates = 27;    // 3 x 3 x 3, 7 mm apart, around the coarse best
inline constexpr int kPlanMaxCandidates = kPlanCoarseCandidates + kPlanFineCandidates + 1;  // + the final IKs

struct FingerIkResult {
  FingerJointVec q = FingerJointVec::Zero();
  Vec3 position_m = Vec3::Zero();  // reached tip sphere centre, palm frame
  double residual_m = 0.0;         // |target - reached|
};

// Damped least-squares IK of finger f's tip sphere centre to `target` (palm frame) from `seed`,
// joint limits respected (clamped every iteration).
FingerIkResult finger_ik(const HandKinematics& hand, int finger, const Vec3& target,
                         const FingerJointVec& seed, int iterations = kIkIterations);

// Joint seed of the IK: a mid flexion (fingers), the thumb rotated into opposition.
FingerJointVec finger_ik_seed(int finger);

struct AffordancePlanConfig {
  double opening_m = 0.03;           // open goal this far outside the touch point
  double squeeze_m = 0.01;           // squeeze goal this far inside
  double reach_tolerance_m = 0.006;  // a used finger whose touch residual exceeds this is dropped
  double clearance_m = 0.02;         // no thumb: the tips' centroid this far back along the approach
};

struct AffordancePlan {
  AffordanceReason reason = AffordanceReason::kNone;  // kNone: a plan
  Mat3 palm_rotation = Mat3::Identity();              // base <- palm at the grasp
  Vec3 palm_position_m = Vec3::Zero();                // palm origin at the grasp, base frame
  Vec3 approach = Vec3(0.0, 0.0, -1.0);               // unit, base
  Vec3 grasp_axis = Vec3::UnitX();       // unit, base: thumb face -> finger face (palm z with the thumb)
  Vec3 centre_m = Vec3::Zero();          // used targets' centroid, base
  Vec3 centre_in_palm_m = Vec3::Zero();  // m: the centroid in the palm frame
  bool opposition = false;               // thumb + fingers: palm turned to the grasp frame
  std::array<bool, kHandFingers> used{};
  std::array<Vec3, kHandFingers> target_m =
      zero_array<Vec3, kHandFingers>();  // per finger after re-ordering, base
  std::array<Vec3, kHandFingers> open_palm = zero_array<Vec3, kHandFingers>();
  std::array<Vec3, kHandFingers> touch_palm = zero_array<Vec3, kHandFingers>();
  std::array<Vec3, kHandFingers> squeeze_palm = zero_array<Vec3, kHandFingers>();
  std::array<Vec3, kHandFingers> inward_palm = zero_array<Vec3, kHandFingers>();  // unit: into the object
  std::array<double, kHandFingers> residual_m{};
  std::uint8_t dropped = 0;  // bit f: finger f was assigned but cannot reach its target
};

// Incremental planner: begin() checks the affordance and sets up the grasp frame (no IK; cheap);
// step(n) evaluates up to n palm candidates (the last one of the search is the final IK and goals) and
// returns true when the plan is complete; then plan().reason is final (kNone: a plan, or
// kTargetUnreachable). A failed begin() leaves done() true with the reason in plan(). Bounded:
// kPlanMaxCandidates steps at most. Allocation-free, clock-free; `hand` must outlive the planning.
class AffordancePlanner {
 public:
  AffordanceReason begin(const Affordance& a, const Mat3& palm_now,
                         const std::array<Vec3, kHandFingers>& tips_now_palm, const HandKinematics& hand,
                         const AffordancePlanConfig& config);
  bool step(int max_candidates);
  bool done() const { return stage_ == Stage::kDone; }
  int evaluated() const { return evaluated_; }  // candidate steps so far
  const AffordancePlan& plan() const { return plan_; }

 private:
  enum class Stage : std::uint8_t { kCoarse, kFine, kFinish, kDone };
  double cost(const Vec3& m, std::array<FingerIkResult, kHandFingers>* out) const;
  void consider(const Vec3& m);  // best_ = m when its cost is lower
  void finish();

  const HandKinematics* hand_ = nullptr;
  AffordancePlanConfig config_{};
  AffordancePlan plan_{};
  std::array<Vec3, kHandFingers> tips_now_palm_ = zero_array<Vec3, kHandFingers>();
  std::array<Vec3, kHandFingers> rel_ = zero_array<Vec3, kHandFingers>();
  Vec3 best_ = Vec3::Zero();
  Vec3 coarse_ = Vec3::Zero();
  double best_cost_ = 0.0;
  Stage stage_ = Stage::kDone;
  int index_ = 0;
  int evaluated_ = 0;
  int used_ = 0;
  bool thumb_ = false;
};

// The whole plan in one call (begin + every step). `palm_now`: base <- palm now; `tips_now_palm`: present tip
// centres in the palm frame (unused thumb). Fails with kNoFingerAssigned (nothing used), kTargetUnreachable
// (see above) or kInvalidInput (non-finite targets or approach).
AffordancePlan plan_affordance(const Affordance& a, const Mat3& palm_now,
                               const std::array<Vec3, kHandFingers>& tips_now_palm,
                               const HandKinematics& hand, const AffordancePlanConfig& config);

}  // namespace gk::fw
