# gripkit bench's statistics: nearest-rank percentiles, the shared 1 us latency histogram, its JSON form,
# the cyclictest result parser; and the report generator on recorded JSON (fixtures/ are real outputs).
# (Figures are not tested; the code that computes and reports them is.)
if(TARGET gripkit)
  find_package(nlohmann_json 3 REQUIRED)
  gk_test(test_bench_stats SOURCES test_bench_stats.cpp ${PROJECT_SOURCE_DIR}/tools/gripkit/bench_stats.cpp
          DEPS nlohmann_json::nlohmann_json LABELS tools)
  target_include_directories(test_bench_stats PRIVATE ${PROJECT_SOURCE_DIR})
endif()
add_test(NAME tools.bench.make_report COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_make_report.py)
set_tests_properties(tools.bench.make_report PROPERTIES LABELS tools TIMEOUT 60)
