# gripkit run on explore scenarios: the options and output of run_explore.cpp over gk_sim_explore.
target_sources(gripkit PRIVATE ${CMAKE_CURRENT_LIST_DIR}/run_explore.cpp)
target_link_libraries(gripkit PRIVATE gk_sim_explore)
