#pragma once
// Deterministic trial records for the dataset tests: every field set from the trial's identity, so two
// calls with the same identity give same_trial records and different identities differ in most fields.

#include <cmath>
#include <string>
#include <vector>

#include "host/dataset/trial_record.hpp"

namespace gk::host::dataset::testing {

inline TrialRecord sample_trial(const std::string& object_id, HypothesisSource source, std::uint64_t seed,
                                std::uint32_t index) {
  TrialRecord r;
  r.effector = (index % 2 == 0) ? Effector::kGripper : Effector::kHand;
  r.key = trial_key(object_id, r.effector, source, seed, index);
  r.object_id = object_id;
  r.seed = seed;
  r.index = index;
  r.source = source;
  r.parent_index = source == HypothesisSource::kPerturb ? static_cast<std::int64_t>(index / 2) : -1;
  const double u = static_cast<double>(r.key % 1000) / 1000.0;  // in [0, 1), differs between trials
  r.object_pose = {{0.4 + 0.1 * u, -0.2, 0.05}, {std::sqrt(1.0 - 0.25 * u * u), 0.0, 0.0, 0.5 * u}};
  r.object_mass_kg = 0.1 + u;
  r.object_friction = 0.3 + 0.5 * u;
  r.object_size_m = 0.05 + 0.1 * u;
  r.grasp_pose = {{0.45, -0.2 + 0.01 * index, 0.1}, {0.0, 1.0, 0.0, 0.0}};
  r.pregrasp_pose = {{0.45, -0.2 + 0.01 * index, 0.2}, {0.0, 1.0, 0.0, 0.0}};
  r.grasp_type = static_cast<std::uint8_t>(index % 3);
  r.opening_m = 0.08 - 0.01 * u;
  r.approach_distance_m = 0.1;
  r.force_limit_n = 20.0 + static_cast<double>(seed % 7);
  r.face.has_face = source == HypothesisSource::kBox;
  if (r.face.has_face) {
    r.face.box_size_m = {0.05, 0.04 + 0.01 * u, 0.03};
    for (int c = 0; c < kProjectionCells; ++c)
      r.face.projection[static_cast<std::size_t>(c)] =
          (c % 7 == 0) ? 0.0f : 0.001f * static_cast<float>(c % 31);
    r.face.face_size_m = {0.04 + 0.01 * u, 0.05, 0.03};
    r.face.closing_axis = static_cast<std::uint8_t>(index % 4);
    r.face.planner_rank = index % 2 == 0 ? static_cast<std::int32_t>(index / 2) : -1;
    r.face.planner_score = 0.1 * u;
    r.face.planner_eps_l1 = 0.01 * u;
    r.face.planner_vol_l1 = 0.001 * u;
    r.face.planner_force_closure = index % 3 != 0;
  }
  r.outcome = static_cast<std::uint8_t>(1 + index % 3);
  r.reason = static_cast<std::uint8_t>(index % 5);
  r.force_stop = (r.key >> 3) % 4 != 0;
  r.stop_opening_m = r.force_stop ? 0.03 + 0.02 * u : 0.0;
  r.lifted = r.force_stop && (r.key >> 7) % 3 != 0;
  r.lift_height_m = r.lifted ? 0.1 : 0.01 * u;
  r.shake_held = r.lifted && (r.key >> 11) % 2 == 0;
  r.shake_axes_held = static_cast<std::uint8_t>(r.shake_held ? 0x3f : (r.key >> 13) & 0x1f);
  r.slip_m = 0.002 * u;
  r.home_held = r.shake_held && (r.key >> 17) % 5 != 0;
  r.virtual_s = 4.0 + u;
  const std::uint32_t contacts = index % 4;  // 0..3, so some trials have none
  for (std::uint32_t c = 0; c < contacts; ++c) {
    TrialContact k;
    k.position_m = {0.01 * c, -0.02, 0.03 + u};
    k.normal = {0.0, c % 2 == 0 ? 1.0 : -1.0, 0.0};
    k.force_n = {0.5, -3.0 * c, 1.0};
    k.link = static_cast<std::int32_t>(4 * c + 3);
    r.contacts.push_back(k);
  }
  r.eps_l1 = contacts >= 2 ? 0.01 * u : 0.0;
  r.vol_l1 = contacts >= 2 ? 1e-6 * u : 0.0;
  r.force_closure = contacts >= 2 && r.eps_l1 > 0.0;
  return r;
}

// Trials of `objects` x sources box, random and perturb x `seeds` x `per` indices, in that nesting order.
inline std::vector<TrialRecord> sample_run(const std::vector<std::string>& objects, std::uint64_t seeds,
                                           std::uint32_t per) {
  std::vector<TrialRecord> out;
  for (const std::string& o : objects)
    for (const HypothesisSource s :
         {HypothesisSource::kBox, HypothesisSource::kRandom, HypothesisSource::kPerturb})
      for (std::uint64_t seed = 1; seed <= seeds; ++seed)
        for (std::uint32_t i = 0; i < per; ++i) out.push_back(sample_trial(o, s, seed, i));
  return out;
}

}  // namespace gk::host::dataset::testing
