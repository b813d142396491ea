// Comparison of two trial lists by key.
#include "host/dataset/trial_diff.hpp"

#include <unordered_map>

namespace gk::host::dataset {
namespace {

// key -> record; "" or the message naming a repeated key.
std::string index_by_key(const std::vector<TrialRecord>& trials, const std::string& name,
                         std::unordered_map<std::uint64_t, const TrialRecord*>& index) {
  for (const TrialRecord& r : trials)
    if (!index.emplace(r.key, &r).second) return "trial " + describe_trial(r) + " is in " + name + " twice";
  return "";
}

}  // namespace

std::string diff_trials(const std::vector<TrialRecord>& a, const std::vector<TrialRecord>& b,
                        const std::string& a_name, const std::string& b_name) {
  std::unordered_map<std::uint64_t, const TrialRecord*> in_a;
  std::unordered_map<std::uint64_t, const TrialRecord*> in_b;
  if (std::string e = index_by_key(a, a_name, in_a); !e.empty()) return e;
  if (std::string e = index_by_key(b, b_name, in_b); !e.empty()) return e;
  for (const TrialRecord& r : a) {
    const auto it = in_b.find(r.key);
    if (it == in_b.end()) return "trial " + describe_trial(r) + " is in " + a_name + ", not in " + b_name;
    if (const std::string field = first_difference(r, *it->second); !field.empty())
      return "trial " + describe_trial(r) + " differs in " + field;
  }
  for (const TrialRecord& r : b)
    if (!in_a.contains(r.key))
      return "trial " + describe_trial(r) + " is in " + b_name + ", not in " + a_name;
  return "";
}

}  // namespace gk::host::dataset
