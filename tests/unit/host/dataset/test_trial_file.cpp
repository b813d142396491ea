// HDF5 trial files: round trip of every field, refusals, and the atomic rewrite.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "host/dataset/trial_file.hpp"
#include "tests/unit/host/dataset/temp_dir_test.hpp"
#include "tests/unit/host/dataset/trial_fixtures.hpp"

namespace gk::host::dataset {
namespace {

namespace fs = std::filesystem;

using TrialFileTest = testing::TempDirTest;

// The name a write goes through before its rename.
fs::path tmp_of(const fs::path& path) {
  fs::path tmp = path;
  tmp += ".tmp";
  return tmp;
}

void expect_same(const std::vector<TrialRecord>& a, const std::vector<TrialRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(first_difference(a[i], b[i]), "") << "record " << i;
}

std::string error_of(const fs::path& path) {
  try {
    read_trial_file(path);
  } catch (const TrialFileError& e) {
    return e.what();
  }
  return "";
}

TEST_F(TrialFileTest, RoundTripsEveryField) {
  std::vector<TrialRecord> trials = testing::sample_run({"box", "mug_\xc3\xa9"}, 2, 5);
  // Corner values: NaN and infinities, -0.0, extreme integers, an empty contact list, a long id.
  trials[0].slip_m = std::numeric_limits<double>::quiet_NaN();
  trials[0].face.projection[17] = std::numeric_limits<float>::quiet_NaN();
  trials[0].eps_l1 = -std::numeric_limits<double>::infinity();
  trials[1].lift_height_m = -0.0;
  trials[1].seed = std::numeric_limits<std::uint64_t>::max();
  trials[1].parent_index = std::numeric_limits<std::int64_t>::min();
  trials[2].contacts.clear();
  trials[3].object_id = std::string(300, 'o');
  trials[3].effector = Effector::kHand;
  trials[3].source = HypothesisSource::kStrategy2d;
  trials[3].contacts.back().link = -5;
  const fs::path path = dir_ / "trials.h5";
  write_trial_file(path, trials, "gripkit dataset generate --objects box,mug");
  const TrialFile back = read_trial_file(path);
  EXPECT_EQ(back.schema_version, kTrialSchemaVersion);
  EXPECT_EQ(back.generator, "gripkit dataset generate --objects box,mug");
  expect_same(trials, back.trials);
  // Spot checks independent of same_trial.
  EXPECT_TRUE(std::isnan(back.trials[0].slip_m));
  EXPECT_TRUE(std::isnan(back.trials[0].face.projection[17]));
  EXPECT_TRUE(std::signbit(back.trials[1].lift_height_m));
  EXPECT_EQ(back.trials[1].seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_TRUE(back.trials[2].contacts.empty());
  EXPECT_EQ(back.trials[3].object_id.size(), 300u);
  EXPECT_EQ(back.trials[5].object_id, "box");
  EXPECT_EQ(back.trials[3].source, HypothesisSource::kStrategy2d);
  EXPECT_EQ(back.trials[3].contacts.back().link, -5);
  EXPECT_FALSE(fs::exists(tmp_of(path)));
}

TEST_F(TrialFileTest, RoundTripsAnEmptyFileAndNoContactsAtAll) {
  const fs::path path = dir_ / "empty.h5";
  write_trial_file(path, {}, "");
  const TrialFile back = read_trial_file(path);
  EXPECT_TRUE(back.trials.empty());
  EXPECT_EQ(back.generator, "");
  std::vector<TrialRecord> trials = {testing::sample_trial("box", HypothesisSource::kRandom, 1, 0)};
  ASSERT_TRUE(trials[0].contacts.empty());
  write_trial_file(path, trials, "x");
  expect_same(trials, read_trial_file(path).trials);
}

TEST_F(TrialFileTest, StoresTheDocumentedLayout) {
  const std::vector<TrialRecord> trials = testing::sample_run({"box"}, 1, 4);  // 12 trials, 18 contacts
  const fs::path path = dir_ / "layout.h5";
  write_trial_file(path, trials, "g");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const auto shape = [&](const char* name) {
    const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
    EXPECT_GE(ds, 0) << name;
    const hid_t space = H5Dget_space(ds);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
    const hid_t dcpl = H5Dget_create_plist(ds);
    EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED) << name;
    bool deflate = false;
    for (int f = 0; f < H5Pget_nfilters(dcpl); ++f) {
      unsigned flags = 0;
      size_t nelmts = 0;
      deflate |= H5Pget_filter2(dcpl, static_cast<unsigned>(f), &flags, &nelmts, nullptr, 0, nullptr,
                                nullptr) == H5Z_FILTER_DEFLATE;
    }
    EXPECT_TRUE(deflate) << name;
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Dclose(ds);
    return std::vector<hsize_t>(dims, dims + rank);
  };
  EXPECT_EQ(shape("/trials/key"), (std::vector<hsize_t>{12}));
  EXPECT_EQ(shape("/trials/projection"), (std::vector<hsize_t>{12, 225}));
  EXPECT_EQ(shape("/trials/object_pose_wxyz"), (std::vector<hsize_t>{12, 4}));
  EXPECT_EQ(shape("/trials/contact_offset"), (std::vector<hsize_t>{13}));
  EXPECT_EQ(shape("/contacts/position_m"), (std::vector<hsize_t>{18, 3}));
  EXPECT_EQ(shape("/contacts/link"), (std::vector<hsize_t>{18}));
  H5Fclose(file);
}

TEST_F(TrialFileTest, RefusesMissingNonHdf5AndForeignFiles) {
  EXPECT_NE(error_of(dir_ / "nope.h5").find("no such file"), std::string::npos);
  std::ofstream(dir_ / "text.h5") << "not hdf5\n";
  EXPECT_EQ(error_of(dir_ / "text.h5"), (dir_ / "text.h5").string() + ": not an HDF5 file");
  const hid_t file = H5Fcreate((dir_ / "other.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(file);
  EXPECT_NE(error_of(dir_ / "other.h5").find("not a gripkit trial file"), std::string::npos);
}

TEST_F(TrialFileTest, RefusesAnotherSchemaVersion) {
  const fs::path path = dir_ / "v2.h5";
  write_trial_file(path, testing::sample_run({"box"}, 1, 2), "g");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t attr = H5Aopen(file, "schema_version", H5P_DEFAULT);
  const std::int32_t v2 = kTrialSchemaVersion + 1;
  ASSERT_GE(H5Awrite(attr, H5T_NATIVE_INT32, &v2), 0);
  H5Aclose(attr);
  H5Fclose(file);
  const std::string e = error_of(path);
  EXPECT_EQ(e, path.string() + ": trial schema version " + std::to_string(v2) +
                   ", this gripkit reads version " + std::to_string(kTrialSchemaVersion));
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST_F(TrialFileTest, RefusesAnInconsistentLayout) {
  const fs::path path = dir_ / "cut.h5";
  write_trial_file(path, testing::sample_run({"box"}, 1, 2), "g");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(H5Ldelete(file, "/trials/lifted", H5P_DEFAULT), 0);
  H5Fclose(file);
  EXPECT_EQ(error_of(path), path.string() + ": no dataset /trials/lifted");
}

// A dataset extended far beyond what the file holds (unwritten chunks cost nothing) is refused before
// its rows are allocated.
TEST_F(TrialFileTest, RefusesARowCountTheFileCannotHold) {
  const fs::path path = dir_ / "huge.h5";
  write_trial_file(path, testing::sample_run({"box"}, 1, 2), "g");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(file, "/trials/key", H5P_DEFAULT);
  const hsize_t rows[1] = {1'000'000'000'000ull};
  ASSERT_GE(H5Dset_extent(ds, rows), 0);
  H5Dclose(ds);
  H5Fclose(file);
  EXPECT_EQ(error_of(path),
            path.string() + ": /trials claims 1000000000000 rows, more than the file can hold");
}

// A writer killed before the rename leaves FILE.tmp behind; FILE keeps the previous content and the next
// write replaces both.
TEST_F(TrialFileTest, ALeftoverTmpDoesNotReplaceTheFile) {
  const fs::path path = dir_ / "run.h5";
  const std::vector<TrialRecord> first = testing::sample_run({"box"}, 1, 3);
  write_trial_file(path, first, "first");
  const fs::path tmp = tmp_of(path);
  std::ofstream(tmp) << "half a file";
  const TrialFile kept = read_trial_file(path);
  EXPECT_EQ(kept.generator, "first");
  expect_same(first, kept.trials);
  const std::vector<TrialRecord> second = testing::sample_run({"box", "mug"}, 1, 3);
  write_trial_file(path, second, "second");
  expect_same(second, read_trial_file(path).trials);
  EXPECT_FALSE(fs::exists(tmp));
}

TEST_F(TrialFileTest, AFailedWriteLeavesTheFileUnchanged) {
  const fs::path path = dir_ / "run.h5";
  const std::vector<TrialRecord> first = testing::sample_run({"box"}, 1, 2);
  write_trial_file(path, first, "first");
  const fs::path tmp = tmp_of(path);
  fs::create_directory(tmp);  // FILE.tmp cannot be created as a file
  EXPECT_THROW(write_trial_file(path, testing::sample_run({"mug"}, 1, 2), "second"), TrialFileError);
  const TrialFile kept = read_trial_file(path);
  EXPECT_EQ(kept.generator, "first");
  expect_same(first, kept.trials);
}

// A checkpointing writer killed at arbitrary moments, most of them inside a write (FILE.tmp exists): FILE is
// always one complete version.
TEST_F(TrialFileTest, AKilledWriterKeepsACompleteFile) {
  const fs::path path = dir_ / "checkpoint.h5";
  const fs::path tmp = tmp_of(path);
  const std::vector<TrialRecord> small = testing::sample_run({"box"}, 2, 20);
  const std::vector<TrialRecord> large = testing::sample_run({"box", "mug", "cup"}, 2, 20);
  write_trial_file(path, small, "small");
  int killed_inside_a_write = 0;
  for (int round = 0; round < 6; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) {
        try {
          write_trial_file(path, i % 2 == 0 ? large : small, i % 2 == 0 ? "large" : "small");
        } catch (...) {
          ::_exit(3);
        }
      }
    }
    // Let a few writes complete, then kill as soon as a write is under way.
    std::this_thread::sleep_for(std::chrono::milliseconds(5 + 9 * round));
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!fs::exists(tmp) && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer failed on its own";
    killed_inside_a_write += fs::exists(tmp) ? 1 : 0;
    const TrialFile back = read_trial_file(path);
    ASSERT_TRUE(back.generator == "small" || back.generator == "large");
    expect_same(back.generator == "small" ? small : large, back.trials);
  }
  EXPECT_GT(killed_inside_a_write, 0) << "no kill landed inside a write: the test proved nothing";
}

}  // namespace
}  // namespace gk::host::dataset
