// Trial keys, the field-by-field comparison and the enum names.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "host/dataset/trial_record.hpp"
#include "tests/unit/host/dataset/trial_fixtures.hpp"

namespace gk::host::dataset {
namespace {

TEST(TrialKey, IsFnv1aOfTheIdentity) {
  // 64-bit FNV-1a over "box" 0x00, effector, source, seed (8 bytes LE), index (4 bytes LE), computed
  // independently.
  EXPECT_EQ(trial_key("box", Effector::kGripper, HypothesisSource::kBox, 1, 0), 0xea15a2dac9c73477ull);
  EXPECT_EQ(trial_key("mug", Effector::kGripper, HypothesisSource::kPerturb, 42, 7), 0x786d0c9c2254240bull);
  EXPECT_EQ(trial_key("", Effector::kGripper, HypothesisSource::kRandom, 0, 0), 0x9ebf426a77c7b0c4ull);
}

TEST(TrialKey, EveryIdentityFieldChangesIt) {
  const std::uint64_t k = trial_key("box", Effector::kGripper, HypothesisSource::kBox, 1, 0);
  EXPECT_NE(k, trial_key("box2", Effector::kGripper, HypothesisSource::kBox, 1, 0));
  EXPECT_NE(k, trial_key("box", Effector::kHand, HypothesisSource::kBox, 1, 0));
  EXPECT_NE(k, trial_key("box", Effector::kGripper, HypothesisSource::kRandom, 1, 0));
  EXPECT_NE(k, trial_key("box", Effector::kGripper, HypothesisSource::kBox, 2, 0));
  EXPECT_NE(k, trial_key("box", Effector::kGripper, HypothesisSource::kBox, 1, 1));
  // The separator keeps ("ab", ...) and ("a", ...) with a shifted byte apart.
  EXPECT_NE(trial_key("a", Effector::kGripper, HypothesisSource::kRandom, 0, 0),
            trial_key("a\x01", Effector::kGripper, HypothesisSource::kBox, 0, 0));
}

TEST(SameTrial, EqualRecordsAreTheSameTrial) {
  const TrialRecord a = testing::sample_trial("box", HypothesisSource::kBox, 3, 5);
  EXPECT_TRUE(same_trial(a, a));
  EXPECT_EQ(first_difference(a, testing::sample_trial("box", HypothesisSource::kBox, 3, 5)), "");
}

// Each field changed alone is found and named by its dataset name.
TEST(SameTrial, NamesEveryChangedField) {
  const TrialRecord base = testing::sample_trial("box", HypothesisSource::kBox, 3, 7);
  ASSERT_EQ(base.contacts.size(), 3u);
  const std::vector<std::pair<std::string, std::function<void(TrialRecord&)>>> changes = {
      {"key", [](TrialRecord& r) { r.key ^= 1; }},
      {"object_id", [](TrialRecord& r) { r.object_id += "x"; }},
      {"seed", [](TrialRecord& r) { ++r.seed; }},
      {"index", [](TrialRecord& r) { ++r.index; }},
      {"effector", [](TrialRecord& r) { r.effector = Effector::kGripper; }},
      {"source", [](TrialRecord& r) { r.source = HypothesisSource::kStrategy2d; }},
      {"parent_index", [](TrialRecord& r) { r.parent_index = 4; }},
      {"object_pose_xyz", [](TrialRecord& r) { r.object_pose.xyz[2] += 1e-9; }},
      {"object_pose_wxyz", [](TrialRecord& r) { r.object_pose.wxyz[3] = 0.25; }},
      {"object_mass_kg", [](TrialRecord& r) { r.object_mass_kg *= 2; }},
      {"object_friction", [](TrialRecord& r) { r.object_friction = 0.9; }},
      {"object_size_m", [](TrialRecord& r) { r.object_size_m = 1.0; }},
      {"grasp_pose_xyz", [](TrialRecord& r) { r.grasp_pose.xyz[0] = 0.0; }},
      {"grasp_pose_wxyz",
       [](TrialRecord& r) {
         r.grasp_pose.wxyz = {1, 0, 0, 0};
       }},
      {"pregrasp_pose_xyz", [](TrialRecord& r) { r.pregrasp_pose.xyz[1] = 0.0; }},
      {"pregrasp_pose_wxyz",
       [](TrialRecord& r) {
         r.pregrasp_pose.wxyz = {1, 0, 0, 0};
       }},
      {"grasp_type", [](TrialRecord& r) { r.grasp_type = 9; }},
      {"opening_m", [](TrialRecord& r) { r.opening_m = 0.0; }},
      {"approach_distance_m", [](TrialRecord& r) { r.approach_distance_m = 0.2; }},
      {"force_limit_n", [](TrialRecord& r) { r.force_limit_n = 1.0; }},
      {"has_face", [](TrialRecord& r) { r.face.has_face = !r.face.has_face; }},
      {"box_size_m", [](TrialRecord& r) { r.face.box_size_m[1] = 9.0; }},
      {"projection", [](TrialRecord& r) { r.face.projection[224] = 0.5f; }},
      {"face_size_m", [](TrialRecord& r) { r.face.face_size_m[2] = 0.5; }},
      {"closing_axis",
       [](TrialRecord& r) {
         r.face.closing_axis = static_cast<std::uint8_t>((r.face.closing_axis + 1) % 4);
       }},
      {"planner_rank", [](TrialRecord& r) { r.face.planner_rank = 17; }},
      {"planner_score", [](TrialRecord& r) { r.face.planner_score = 0.25; }},
      {"planner_eps_l1", [](TrialRecord& r) { r.face.planner_eps_l1 = 0.125; }},
      {"planner_vol_l1", [](TrialRecord& r) { r.face.planner_vol_l1 = 0.0625; }},
      {"planner_force_closure",
       [](TrialRecord& r) { r.face.planner_force_closure = !r.face.planner_force_closure; }},
      {"outcome", [](TrialRecord& r) { r.outcome = 200; }},
      {"reason", [](TrialRecord& r) { r.reason = 200; }},
      {"force_stop", [](TrialRecord& r) { r.force_stop = !r.force_stop; }},
      {"stop_opening_m", [](TrialRecord& r) { r.stop_opening_m = 0.5; }},
      {"lifted", [](TrialRecord& r) { r.lifted = !r.lifted; }},
      {"lift_height_m", [](TrialRecord& r) { r.lift_height_m = 2.0; }},
      {"shake_held", [](TrialRecord& r) { r.shake_held = !r.shake_held; }},
      {"shake_axes_held", [](TrialRecord& r) { r.shake_axes_held ^= 0x20; }},
      {"slip_m", [](TrialRecord& r) { r.slip_m = 3.0; }},
      {"home_held", [](TrialRecord& r) { r.home_held = !r.home_held; }},
      {"virtual_s", [](TrialRecord& r) { r.virtual_s = 0.0; }},
      {"force_evaluations", [](TrialRecord& r) { r.force_evaluations = 12345; }},
      {"eps_l1", [](TrialRecord& r) { r.eps_l1 = -1.0; }},
      {"vol_l1", [](TrialRecord& r) { r.vol_l1 = -1.0; }},
      {"force_closure", [](TrialRecord& r) { r.force_closure = !r.force_closure; }},
      {"contacts", [](TrialRecord& r) { r.contacts.pop_back(); }},
      {"contacts/position_m", [](TrialRecord& r) { r.contacts[2].position_m[0] = 1.0; }},
      {"contacts/normal", [](TrialRecord& r) { r.contacts[1].normal[2] = 1.0; }},
      {"contacts/force_n", [](TrialRecord& r) { r.contacts[0].force_n[0] = 7.0; }},
      {"contacts/link", [](TrialRecord& r) { r.contacts[0].link = 16; }},
  };
  for (const auto& [name, change] : changes) {
    TrialRecord changed = base;
    change(changed);
    EXPECT_EQ(first_difference(base, changed), name);
    EXPECT_FALSE(same_trial(base, changed)) << name;
  }
}

TEST(SameTrial, ComparesDoublesBitwise) {
  TrialRecord a = testing::sample_trial("box", HypothesisSource::kRandom, 1, 1);
  TrialRecord b = a;
  a.slip_m = b.slip_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(same_trial(a, b));
  a.slip_m = 0.0;
  b.slip_m = -0.0;
  EXPECT_EQ(first_difference(a, b), "slip_m");
}

TEST(TrialRecordNames, EnumsAndDescription) {
  EXPECT_STREQ(to_string(Effector::kGripper), "gripper");
  EXPECT_STREQ(to_string(Effector::kHand), "hand");
  EXPECT_STREQ(to_string(HypothesisSource::kBox), "box");
  EXPECT_STREQ(to_string(HypothesisSource::kRandom), "random");
  EXPECT_STREQ(to_string(HypothesisSource::kPerturb), "perturb");
  EXPECT_STREQ(to_string(HypothesisSource::kEdgeContour), "edge_contour");
  EXPECT_STREQ(to_string(HypothesisSource::kStrategy2d), "strategy_2d");
  const TrialRecord r = testing::sample_trial("box", HypothesisSource::kBox, 1, 0);
  EXPECT_EQ(describe_trial(r), "box/box/1/0 (key 0xea15a2dac9c73477)");
}

}  // namespace
}  // namespace gk::host::dataset
