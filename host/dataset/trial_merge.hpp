#pragma once
// Union of trial files by key (the shards of one generate run, or runs to be combined). Not real-time code.

#include <filesystem>
#include <string>
#include <vector>

#include "host/dataset/trial_file.hpp"

namespace gk::host::dataset {

// Sorts by (object_id, source, seed, index): the order of every merged file, so the union of the shards
// of a run equals the serial run record for record.
void sort_trials(std::vector<TrialRecord>& trials);

struct MergeSummary {
  std::size_t read = 0;        // records in all inputs
  std::size_t duplicates = 0;  // records equal (same_trial) to one already taken
  std::size_t written = 0;     // records in the output
};

// Reads every input, takes the union by key and writes it sorted to `out` (write_trial_file) with
// `generator` as its generator attribute. Throws TrialFileError when an input cannot be read, a record's
// key is not trial_key of its identity, or one key has different content in two records (the message
// names the trial, the differing field and both files); `out` is then unchanged.
MergeSummary merge_trial_files(const std::vector<std::filesystem::path>& inputs,
                               const std::filesystem::path& out, const std::string& generator);

}  // namespace gk::host::dataset
