# Lockstep HIL of the authenticated host link and the host watchdog: a recorded host session replayed
# into a new boot, the host falling silent mid-lift, the normal pick with Heartbeats.
gk_test(test_hil_host_link SOURCES test_hil_host_link.cpp DEPS gk_sim_lockstep gk_fw_config gk_test_support LABELS hil TIMEOUT 180)
target_compile_definitions(test_hil_host_link PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
