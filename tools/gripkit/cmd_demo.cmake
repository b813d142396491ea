# gripkit demo: the main demo (docs/demo.md); each object is one gk_sim_demo run.
target_link_libraries(gripkit PRIVATE gk_sim_demo gk_fw_config)
