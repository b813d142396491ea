# gripkit run's grasp run: its report against its HilResult, probes added to its session.
gk_test(test_hil_grasp_run SOURCES test_hil_grasp_run.cpp DEPS gk_sim_grasp gk_fw_config gk_test_support LABELS hil TIMEOUT 120)
target_compile_definitions(test_hil_grasp_run PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
