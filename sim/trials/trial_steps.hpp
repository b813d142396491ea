#pragma once
// Steps shared by the gripper trial (grasp_trial.cpp) and the hand trial (hand_trial.cpp): the record's
// inputs, the trial's scenario and session, the cost budget and the ground-truth labels (with the shake
// test). Internal to sim/trials; not real-time code.

#include <Eigen/Geometry>
#include <cstdint>

#include "host/dataset/trial_record.hpp"
#include "sim/lockstep/ground_truth.hpp"
#include "sim/lockstep/hil_session.hpp"
#include "sim/plant/plant.hpp"
#include "sim/trials/grasp_trial.hpp"

namespace gk::sim::trials::detail {

// host/grasp FilterKind bits of TrialRecord::rejected_by.
inline constexpr std::uint8_t kGraspabilityBit = 1u << 3, kReachabilityBit = 1u << 4;

host::dataset::Pose to_record_pose(const Eigen::Isometry3d& t);

// A record with the identity, object and grasp inputs of a trial filled in (labels at their defaults).
host::dataset::TrialRecord start_record(const TrialObject& object, const TrialGrasp& grasp,
                                        std::uint64_t seed, host::dataset::Effector effector);

// The lockstep scenario of a trial: `object` alone on the table, the effector `tool`, no grasp block, cut at
// options.max_virtual_s.
Scenario trial_scenario(const TrialObject& object, ToolKind tool, std::uint64_t seed,
                        const TrialOptions& options);
// The session of a trial: the cell's parameters with the firmware's home at `home_q`, the trial's seed,
// reset wait and hooks.
HilOptions trial_session_options(const TrialOptions& options, const std::array<double, 6>& home_q,
                                 std::uint64_t seed);

// The plant's force evaluations since construction against the trial's cap (TrialOptions::max_realizations).
class CostBudget {
 public:
  CostBudget(const Plant& plant, long long max_realizations)
      : plant_(plant), start_(plant.stats().realizations), max_(max_realizations) {}
  bool over() const { return used() > max_; }
  long long used() const { return plant_.stats().realizations - start_; }

 private:
  const Plant& plant_;
  long long start_;
  long long max_;
};

// The labels both trials take from the plant (grasp_trial.hpp): the contact set at the close, "held", and
// the end of the trial with its shake test. Construct it right after the session, before any step; it
// adds its slip probe to the session and must outlive the session's last step.
class PlantLabels {
 public:
  PlantLabels(HilSession& session, int object, const TrialObject& spec, const TrialOptions& options);

  // The close ended on the object (the firmware lifts): the slip mark and the contact set's labels.
  void closed(host::dataset::TrialRecord& rec);
  // Closed, at least lift_fraction x the lift height above the start, less than held_slip_m of slip.
  bool held() const;
  bool over_budget() const { return budget_.over(); }
  // The end: force_stop, lifted (from `highest_rise_m`), home_held (`firmware_held` and held()), the shake
  // test when home_held, slip, virtual time and cost. `cut`: the trial did not finish (no labels held).
  void finish(host::dataset::TrialRecord& rec, bool cut, bool firmware_held, double highest_rise_m);

 private:
  HilSession& session_;
  int object_;
  double mu_;
  const TrialOptions& options_;
  double lift_m_;
  ObjectRise rise_;
  SlipProbe slip_;
  CostBudget budget_;
  bool closed_ = false;
};

}  // namespace gk::sim::trials::detail
