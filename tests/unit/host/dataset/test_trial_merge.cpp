// Merging trial files: union, equal duplicates, conflicts, order; and the record diff.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <tuple>

#include "host/dataset/trial_diff.hpp"
#include "host/dataset/trial_merge.hpp"
#include "tests/unit/host/dataset/temp_dir_test.hpp"
#include "tests/unit/host/dataset/trial_fixtures.hpp"

namespace gk::host::dataset {
namespace {

namespace fs = std::filesystem;

class TrialMergeTest : public testing::TempDirTest {
 protected:
  fs::path write(const std::string& name, const std::vector<TrialRecord>& trials) {
    write_trial_file(dir_ / name, trials, name);
    return dir_ / name;
  }
};

std::string merge_error(const std::vector<fs::path>& inputs, const fs::path& out) {
  try {
    merge_trial_files(inputs, out, "merge");
  } catch (const TrialFileError& e) {
    return e.what();
  }
  return "";
}

// The shards of a run, each in its own order, merge into the serial run sorted by identity.
TEST_F(TrialMergeTest, UnionOfShardsEqualsTheSortedSerialRun) {
  std::vector<TrialRecord> serial = testing::sample_run({"mug", "box", "cup"}, 3, 4);
  std::vector<std::vector<TrialRecord>> shards(4);
  std::mt19937 rng(5);
  for (std::size_t i = 0; i < serial.size(); ++i) shards[rng() % 4].push_back(serial[i]);
  std::vector<fs::path> inputs;
  for (std::size_t s = 0; s < shards.size(); ++s) {
    std::shuffle(shards[s].begin(), shards[s].end(), rng);
    inputs.push_back(write("shard-" + std::to_string(s) + ".h5", shards[s]));
  }
  const MergeSummary summary = merge_trial_files(inputs, dir_ / "merged.h5", "gripkit dataset merge");
  EXPECT_EQ(summary.read, serial.size());
  EXPECT_EQ(summary.duplicates, 0u);
  EXPECT_EQ(summary.written, serial.size());
  const TrialFile merged = read_trial_file(dir_ / "merged.h5");
  EXPECT_EQ(merged.generator, "gripkit dataset merge");
  ASSERT_EQ(merged.trials.size(), serial.size());
  for (std::size_t i = 1; i < merged.trials.size(); ++i) {
    const TrialRecord& a = merged.trials[i - 1];
    const TrialRecord& b = merged.trials[i];
    EXPECT_LT(std::tie(a.object_id, a.source, a.seed, a.index),
              std::tie(b.object_id, b.source, b.seed, b.index));
  }
  EXPECT_EQ(merged.trials.front().object_id, "box");
  sort_trials(serial);
  for (std::size_t i = 0; i < serial.size(); ++i) EXPECT_TRUE(same_trial(merged.trials[i], serial[i])) << i;
  EXPECT_EQ(diff_trials(merged.trials, serial, "merged", "serial"), "");
}

TEST_F(TrialMergeTest, EqualDuplicatesAreTakenOnce) {
  const std::vector<TrialRecord> run = testing::sample_run({"box"}, 2, 3);
  const std::vector<TrialRecord> part(run.begin(), run.begin() + 5);
  const MergeSummary s =
      merge_trial_files({write("all.h5", run), write("part.h5", part)}, dir_ / "out.h5", "m");
  EXPECT_EQ(s.read, run.size() + part.size());
  EXPECT_EQ(s.duplicates, part.size());
  EXPECT_EQ(s.written, run.size());
  EXPECT_EQ(read_trial_file(dir_ / "out.h5").trials.size(), run.size());
}

TEST_F(TrialMergeTest, AConflictNamesTheTrialTheFieldAndBothFiles) {
  const std::vector<TrialRecord> run = testing::sample_run({"box"}, 1, 3);
  std::vector<TrialRecord> other(run.begin(), run.begin() + 2);
  other[1].lifted = !other[1].lifted;
  const fs::path a = write("a.h5", run);
  const fs::path b = write("b.h5", other);
  write_trial_file(dir_ / "out.h5", {}, "before");
  const std::string e = merge_error({a, b}, dir_ / "out.h5");
  EXPECT_EQ(e, "trial " + describe_trial(other[1]) + " differs in lifted between " + a.string() + " and " +
                   b.string());
  EXPECT_EQ(read_trial_file(dir_ / "out.h5").generator, "before");  // output untouched
}

TEST_F(TrialMergeTest, RefusesAKeyThatIsNotTheTrialKey) {
  std::vector<TrialRecord> run = testing::sample_run({"box"}, 1, 2);
  run[1].key += 1;
  const std::string e = merge_error({write("bad.h5", run)}, dir_ / "out.h5");
  EXPECT_NE(e.find("key is not the trial key"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir_ / "out.h5"));
}

TEST_F(TrialMergeTest, ReportsAnUnreadableInput) {
  const std::string e = merge_error({dir_ / "missing.h5"}, dir_ / "out.h5");
  EXPECT_EQ(e, (dir_ / "missing.h5").string() + ": no such file");
}

TEST(TrialDiff, FindsTheFirstDifference) {
  const std::vector<TrialRecord> run = testing::sample_run({"box"}, 1, 3);
  std::vector<TrialRecord> reversed(run.rbegin(), run.rend());
  EXPECT_EQ(diff_trials(run, reversed, "a", "b"), "");  // order is ignored
  std::vector<TrialRecord> changed = run;
  changed[4].virtual_s += 1.0;
  EXPECT_EQ(diff_trials(run, changed, "a", "b"), "trial " + describe_trial(run[4]) + " differs in virtual_s");
  std::vector<TrialRecord> shorter(run.begin(), run.end() - 1);
  EXPECT_EQ(diff_trials(run, shorter, "a", "b"),
            "trial " + describe_trial(run.back()) + " is in a, not in b");
  EXPECT_EQ(diff_trials(shorter, run, "a", "b"),
            "trial " + describe_trial(run.back()) + " is in b, not in a");
  std::vector<TrialRecord> twice = run;
  twice.push_back(run[0]);
  EXPECT_EQ(diff_trials(twice, run, "a", "b"), "trial " + describe_trial(run[0]) + " is in a twice");
}

}  // namespace
}  // namespace gk::host::dataset
