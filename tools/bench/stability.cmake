# bench_stability: decomposition stability under noise / point removal.
if(TARGET gk_host_decomposition AND TARGET gk_host_perception)
  add_executable(bench_stability ${CMAKE_CURRENT_LIST_DIR}/bench_stability.cpp)
  target_link_libraries(bench_stability PRIVATE gk_host_decomposition gk_host_perception CLI11::CLI11)
  gk_warnings(bench_stability)
endif()
