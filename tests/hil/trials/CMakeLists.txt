# Grasp trials with the firmware in the loop (gk_sim_trials): labels of a held, a missed and a slipping
# grasp, determinism, under the allocation guard.
if(TARGET gk_sim_trials)
  gk_test(test_hil_trials SOURCES test_hil_trials.cpp DEPS gk_sim_trials gk_fw_config gk_test_support LABELS hil TIMEOUT 240)
  target_compile_definitions(test_hil_trials PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
