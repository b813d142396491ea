# bench_explore_experiments: tactile exploration experiments (sphere at 5 distances, receiver at
# 8 orientations, duck; firmware in the loop and/or the kinematic explorer), PNGs for docs/figures.
# gk_tool_explore is defined in tools/explore (added after tools/bench; resolved at generate time).
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/explore/CMakeLists.txt)
  add_executable(bench_explore_experiments ${CMAKE_CURRENT_LIST_DIR}/bench_explore_experiments.cpp)
  target_link_libraries(bench_explore_experiments PRIVATE gk_tool_explore gk_fw_config gk_hal_platform CLI11::CLI11)
  gk_warnings(bench_explore_experiments)
endif()
