# gk_host_dataset: the grasp-trial dataset: record keys and comparison, the HDF5 trial file (libhdf5 C API),
# merging and comparing trial files, per-group label statistics with Wilson intervals and their PNG chart.
find_package(HDF5 REQUIRED COMPONENTS C)
gk_library(gk_host_dataset
  SOURCES trial_record.cpp trial_file.cpp trial_merge.cpp trial_diff.cpp trial_stats.cpp trial_stats_plot.cpp
  DEPS hdf5::hdf5 gk_opencv)
