# bench_fault_matrix: every fault kind x pick/servo/explore x approach/close/lift, lockstep (docs/fault-matrix.md).
# gk_tool_explore, gk_vision_producer and gk_servo_report are defined later (resolved at generate time).
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/explore/CMakeLists.txt)
  add_executable(bench_fault_matrix ${CMAKE_CURRENT_LIST_DIR}/bench_fault_matrix.cpp)
  target_link_libraries(bench_fault_matrix PRIVATE gk_tool_explore gk_vision_producer gk_servo_report gk_fw_config
                        gk_hal_platform CLI11::CLI11 nlohmann_json::nlohmann_json)
  gk_warnings(bench_fault_matrix)
endif()
# The pick column of docs/fault-matrix.md, re-run and compared row by row with its JSON (lockstep is deterministic).
if(TARGET bench_fault_matrix)
  add_test(NAME bench.fault_matrix.pick
    COMMAND bench_fault_matrix --only pick -q --check ${PROJECT_SOURCE_DIR}/docs/figures/fault-matrix.json)
  set_tests_properties(bench.fault_matrix.pick PROPERTIES TIMEOUT 900 LABELS "hil;fault-matrix")
endif()
