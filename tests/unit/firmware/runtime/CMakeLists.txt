find_package(nlohmann_json 3 REQUIRED)
gk_test(test_fw_executive SOURCES test_executive.cpp DEPS gk_fw_runtime)
gk_test(test_fw_params SOURCES test_params.cpp DEPS gk_fw_runtime gk_fw_config nlohmann_json::nlohmann_json)
target_compile_definitions(test_fw_params PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gk_test(test_fw_servo_module SOURCES test_servo_module.cpp DEPS gk_fw_runtime gk_test_support)
gk_test(test_fw_firmware SOURCES test_firmware.cpp DEPS gk_fw_runtime gk_backend_inproc gk_test_support TIMEOUT 300)
# The runtime and drivers are built without RTTI (FIRMWARE); UBSan's vptr check in a test TU would need
# their typeinfo.
foreach(t test_fw_executive test_fw_params test_fw_firmware test_fw_servo_module)
  target_compile_options(${t} PRIVATE -fno-sanitize=vptr)
endforeach()
gk_test(test_fw_hand_module SOURCES test_hand_module.cpp DEPS gk_fw_runtime gk_test_support)
gk_test(test_fw_conversions SOURCES test_conversions.cpp DEPS gk_fw_runtime gk_host_link)
# docs/firmware.md's parameter table is the one generated from the schema.
add_test(NAME params_docs_table
  COMMAND ${Python3_EXECUTABLE} ${GK_PARAMS_GENERATOR} ${GK_PARAMS_SCHEMA} --doc ${PROJECT_SOURCE_DIR}/docs/firmware.md --check)
set_tests_properties(params_docs_table PROPERTIES LABELS unit)
gk_test(test_fw_feedback_gap SOURCES test_feedback_gap.cpp DEPS gk_fw_runtime)
