# gk_host_dataset: the grasp-trial dataset: record keys and comparison, the HDF5 trial file (libhdf5 C API),
# merging and comparing trial files, per-group label statistics with Wilson intervals and their PNG chart.
# libhdf5 is linked by path (not hdf5::hdf5), so the exported library needs no FindHDF5 (which wants the C
# language) in consumer projects.
find_package(HDF5 REQUIRED COMPONENTS C)
gk_library(gk_host_dataset
  SOURCES trial_record.cpp trial_file.cpp trial_merge.cpp trial_diff.cpp trial_stats.cpp trial_stats_plot.cpp
  DEPS ${HDF5_C_LIBRARIES} gk_opencv)
target_include_directories(gk_host_dataset SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(gk_host_dataset PRIVATE ${HDF5_C_DEFINITIONS})
