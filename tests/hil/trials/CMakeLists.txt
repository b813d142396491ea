# Grasp trials with the firmware in the loop (gk_sim_trials), gripper and hand: labels of held, missed and
# slipping grasps, determinism, under the allocation guard.
if(TARGET gk_sim_trials)
  gk_test(test_hil_trials SOURCES test_hil_trials.cpp DEPS gk_sim_trials gk_fw_config gk_test_support LABELS hil TIMEOUT 240)
  target_compile_definitions(test_hil_trials PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gk_test(test_hil_hand_trials SOURCES test_hil_hand_trials.cpp DEPS gk_sim_trials gk_fw_config gk_test_support LABELS hil TIMEOUT 240)
  target_compile_definitions(test_hil_hand_trials PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# gripkit dataset generate on a mesh made by the test (never seen by the project): successes and failures,
# identical re-run, shard union = full run, resume, bad input.
if(TARGET gripkit)
  add_test(NAME cli.dataset_unseen COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dataset_unseen.py $<TARGET_FILE:gripkit>)
  set_tests_properties(cli.dataset_unseen PROPERTIES TIMEOUT 600 LABELS "hil;cli;dataset")
endif()
# tools/bench/bench_trials (the force-closure tables and throughput of docs/grasp-trials.md) on two trials per
# source of one object, into a fresh folder of the build tree.
if(TARGET gripkit)
  add_test(NAME bench.trials_smoke_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke)
  set_tests_properties(bench.trials_smoke_clean PROPERTIES FIXTURES_SETUP trials_smoke_work LABELS "hil;bench")
  add_test(NAME bench.trials_smoke
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/bench/bench_trials --gripkit $<TARGET_FILE:gripkit>
            --objects ${PROJECT_SOURCE_DIR}/config/objects/zwieback.json --random 2 --box-max 2 --skip-bench
            --work ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke --md ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke/grasp-trials.md
            --json ${CMAKE_CURRENT_BINARY_DIR}/trials-smoke/grasp-trials.json)
  set_tests_properties(bench.trials_smoke PROPERTIES TIMEOUT 300 LABELS "hil;bench" FIXTURES_REQUIRED trials_smoke_work
                       PASS_REGULAR_EXPRESSION "bench_trials: wrote")
endif()
