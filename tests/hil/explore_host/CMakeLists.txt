# Lockstep HIL of the host side of tactile exploration (sim/scenarios/explore): ExploreHostTask drives the real
# firmware's hand explorer over the host link on explore-sphere, and the execute path on a box (allocation
# guard in every firmware tick).
gk_test(test_hil_explore_host SOURCES test_hil_explore_host.cpp DEPS gk_sim_explore gk_fw_config gk_test_support
        LABELS hil TIMEOUT 300)
target_compile_definitions(test_hil_explore_host PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
