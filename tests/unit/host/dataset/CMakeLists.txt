find_package(HDF5 REQUIRED COMPONENTS C)
gk_test(test_host_dataset
  SOURCES test_trial_record.cpp test_trial_file.cpp test_trial_merge.cpp test_trial_stats.cpp
  DEPS gk_host_dataset hdf5::hdf5 LABELS host)
