# gripkit dataset: host/dataset (HDF5 trial files, merge, diff, stats and their chart), sim/trials (generate).
target_sources(gripkit PRIVATE ${CMAKE_CURRENT_LIST_DIR}/dataset_generate.cpp)
target_link_libraries(gripkit PRIVATE gk_host_dataset gk_sim_trials)
