// Merging trial files: union by key, conflicts named, output sorted by identity.
#include "host/dataset/trial_merge.hpp"

#include <algorithm>
#include <tuple>
#include <unordered_map>

namespace gk::host::dataset {

void sort_trials(std::vector<TrialRecord>& trials) {
  std::stable_sort(trials.begin(), trials.end(), [](const TrialRecord& a, const TrialRecord& b) {
    return std::tie(a.object_id, a.source, a.seed, a.index) <
           std::tie(b.object_id, b.source, b.seed, b.index);
  });
}

MergeSummary merge_trial_files(const std::vector<std::filesystem::path>& inputs,
                               const std::filesystem::path& out, const std::string& generator) {
  MergeSummary summary;
  std::vector<TrialRecord> merged;
  // key -> (position in merged, index of the input it came from)
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> seen;
  for (std::size_t f = 0; f < inputs.size(); ++f) {
    TrialFile file = read_trial_file(inputs[f]);
    summary.read += file.trials.size();
    for (TrialRecord& r : file.trials) {
      if (r.key != trial_key(r.object_id, r.effector, r.source, r.seed, r.index))
        throw TrialFileError(inputs[f].string() + ": trial " + describe_trial(r) +
                             ": key is not the trial key of its object, source, seed and index");
      const auto [it, inserted] = seen.try_emplace(r.key, merged.size(), f);
      if (inserted) {
        merged.push_back(std::move(r));
        continue;
      }
      const TrialRecord& taken = merged[it->second.first];
      const std::string field = first_difference(taken, r);
      if (!field.empty())
        throw TrialFileError("trial " + describe_trial(r) + " differs in " + field + " between " +
                             inputs[it->second.second].string() + " and " + inputs[f].string());
      ++summary.duplicates;
    }
  }
  sort_trials(merged);
  write_trial_file(out, merged, generator);
  summary.written = merged.size();
  return summary;
}

}  // namespace gk::host::dataset
