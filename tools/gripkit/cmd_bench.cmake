# gripkit bench (loop, tick, bus, plant): the figures behind docs/benchmarks.md.
# bench_stats.cpp: statistics, histograms and the cyclictest parser (its unit test in tests/unit/tools/bench
# compiles the same source).
target_sources(gripkit PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bench_stats.cpp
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
target_link_libraries(gripkit PRIVATE gk_sim_lockstep gk_fw_runtime gk_fw_control gk_fw_config
  gk_alloc_counter gk_hal_platform gk_opencv Threads::Threads)
