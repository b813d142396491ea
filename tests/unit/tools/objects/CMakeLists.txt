# CLI contract of `gripkit objects` (list, check, render, import).
if(TARGET gripkit)
  add_test(NAME cli.objects COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_objects.sh $<TARGET_FILE:gripkit>
           ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(cli.objects PROPERTIES TIMEOUT 120 LABELS "sim;cli")
endif()
