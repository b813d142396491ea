# bench_trials (tools/bench/bench_trials, a python3 script): the force-closure tables and the trial
# throughput in docs/grasp-trials.md. The smoke test runs it on two trials per source of one object, into a
# temporary folder.
if(TARGET gripkit)
  add_test(NAME bench.trials_smoke
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_trials --gripkit $<TARGET_FILE:gripkit>
            --objects ${PROJECT_SOURCE_DIR}/config/objects/zwieback.json --random 2 --box-max 2 --skip-bench
            --work ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke --md ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke/grasp-trials.md
            --json ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke/grasp-trials.json)
  set_tests_properties(bench.trials_smoke PROPERTIES TIMEOUT 300 LABELS "hil;bench"
                       PASS_REGULAR_EXPRESSION "bench_trials: wrote")
endif()
