# The lockstep harness: scenario files and fault specs, tick order, faults, determinism.
gk_test(test_sim_scenario SOURCES test_sim_scenario.cpp test_scenario_bad_input.cpp DEPS gk_sim_lockstep LABELS sim)
target_compile_definitions(test_sim_scenario PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gk_test(test_sim_lockstep SOURCES test_sim_lockstep.cpp DEPS gk_sim_lockstep gk_hal_protocol LABELS sim TIMEOUT 300)
target_compile_definitions(test_sim_lockstep PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gk_test(test_sim_ground_truth SOURCES test_ground_truth.cpp DEPS gk_sim_lockstep LABELS sim)
