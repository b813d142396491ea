#include "host/learn/grasp_examples.hpp"

#include <algorithm>
#include <cstdio>
#include <set>
#include <stdexcept>

namespace gk::host::learn {

namespace {

Eigen::Isometry3d to_isometry(const dataset::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.wxyz[0], p.wxyz[1], p.wxyz[2], p.wxyz[3]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.xyz[0], p.xyz[1], p.xyz[2]);
  return t;
}

// FNV-1a over the record keys: names the trials a model was trained on.
std::uint64_t key_digest(const std::vector<dataset::TrialRecord>& trials) {
  std::uint64_t h = 1469598103934665603ull;
  for (const dataset::TrialRecord& r : trials) {
    for (int b = 0; b < 8; ++b) {
      h ^= (r.key >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  return h;
}

}  // namespace

ExampleSet examples_from(const dataset::TrialFile& file, const std::string& name) {
  ExampleSet set;
  for (const dataset::TrialRecord& r : file.trials) {
    if (!r.face.has_face) continue;
    GraspExample e;
    e.features = grasp_features(r.face, to_isometry(r.grasp_pose), r.opening_m);
    e.eps_l1 = static_cast<float>(r.eps_l1);
    e.vol_l1 = static_cast<float>(r.vol_l1);
    e.force_closure = r.force_closure;
    e.success = r.home_held && r.shake_held;
    e.object_id = r.object_id;
    e.seed = r.seed;
    e.passed_filters = r.passed_filters;
    e.planner_rank = r.face.planner_rank;
    e.planner_eps_l1 = r.face.planner_eps_l1;
    e.key = r.key;
    set.examples.push_back(std::move(e));
  }
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(key_digest(file.trials)));
  set.origin = name + " (" + std::to_string(file.trials.size()) + " trials, " +
               std::to_string(set.examples.size()) + " on a face, keys " + digest + ")";
  return set;
}

ExampleSet load_examples(const std::vector<std::string>& files) {
  ExampleSet all;
  for (const std::string& f : files) {
    ExampleSet one = examples_from(dataset::read_trial_file(f), f);
    all.examples.insert(all.examples.end(), std::make_move_iterator(one.examples.begin()),
                        std::make_move_iterator(one.examples.end()));
    all.origin += (all.origin.empty() ? "" : "; ") + one.origin;
  }
  if (all.examples.empty()) throw std::runtime_error(all.origin + ": no trial on a box face");
  return all;
}

std::vector<std::string> object_ids(const ExampleSet& set) {
  std::set<std::string> ids;
  for (const GraspExample& e : set.examples) ids.insert(e.object_id);
  return {ids.begin(), ids.end()};
}

}  // namespace gk::host::learn
