# Bad input to every command (gripkit sub-commands, gripkit-sim, gripkit-fw): exit 2 with one line.
# Nothing opens a bus, so no network namespace is needed.
add_test(NAME interop.input.cli
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_input.py $<TARGET_FILE:gripkit> $<TARGET_FILE:gripkit-sim>
          $<TARGET_FILE:gripkit-fw> ${PROJECT_SOURCE_DIR})
set_tests_properties(interop.input.cli PROPERTIES TIMEOUT 300 LABELS "interop;input")
