# bench_explore_experiments: tactile exploration experiments of issue 7 (sphere at 5 distances, receiver at
# 8 orientations, duck; firmware in the loop and/or the kinematic explorer), PNGs for docs/figures.
# gk_sim_explore is sim/scenarios/explore.
if(EXISTS ${PROJECT_SOURCE_DIR}/sim/scenarios/explore/CMakeLists.txt)
  add_executable(bench_explore_experiments ${CMAKE_CURRENT_LIST_DIR}/bench_explore_experiments.cpp)
  target_link_libraries(bench_explore_experiments PRIVATE gk_sim_explore gk_fw_config CLI11::CLI11)
  target_compile_definitions(bench_explore_experiments PRIVATE
    GK_BENCH_FIRMWARE_CONFIG="${PROJECT_SOURCE_DIR}/config/firmware/sim-cell.json")
  gk_warnings(bench_explore_experiments)
endif()
