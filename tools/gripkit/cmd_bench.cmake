# gripkit bench (loop, tick, bus, plant): the figures behind docs/benchmarks.md.
# gk_tools_bench_stats: statistics, histograms and the cyclictest parser (unit-tested in tests/unit/tools/bench).
add_library(gk_tools_bench_stats STATIC ${CMAKE_CURRENT_LIST_DIR}/bench_stats.cpp)
target_include_directories(gk_tools_bench_stats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gk_tools_bench_stats PUBLIC nlohmann_json::nlohmann_json)
gk_warnings(gk_tools_bench_stats)

target_sources(gripkit PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bench_bus.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_cyclictest.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_machine.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_plant_rtf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_plot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_replay.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_rt.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bench_tick.cpp)
find_package(Threads REQUIRED)
target_link_libraries(gripkit PRIVATE gk_tools_bench_stats gk_sim_lockstep gk_fw_runtime gk_fw_control gk_fw_config
  gk_test_support gk_hal_platform gk_opencv Threads::Threads)
