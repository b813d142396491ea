# firmware/runtime: the fixed-rate executive, topics, parameters and module shells (FIRMWARE rules).
gk_library(gk_fw_runtime FIRMWARE
  SOURCES
    cost_stats.cpp
    executive.cpp
    params.cpp
    ${GK_GEN_DIR}/firmware/runtime/params_table.cpp
    ${GK_GEN_DIR}/firmware/runtime/params_configs.cpp
    host_command_module.cpp
    safety_module.cpp
    arm_module.cpp
    servo_module.cpp
    gripper_module.cpp
    hand_module.cpp
    status_module.cpp
    firmware.cpp
  PUBLIC_DEPS gk_hal_api gk_hal_protocol gk_hal_devices gk_fw_control)
add_subdirectory(config)
