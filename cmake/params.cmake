# Firmware parameter code generated from the schema firmware/runtime/params.json (tools/gen/gen_params.py):
# the defaults header (hal/base/param_defaults.hpp, visible through gk_hal_base), the Params struct, the
# parameter table and the config builders (compiled into gk_fw_runtime). Every gripkit library and test builds after gk_params_gen.
set(GK_GEN_DIR ${PROJECT_BINARY_DIR}/gen)
set(GK_PARAMS_SCHEMA ${PROJECT_SOURCE_DIR}/firmware/runtime/params.json)
set(GK_PARAMS_GENERATOR ${PROJECT_SOURCE_DIR}/tools/gen/gen_params.py)
set(GK_PARAMS_OUTPUTS
  ${GK_GEN_DIR}/hal/base/param_defaults.hpp
  ${GK_GEN_DIR}/firmware/runtime/params_struct.hpp
  ${GK_GEN_DIR}/firmware/runtime/params_table.cpp
  ${GK_GEN_DIR}/firmware/runtime/params_configs.hpp
  ${GK_GEN_DIR}/firmware/runtime/params_configs.cpp)
add_custom_command(
  OUTPUT ${GK_PARAMS_OUTPUTS}
  COMMAND ${Python3_EXECUTABLE} ${GK_PARAMS_GENERATOR} ${GK_PARAMS_SCHEMA} --out-dir ${GK_GEN_DIR}
  # The generator writes only files whose text changed; touch keeps the outputs newer than the schema.
  COMMAND ${CMAKE_COMMAND} -E touch_nocreate ${GK_PARAMS_OUTPUTS}
  DEPENDS ${GK_PARAMS_SCHEMA} ${GK_PARAMS_GENERATOR}
  COMMENT "Generating the firmware parameter code from firmware/runtime/params.json" VERBATIM)
add_custom_target(gk_params_gen DEPENDS ${GK_PARAMS_OUTPUTS})
