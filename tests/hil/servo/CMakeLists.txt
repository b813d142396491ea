# Lockstep HIL of the visual servo: servo-calib-error (arm calibration error in the plant) with the real
# firmware; a ground-truth vision host task in the test, and the real vision producer (sim/scenarios/vision).
gk_test(test_hil_servo SOURCES test_hil_servo.cpp DEPS gk_sim_lockstep gk_fw_config gk_test_support gk_sim_vision
        LABELS hil TIMEOUT 300)
target_compile_definitions(test_hil_servo PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
