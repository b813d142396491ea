#gripkit dataset : host / dataset(HDF5 trial files, merge, diff, stats and their chart).
target_link_libraries(gripkit PRIVATE gk_host_dataset)
