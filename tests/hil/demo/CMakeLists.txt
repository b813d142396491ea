# The main demo's path for the zwieback box, end to end in lockstep HIL (gk_sim_demo,
# sim/scenarios/demo): sensor view -> boxes -> plan -> GraspCommand over the host link -> firmware +
# plant; lifted and stable, with the firmware ticks under the allocation guard.
if(TARGET gk_sim_demo)
  gk_test(test_hil_demo SOURCES test_hil_demo.cpp DEPS gk_sim_demo gk_fw_config gk_test_support LABELS hil TIMEOUT 120)
  target_compile_definitions(test_hil_demo PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# CLI contract of `gripkit demo` (needs the gripkit executable).
if(TARGET gripkit AND EXISTS ${PROJECT_SOURCE_DIR}/tools/gripkit/cmd_demo.cpp)
  add_test(NAME cli.demo COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_demo.sh $<TARGET_FILE:gripkit> ${Python3_EXECUTABLE})
  set_tests_properties(cli.demo PROPERTIES TIMEOUT 120 LABELS "hil;cli")
endif()
