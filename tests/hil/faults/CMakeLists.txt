# Lockstep HIL faults with the real firmware: heartbeat loss of every device, bus-off and recovery, e-stop.
gk_test(test_hil_faults SOURCES test_hil_faults.cpp DEPS gk_sim_lockstep gk_fw_config gk_test_support LABELS hil TIMEOUT 120)
target_compile_definitions(test_hil_faults PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Devices rebooting mid-lift (drives, gripper) and the controller lost on the arm bus.
gk_test(test_hil_reboot SOURCES test_hil_reboot.cpp DEPS gk_sim_lockstep gk_fw_config gk_test_support LABELS hil TIMEOUT 180)
target_compile_definitions(test_hil_reboot PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
