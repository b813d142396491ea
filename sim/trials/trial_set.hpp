#pragma once
// A set of grasp trials: every object, one grasp source, `trials_per_object` trials each (fewer when the
// source's sequence is shorter: the box planner makes a finite number of hypotheses), one seed.
// The trials are numbered object-major; shard I of N holds the trials whose number n has n mod N == I, so
// the shards of a set partition it and their union is the whole set. Each trial's key is
// host::dataset::trial_key(object, effector, source, seed, index) and its plant seed derives from the set's
// seed and the key: a trial's record does not depend on the shard, the order or the resume point. Not
// real-time code; one TrialSet per thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/dataset/trial_record.hpp"
#include "sim/trials/grasp_source.hpp"
#include "sim/trials/grasp_trial.hpp"

namespace gk::sim::trials {

struct TrialSetSpec {
  std::vector<TrialObject> objects;  // ids unique, each at its resting pose
  host::dataset::Effector effector = host::dataset::Effector::kGripper;
  host::dataset::HypothesisSource source = host::dataset::HypothesisSource::kRandom;
  std::size_t trials_per_object = 10;
  std::uint64_t seed = 1;
  std::size_t shard_index = 0;  // 0 <= shard_index < shard_count
  std::size_t shard_count = 1;
};

struct PlannedTrial {
  std::size_t object = 0;  // index into TrialSetSpec::objects
  std::uint32_t index = 0;
  std::uint64_t key = 0;
};

// The source of `kind` (the box planner plans for the gripper, whatever the effector: the same hypotheses
// are tried with both). kEdgeContour and kStrategy2d have no generator yet: null.
std::unique_ptr<GraspSource> make_grasp_source(host::dataset::HypothesisSource kind);

// Parses "I/N" (0 <= I < N). False for anything else.
bool parse_shard(const std::string& text, std::size_t& index, std::size_t& count);

class TrialSet {
 public:
  // The runner uses `options` with the spec's effector. Prepares the source for every object (the box source
  // plans on a view of each). Throws std::invalid_argument for a bad spec (no objects, duplicate ids, bad
  // shard, a source without a generator).
  TrialSet(const TrialSetSpec& spec, const TrialOptions& options);

  // This shard's trials, in order.
  const std::vector<PlannedTrial>& planned() const { return planned_; }
  // Trials of the whole set (all shards).
  std::size_t total() const { return total_; }
  // One line per object whose source gave fewer grasps than asked, with the reason.
  const std::vector<std::string>& notes() const { return notes_; }

  host::dataset::TrialRecord run(const PlannedTrial& trial);

  const TrialSetSpec& spec() const { return spec_; }

 private:
  TrialSetSpec spec_;
  TrialRunner runner_;
  std::vector<std::unique_ptr<GraspSource>> sources_;  // one per object
  std::vector<PlannedTrial> planned_;
  std::size_t total_ = 0;
  std::vector<std::string> notes_;
};

}  // namespace gk::sim::trials
