# bench_potential_field: potential-field explorer tick cost (field step vs sources, contact insertion,
# full FK + field + VMC + PD tick), with allocation counts from support/alloc_counter.
# plot_tactile_exploration: the PNG of docs/tactile-exploration.md (kinematic exploration + affordance).
if(TARGET gk_fw_control AND TARGET gk_host_tactile)
  add_executable(bench_potential_field ${CMAKE_CURRENT_LIST_DIR}/bench_potential_field.cpp)
  target_link_libraries(bench_potential_field PRIVATE gk_fw_control gk_host_tactile benchmark::benchmark)
  target_link_libraries(bench_potential_field PRIVATE gk_alloc_counter)
  target_compile_definitions(bench_potential_field PRIVATE GK_BENCH_ALLOC_GUARD)
  gk_warnings(bench_potential_field)
  if(TARGET gk_opencv)
    add_executable(plot_tactile_exploration ${CMAKE_CURRENT_LIST_DIR}/plot_tactile_exploration.cpp)
    target_link_libraries(plot_tactile_exploration PRIVATE gk_host_tactile gk_opencv)
    gk_warnings(plot_tactile_exploration)
  endif()
endif()
