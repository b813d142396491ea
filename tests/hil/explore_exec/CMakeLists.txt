# Lockstep HIL of affordance execution: a known affordance on the explore-box carton, lifted and held
# (plant ground truth), and the host's own affordance from a kinematic exploration of it; allocation guard
# in every firmware tick.
gk_test(test_hil_explore_exec SOURCES test_hil_explore_exec.cpp DEPS gk_sim_lockstep gk_sim_explore gk_fw_config gk_test_support LABELS hil TIMEOUT 120)
target_compile_definitions(test_hil_explore_exec PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Link faults during an affordance execution (arm frames lost, hand bus delayed): reported, never silent.
gk_test(test_hil_explore_link_faults SOURCES test_hil_explore_link_faults.cpp DEPS gk_sim_lockstep gk_sim_explore gk_fw_config gk_test_support LABELS hil TIMEOUT 300)
target_compile_definitions(test_hil_explore_link_faults PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
