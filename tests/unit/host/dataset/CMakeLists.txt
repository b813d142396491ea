# The unit tests also use the HDF5 C API directly (to inspect and damage files).
find_package(HDF5 REQUIRED COMPONENTS C)
gk_test(test_host_dataset
  SOURCES test_trial_record.cpp test_trial_file.cpp test_trial_merge.cpp test_trial_stats.cpp
  DEPS gk_host_dataset hdf5::hdf5 LABELS host)
