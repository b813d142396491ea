# Lockstep vision producer (sim/scenarios/vision/vision_producer): measurements reach the firmware on its clock,
# dropped frames, latency and occlusion faults.
if(TARGET gk_sim_vision)
  gk_test(test_hil_vision SOURCES test_hil_vision.cpp DEPS gk_sim_vision gk_sim_lockstep gk_fw_config LABELS hil TIMEOUT 120)
  target_compile_definitions(test_hil_vision PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
