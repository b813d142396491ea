# gripkit demo: the main demo (docs/demo.md); each object is one gk_sim_demo run.
target_link_libraries(gripkit PRIVATE gk_sim_demo gk_fw_config)
target_compile_definitions(gripkit PRIVATE GK_DEMO_FIRMWARE_CONFIG="${PROJECT_SOURCE_DIR}/config/firmware/sim-cell.json")
