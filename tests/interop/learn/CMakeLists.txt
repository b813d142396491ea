# `gripkit learn` and `gripkit plan --ranker` from outside: the command line (help, bad input, progress,
# outputs) and python3-torch opening a model file and recomputing gripkit's scores from the documented
# layout. Trial files come from trial_fixture (tests/interop/dataset).
if(TARGET gripkit AND TARGET trial_fixture)
  add_test(NAME cli.learn
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_learn.py $<TARGET_FILE:gripkit>
            $<TARGET_FILE:trial_fixture>)
  set_tests_properties(cli.learn PROPERTIES TIMEOUT 300 LABELS "interop;cli")
endif()
