#pragma once
// Record-by-record comparison of two trial files. Not real-time code.

#include <string>
#include <vector>

#include "host/dataset/trial_record.hpp"

namespace gk::host::dataset {

// The first difference between two record lists, "" when both hold the same trials (same_trial for every
// key, each key once, order ignored). Names `a_name`/`b_name` in the message: a trial in one but not the
// other, a differing field, a key repeated in one list.
std::string diff_trials(const std::vector<TrialRecord>& a, const std::vector<TrialRecord>& b,
                        const std::string& a_name, const std::string& b_name);

}  // namespace gk::host::dataset
