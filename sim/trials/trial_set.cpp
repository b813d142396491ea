#include "sim/trials/trial_set.hpp"

#include <algorithm>
#include <charconv>
#include <set>
#include <stdexcept>

#include "sim/devices/noise.hpp"
#include "sim/trials/box_grasps.hpp"
#include "sim/trials/perturbed_grasps.hpp"
#include "sim/trials/random_grasps.hpp"

namespace gk::sim::trials {

using host::dataset::HypothesisSource;

std::unique_ptr<GraspSource> make_grasp_source(HypothesisSource kind) {
  switch (kind) {
    case HypothesisSource::kBox:
      return std::make_unique<BoxGrasps>();
    case HypothesisSource::kRandom:
      return std::make_unique<RandomGrasps>();
    case HypothesisSource::kPerturb: {
      BoxGraspConfig parents;
      parents.valid_only = true;
      return std::make_unique<PerturbedGrasps>(std::make_unique<BoxGrasps>(parents));
    }
    case HypothesisSource::kEdgeContour:
    case HypothesisSource::kStrategy2d:
      break;
  }
  return nullptr;
}

bool parse_shard(const std::string& text, std::size_t& index, std::size_t& count) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  const char* b = text.data();
  const char* e = b + text.size();
  std::size_t i = 0, n = 0;
  const auto r1 = std::from_chars(b, b + slash, i);
  const auto r2 = std::from_chars(b + slash + 1, e, n);
  if (r1.ec != std::errc() || r1.ptr != b + slash || r2.ec != std::errc() || r2.ptr != e) return false;
  if (n == 0 || i >= n) return false;
  index = i;
  count = n;
  return true;
}

namespace {
TrialOptions for_effector(TrialOptions options, host::dataset::Effector effector) {
  options.effector = effector;
  return options;
}
}  // namespace

TrialSet::TrialSet(const TrialSetSpec& spec, const TrialOptions& options)
    : spec_(spec), runner_(for_effector(options, spec.effector)) {
  if (spec_.objects.empty()) throw std::invalid_argument("trial set: no objects");
  if (spec_.shard_count == 0 || spec_.shard_index >= spec_.shard_count)
    throw std::invalid_argument("trial set: shard index must be below the shard count");
  std::set<std::string> ids;
  for (const TrialObject& o : spec_.objects)
    if (!ids.insert(o.id).second)
      throw std::invalid_argument("trial set: duplicate object id '" + o.id + "'");
  std::size_t number = 0;
  for (std::size_t oi = 0; oi < spec_.objects.size(); ++oi) {
    std::unique_ptr<GraspSource> source = make_grasp_source(spec_.source);
    if (!source)
      throw std::invalid_argument(std::string("trial set: source ") + host::dataset::to_string(spec_.source) +
                                  " has no generator");
    const TrialObject& object = spec_.objects[oi];
    source->prepare(object, spec_.seed);
    const std::size_t n = std::min(spec_.trials_per_object, source->size());
    if (n < spec_.trials_per_object) {
      const std::string why = source->failure().empty() ? std::string() : ": " + source->failure();
      notes_.push_back(object.id + ": " + std::to_string(n) + " of " +
                       std::to_string(spec_.trials_per_object) + " trials (the source has " +
                       std::to_string(source->size()) + " grasps)" + why);
    }
    for (std::size_t i = 0; i < n; ++i, ++number) {
      if (number % spec_.shard_count != spec_.shard_index) continue;
      const auto index = static_cast<std::uint32_t>(i);
      planned_.push_back(
          {oi, index, host::dataset::trial_key(object.id, spec_.effector, spec_.source, spec_.seed, index)});
    }
    sources_.push_back(std::move(source));
  }
  total_ = number;
}

host::dataset::TrialRecord TrialSet::run(const PlannedTrial& trial) {
  const TrialObject& object = spec_.objects.at(trial.object);
  const TrialGrasp grasp = sources_.at(trial.object)->grasp(trial.index);
  host::dataset::TrialRecord r =
      runner_.run(object, grasp, derive_seed(spec_.seed, std::to_string(trial.key)));
  r.key = trial.key;
  r.index = trial.index;
  r.seed = spec_.seed;
  r.source = spec_.source;
  return r;
}

}  // namespace gk::sim::trials
