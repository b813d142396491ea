#pragma once
// One grasp trial with the firmware in the loop, in lockstep (sim/lockstep HilSession: the real firmware,
// the emulated CAN devices and the Simbody plant, the host on the host link), with the PG70 gripper or the
// Allegro hand.
//
// Gripper. A short trial starts at the pre-grasp: the arm is placed there by IK (the firmware's own solver
// and joint limits), with the jaws fully open as the bring-up's reference run leaves them (the pre-grasp
// step sets the grasp's opening), so there is no transit. The firmware's home posture is the pre-grasp
// raised by the lift height, so "return home" is a short move. The host
// sends one GraspCommand (approach, close with force-stop, lift, verify, home, re-verify). When the
// firmware reports the grasp stable, the shake test runs (shake_test.hpp) while the firmware holds.
//
// Hand. The grasp becomes a thumb-finger pinch across the same closing line (hand_grasp.hpp); the arm is
// placed by IK where the execution's descent begins, in the grasp orientation. After the bring-up the host
// sends one ExploreCommand kExecute with the two targets (the firmware adds the other fingers on the
// finger's side) and the lift height: plan, clear, orient, descend, close until every used tip touches,
// lift, hold. The hand's execution has no return home: it holds at the lift height, and "home" is the end
// of its hold (the firmware reports held). Then the shake test runs while the hand holds.
//
// Labels (ground truth from the plant; the firmware never sees it):
//   force_stop     gripper: the close ended blocked on the object (the jaws stopped before fully closed);
//                  hand: the close ended with every used fingertip on the object (the execution lifts);
//   stop_opening_m gripper: the jaw opening then; hand: the thumb-to-finger tip distance then;
//   lifted         the object rose by at least lift_fraction x the lift height;
//   home_held      after the return home (hand: the end of the hold) the firmware reported the grasp
//                  stable (hand: held) and the object is held;
//   shake_held     held after every shake stage (shake_axes_held: one bit per stage);
//   slip_m         object displacement relative to the TCP from the end of the close to the end of the
//                  trial;
//   contacts, eps_l1, vol_l1, force_closure: contact_labels.hpp, taken at the end of the close;
//   outcome, reason the firmware's final status: hal::GraspOutcome / GraspReason (gripper),
//                  hal::ExploreOutcome / ExploreReason (hand); kNone (0) when the trial was cut;
//   force_evaluations the plant's force evaluations over the trial: its deterministic cost.
// "Held": the object is at least lift_fraction x lift height above its start and has moved less than
// held_slip_m relative to the TCP since the close (sim/lockstep/ground_truth.hpp: an ObjectRise and a
// SlipProbe marked at the end of the close).
// A start pose (gripper: the pre-grasp; hand: the descent start) or grasp the arm cannot reach (IK) is not
// run: outcome rejected, reason joint-limits; nor is one whose start already touches the object or the
// table: outcome collision, reason unexpected-contact. For the hand both are outcome rejected, reason
// target-unreachable. Both fail the filters. A hand grasp whose closing line misses the object is not run
// either (outcome rejected, reason no-finger-assigned); one spanning more than the hand's opposition fails
// the graspability filter and is run all the same.
//
// Deterministic: the same inputs and seed give the same record. Not real-time code; one trial at a time
// per TrialRunner (not thread-safe); separate runners may run in separate threads.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include "firmware/runtime/params.hpp"
#include "hal/api/devices/host_messages.hpp"
#include "host/dataset/trial_record.hpp"
#include "sim/lockstep/firmware_in_loop.hpp"
#include "sim/plant/plant_config.hpp"
#include "sim/trials/hand_grasp.hpp"
#include "sim/trials/shake_test.hpp"

namespace gk::sim::trials {

// The object of a trial: its parts and material (ObjectConfig::pose = the resting pose on the table).
struct TrialObject {
  std::string id;
  ObjectConfig config;
  double size_m = 0.0;  // longest side of its bounding box
};

// What is tried. TCP frame: z = approach (towards the object), y = closing direction of the jaws.
struct TrialGrasp {
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();  // TCP at the grasp, world
  double approach_distance_m = 0.05;                        // pre-grasp = grasp - distance * z
  double opening_m = 0.0;                                   // jaw opening before the close; 0 = full stroke
  double force_n = 40.0;                                    // grip force limit
  host::dataset::HypothesisSource source = host::dataset::HypothesisSource::kRandom;
  std::int64_t parent_index = -1;
  bool passed_filters = true;     // the source's filters (TrialRecord::passed_filters)
  std::uint8_t rejected_by = 0;   // bit per host/grasp FilterKind that rejected it
  host::dataset::GraspFace face;  // the hypothesis' face (box sources)
};

struct TrialOptions {
  host::dataset::Effector effector = host::dataset::Effector::kGripper;
  fw::Params params;  // the cell's firmware parameters (trial settings are applied on top)
  // sequencer.approach_speed_scale during trials: the firmware's default (the cell's 0.12 guards against
  // the real-time simulator's stalls, which lockstep has not; faster approaches exceed the joint limits of
  // the line tracking on some random approaches).
  double approach_speed_scale = 0.3;
  double reset_wait_s = 0.1;    // after the host's reset, before the grasp
  double max_virtual_s = 15.0;  // a trial that has not ended by then is cut (outcome none)
  // A trial whose plant needs more force evaluations than this is cut too (outcome none). A held box
  // trial takes about 40000, a cup (stiffer contact of many parts) up to about 150000; stiff contact on a
  // fine mesh feature can take a million. A count, so the cut is deterministic.
  long long max_realizations = 250000;
  double lift_fraction = 0.5;
  double held_slip_m = 0.03;
  ShakeConfig shake;
  HandGraspConfig hand;
  FirmwareTickHooks* hooks = nullptr;  // e.g. the allocation guard (sim/session/tick_alloc_counter.hpp)
};

// Where the effector's TCP sits on the flange in the cell's default plant.
Eigen::Isometry3d cell_flange_to_tcp(host::dataset::Effector effector);

class TrialRunner {
 public:
  explicit TrialRunner(const TrialOptions& options);

  // Runs one trial with options().effector. Fills the object, grasp and label fields of the record and seed;
  // the caller sets key, index, source bookkeeping it owns (object_id is set from the object).
  host::dataset::TrialRecord run(const TrialObject& object, const TrialGrasp& grasp, std::uint64_t seed);

  // Joint angles (rad) that put the effector's TCP at `tcp_in_world` (IK from the firmware's home posture),
  // or nothing when unreachable.
  std::optional<std::array<double, 6>> arm_joints_for(const Eigen::Isometry3d& tcp_in_world) const;

  const TrialOptions& options() const { return options_; }
  const Eigen::Isometry3d& flange_to_tcp() const { return flange_to_tcp_; }

 private:
  host::dataset::TrialRecord run_gripper(const TrialObject& object, const TrialGrasp& grasp,
                                         std::uint64_t seed);
  host::dataset::TrialRecord run_hand(const TrialObject& object, const TrialGrasp& grasp, std::uint64_t seed);

  TrialOptions options_;
  Eigen::Isometry3d flange_to_tcp_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d base_in_world_ = Eigen::Isometry3d::Identity();
};

}  // namespace gk::sim::trials
