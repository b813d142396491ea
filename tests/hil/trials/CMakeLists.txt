# Grasp trials with the firmware in the loop (gk_sim_trials): labels of a held, a missed and a slipping
# grasp, determinism, under the allocation guard.
if(TARGET gk_sim_trials)
  gk_test(test_hil_trials SOURCES test_hil_trials.cpp DEPS gk_sim_trials gk_fw_config gk_test_support LABELS hil TIMEOUT 240)
  target_compile_definitions(test_hil_trials PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# gripkit dataset generate on a mesh made by the test (never seen by the project): successes and failures,
# identical re-run, shard union = full run, resume, bad input.
if(TARGET gripkit)
  add_test(NAME cli.dataset_unseen COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dataset_unseen.py $<TARGET_FILE:gripkit>)
  set_tests_properties(cli.dataset_unseen PROPERTIES TIMEOUT 600 LABELS "hil;cli;dataset")
endif()
