#pragma once
// The grasp-trial dataset file: a vector of TrialRecord in HDF5 (layout in docs/datasets.md), with the
// schema version and a free generator string (the command and arguments that made it) as attributes.
// Writes are atomic: FILE.tmp is written, fsynced and renamed over FILE, so a writer killed at any point
// leaves the previous complete FILE. Not real-time code; not thread-safe (the HDF5 library is serial).

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/dataset/trial_record.hpp"

namespace gk::host::dataset {

// A failure to read or write a trial file; what() is one line naming the file and the problem.
struct TrialFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TrialFile {
  int schema_version = kTrialSchemaVersion;
  std::string generator;
  std::vector<TrialRecord> trials;  // in file order
};

// Writes `trials` to `path` (replacing it) through `path`.tmp. Throws TrialFileError; on a throw `path`
// is unchanged.
void write_trial_file(const std::filesystem::path& path, const std::vector<TrialRecord>& trials,
                      const std::string& generator);

// Reads a file written by write_trial_file. Throws TrialFileError when the file is missing, is not HDF5,
// is not a trial file, has another schema version or an inconsistent layout.
TrialFile read_trial_file(const std::filesystem::path& path);

}  // namespace gk::host::dataset
