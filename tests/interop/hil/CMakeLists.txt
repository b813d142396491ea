# Real-time HIL: gripkit-sim --realtime, gripkit-fw and gripkit grasp as separate processes on the UDP
# multicast buses, inside a private network namespace (tests/support/netns.sh; SKIP when none can be made).
set(GK_NETNS ${PROJECT_SOURCE_DIR}/tests/support/netns.sh)
foreach(mode pick kill-sim kill-fw)
  add_test(NAME interop.hil.rt_${mode}
    COMMAND ${GK_NETNS} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/rt_hil.py ${mode} $<TARGET_FILE:gripkit-sim>
            $<TARGET_FILE:gripkit-fw> $<TARGET_FILE:gripkit> ${PROJECT_SOURCE_DIR})
  set_tests_properties(interop.hil.rt_${mode} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 90 RUN_SERIAL TRUE
                       LABELS "interop;netns;hil-rt")
endforeach()
# The command-line contract of gripkit run / gripkit grasp / gripkit-fw (lockstep only; no multicast).
add_test(NAME interop.hil.cli
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_hil.py $<TARGET_FILE:gripkit> $<TARGET_FILE:gripkit-fw>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(interop.hil.cli PROPERTIES TIMEOUT 120 LABELS "interop;hil")
