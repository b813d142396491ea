#pragma once
// Training and evaluation examples from grasp-trial files: one per trial on a box face, with the
// features (grasp_features.hpp), the source's static labels, the dynamic label and what the baseline
// rankers need. Not real-time code.

#include <cstdint>
#include <string>
#include <vector>

#include "host/dataset/trial_file.hpp"
#include "host/learn/grasp_features.hpp"

namespace gk::host::learn {

struct GraspExample {
  FeatureRow features{};
  // The source's teacher: L1 quality and force closure of the contacts on the object at the close.
  float eps_l1 = 0.0f;
  float vol_l1 = 0.0f;
  bool force_closure = false;
  bool success = false;  // held after the return home and through the shake test
  // The hypothesis' group (one planner run: object and seed) and the baselines' inputs.
  std::string object_id;
  std::uint64_t seed = 0;
  bool passed_filters = false;
  std::int32_t planner_rank = -1;  // -1: not ranked by the planner
  double planner_eps_l1 = 0.0;     // NaN when the planner did not score it
  std::uint64_t key = 0;
};

struct ExampleSet {
  std::vector<GraspExample> examples;
  std::string origin;  // the files and their record counts and key digest (recorded in a model file)
};

// The face trials of `files` (records with has_face; the others are skipped), in file order. Throws
// std::runtime_error naming the file when one cannot be read or when none has a face.
ExampleSet load_examples(const std::vector<std::string>& files);

// Examples of one trial file already read (for tests and tools that hold a TrialFile).
ExampleSet examples_from(const dataset::TrialFile& file, const std::string& name);

// The distinct object ids of `set`, sorted.
std::vector<std::string> object_ids(const ExampleSet& set);

}  // namespace gk::host::learn
